"""From typed boxes to a symbolic state: on / clear / flat / thin / stackable, and stable names.

Rules (reference B.4/B.5, minus its bugs):

* ``on(obj, pos)`` for an object resting on the table whose centre is within ``on_distance`` (XY)
  of a marked position (nearest wins; z ignored as in iRoPro, but only the bottom of a stack is
  on the position: the others are on the object below them).
* ``on(upper, lower)`` for consecutive layers of a perceived stack (iRoPro never perceived it).
* ``clear(e)`` for every object and position that nothing is on (added always, not only for
  problems, so action pre/post states are complete and comparable).
* ``flat``, ``thin``, ``stackable`` from the per-type table; positions are flat by default.
  ``stackable(x, y)`` for every ordered pair x ≠ y whose type y is-a one of x's ``stackable_on``.

Names: objects keep their name across detections when they did not move (same type, centre
within ``same_object_distance``); then a moved object keeps its name if it is the only candidate
of its type left; only genuinely new objects get a fresh ``obj<k>``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

from ..world import Atom, Landmark, State
from .model import POSITION, UNKNOWN, PerceptionConfig


@dataclass(frozen=True)
class Placed:
    """A typed object box before naming: its stack (cluster) id and level (0 = on the table)."""

    type: str
    center: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    dims: tuple[float, float, float]
    stack: int
    level: int


def assign_names(objs: list[Placed], previous: Mapping[str, Landmark], max_move: float) -> list[str]:
    """Names for ``objs`` (same order), reusing ``previous`` landmark names where they match."""
    names: list[str | None] = [None] * len(objs)
    free = {n: lm for n, lm in previous.items() if lm.type != POSITION}
    pairs = sorted(
        (math.dist(o.center, lm.position), i, n)
        for i, o in enumerate(objs)
        for n, lm in free.items()
        if lm.type == o.type
    )
    for d, i, n in pairs:  # unmoved objects: nearest first
        if d <= max_move and names[i] is None and n in free:
            names[i] = n
            del free[n]
    _moved_together(objs, free, names, max_move)
    for t in {o.type for o in objs}:  # moved: unique candidate of its type on both sides
        left = [i for i, o in enumerate(objs) if names[i] is None and o.type == t]
        cands = [n for n, lm in free.items() if lm.type == t]
        if len(left) == 1 and len(cands) == 1 and t != UNKNOWN:
            names[left[0]] = cands[0]
            del free[cands[0]]
    used = set(previous) | {n for n in names if n}
    k = 1
    for i in sorted(range(len(objs)), key=lambda j: (objs[j].center[0], objs[j].center[1], objs[j].center[2])):
        if names[i] is None:
            while f"obj{k}" in used:
                k += 1
            names[i] = f"obj{k}"
            used.add(f"obj{k}")
    return [n for n in names if n is not None]


def _moved_together(objs: list[Placed], free: dict[str, Landmark], names: list[str | None], max_move: float) -> None:
    """Name objects that moved as one rigid group (a pile carried whole): the displacement that
    takes the most unmatched previous objects onto unmatched new ones of the same type, when it
    takes at least two, names them all. Fills ``names`` and empties ``free`` in place.

    Why: names follow objects by proximity, so a tower moved 20 cm got three new names, and the
    step that moved it was judged not to have had its effect ('obj1 is on posM' — obj1 was gone).
    """
    while True:
        left = [i for i, o in enumerate(objs) if names[i] is None and o.type != UNKNOWN]
        best: list[tuple[int, str]] = []
        for i in left:
            for n, lm in free.items():
                if lm.type != objs[i].type:
                    continue
                d = [a - b for a, b in zip(objs[i].center, lm.position)]
                match: list[tuple[int, str]] = []
                taken: set[int] = set()
                for m, other in free.items():
                    moved_to = [a + b for a, b in zip(other.position, d)]
                    near = [
                        (math.dist(objs[j].center, moved_to), j)
                        for j in left
                        if j not in taken and objs[j].type == other.type
                    ]
                    if near and min(near)[0] <= max_move:
                        j = min(near)[1]
                        match.append((j, m))
                        taken.add(j)
                if len(match) > len(best):
                    best = match
        if len(best) < 2:
            return
        for j, m in best:
            names[j] = m
            del free[m]


def position_landmarks(
    cfg: PerceptionConfig, table_z: float, orientation: tuple[float, float, float, float]
) -> dict[str, Landmark]:
    """The marked positions as landmarks on the table surface (virtual: nothing is detected there)."""
    return {
        name: Landmark(name, POSITION, (x, y, table_z), orientation, cfg.position_dims) for name, x, y in cfg.positions
    }


def infer_atoms(
    objects: Mapping[str, str],
    landmarks: Mapping[str, Landmark],
    stacks: Mapping[str, tuple[int, int]],
    cfg: PerceptionConfig,
) -> frozenset[Atom]:
    """All atoms that hold; ``stacks[name] = (stack id, level)`` for perceived objects."""
    atoms: set[Atom] = set()
    positions = [n for n, t in objects.items() if t == POSITION]
    by_stack: dict[int, dict[int, str]] = {}
    for n, (s, lvl) in stacks.items():
        by_stack.setdefault(s, {})[lvl] = n
    for levels in by_stack.values():
        for lvl, n in levels.items():
            if lvl > 0 and lvl - 1 in levels:
                atoms.add(Atom("on", (n, levels[lvl - 1])))
            elif lvl == 0 and positions:
                p = landmarks[n].position
                d, pos = min(
                    (math.hypot(p[0] - landmarks[q].position[0], p[1] - landmarks[q].position[1]), q) for q in positions
                )
                if d <= cfg.on_distance:
                    atoms.add(Atom("on", (n, pos)))
    atoms |= property_atoms(objects, cfg)
    supported = {a.args[1] for a in atoms if a.predicate == "on"}
    atoms |= {Atom("clear", (e,)) for e in objects if e not in supported}
    return frozenset(atoms)


def property_atoms(objects: Mapping[str, str], cfg: PerceptionConfig) -> set[Atom]:
    """flat / thin / stackable from the type table (shared by perception and ground truth)."""
    h = cfg.hierarchy
    atoms: set[Atom] = set()
    for n, t in objects.items():
        spec = cfg.type_table.get(t)
        if (spec is not None and spec.flat) or (t == POSITION and cfg.position_flat):
            atoms.add(Atom("flat", (n,)))
        if spec is not None and spec.thin:
            atoms.add(Atom("thin", (n,)))
        if spec is None:
            continue
        for m, u in objects.items():
            if m != n and any(h.is_a(u, s) for s in spec.stackable_on):
                atoms.add(Atom("stackable", (n, m)))
    return atoms


def build_state(objects: Mapping[str, str], atoms: frozenset[Atom]) -> State:
    return State(dict(objects), atoms)
