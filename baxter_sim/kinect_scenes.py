"""Seeded random tabletop scenes and their ground-truth predicates (tests and benchmarks only).

Why here: perception tests and the perception benchmark must build the same scenes and judge
them by the same truth, computed from the simulator's object poses, never from perception.
Scenes put stacks of 1-3 BASE/CUBE/ROOF objects on iRoPro's four positions, respecting
reference B.5's stacking rules (nothing on a roof, a base only on a base), with seeded jitter
and yaw. Ground truth: the tabletop rules of :func:`iropro_baxter.core.tabletop.on_clear_atoms`
(the test bed judges scenarios by the same ones), positions within ``cfg.on_distance``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient

from iropro_baxter.core.perception.model import POSITION, PerceptionConfig
from iropro_baxter.core.perception.state import property_atoms
from iropro_baxter.core.tabletop import DEFAULT_POSITIONS, OBJECT_TYPES, Body, on_clear_atoms
from iropro_baxter.core.world import Atom, State

from .scene import parse_scene
from .world import SimWorld

#: What may be put on each type, the inverse of the types' ``stackable_on`` (B.5): BASE carries
#: BASE, CUBE and ROOF; CUBE carries CUBE and ROOF; nothing goes on a ROOF.
CAN_CARRY: dict[str, tuple[str, ...]] = {
    below: tuple(t.name for t in OBJECT_TYPES.values() if below.lower() in t.stackable_on) for below in OBJECT_TYPES
}


def random_scene(
    seed: int, empty_p: float = 0.25, max_height: int = 3, yaw: float = 0.3, jitter: float = 0.01
) -> dict[str, Any]:
    """A scene mapping (see :mod:`baxter_sim.scene`) with random stacks on posA/posB/posC/posM."""
    rng = np.random.default_rng(seed)
    objects: list[dict[str, Any]] = []
    for pos in (p.name for p in DEFAULT_POSITIONS):
        if rng.random() < empty_p:
            continue
        n = int(rng.choice(np.arange(1, max_height + 1), p=_heights(max_height)))
        typ = str(rng.choice(list(OBJECT_TYPES)))
        below: str | None = None
        for _ in range(n):
            name = f"o{len(objects) + 1}"
            o: dict[str, Any] = {"name": name, "type": typ, "yaw": float(rng.uniform(-yaw, yaw))}
            o.update({"at": pos} if below is None else {"on": below})
            objects.append(o)
            below = name
            if not CAN_CARRY[typ]:
                break
            typ = str(rng.choice(CAN_CARRY[typ]))
    return {"objects": objects, "seed": int(seed), "jitter": jitter}


def _heights(m: int) -> list[float]:
    w = np.array([0.5, 0.3, 0.2][:m])
    return list(w / w.sum())


def make_world(scene: dict[str, Any], settle_ticks: int = 40) -> SimWorld:
    """A DIRECT-mode world of ``scene``, stepped until the objects have settled."""
    w = SimWorld(BulletClient(pybullet.DIRECT), parse_scene(scene))
    for _ in range(settle_ticks):
        w.step()
    return w


@dataclass(frozen=True)
class Truth:
    """Ground-truth state (object names as in the scene, types lowercase) and box centres."""

    state: State
    centers: dict[str, tuple[float, float, float]]


def ground_truth(world: SimWorld, cfg: PerceptionConfig | None = None) -> Truth:
    """The state a perfect perception would report, from simulator poses."""
    cfg = cfg or PerceptionConfig()
    objs = world.objects()
    objects = {n: (o.type.lower() if o.type.lower() in cfg.type_table else "unknown") for n, o in objs.items()}
    objects.update({p[0]: POSITION for p in cfg.positions})
    bodies = {n: Body(tuple(map(float, o.position)), float(o.dims[2])) for n, o in objs.items()}  # type: ignore[arg-type]
    atoms = set(
        on_clear_atoms(
            bodies, {n: (x, y) for n, x, y in cfg.positions}, world.scene.table.top_z, on_radius=cfg.on_distance
        )
    )
    atoms |= property_atoms(objects, cfg)
    return Truth(State(objects, frozenset(atoms)), {n: tuple(map(float, o.position)) for n, o in objs.items()})  # type: ignore[misc]


def match_names(
    perceived: dict[str, tuple[float, float, float]],
    truth: dict[str, tuple[float, float, float]],
    max_dist: float = 0.03,
) -> dict[str, str]:
    """Perceived object name → ground-truth name, greedily by nearest centre (within ``max_dist``)."""
    pairs = sorted((math.dist(p, t), pn, tn) for pn, p in perceived.items() for tn, t in truth.items())
    out: dict[str, str] = {}
    used: set[str] = set()
    for d, pn, tn in pairs:
        if d <= max_dist and pn not in out and tn not in used:
            out[pn] = tn
            used.add(tn)
    return out


def rename_state(state: State, mapping: dict[str, str]) -> State:
    """``state`` with object names replaced by ``mapping`` (others kept)."""
    m = lambda n: mapping.get(n, n)  # noqa: E731
    return State(
        {m(n): t for n, t in state.objects.items()},
        frozenset(Atom(a.predicate, tuple(m(x) for x in a.args)) for a in state.atoms),
    )
