"""TESTS AND BENCHMARKS ONLY: a :class:`WorldSource` that reads the simulator's ground truth.

A real Baxter has no ground truth; the perception package provides the real ``detect()``
(``iropro_baxter.robot.perception.detect_world``). Until that is used everywhere, teaching tests
need a world source whose answer is certain, so a failing test means teaching is wrong, not
perception. :func:`perceived_from_truth` is the pure part (iRoPro's rules, reference §B.4, plus
stacking): ``on(o, pos)`` when o rests on the table within 0.07 m (XY) of pos, ``on(a, b)`` when a
rests on b's top, ``clear(x)`` for every element with nothing on it; a held object is on nothing.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Optional, Sequence

from iropro_baxter.core.world import Atom, Landmark, Perceived, State

#: iRoPro's marked table positions (reference §B.2) as placed by baxter_sim's default scene.
DEFAULT_POSITIONS: dict[str, tuple[float, float]] = {
    "posC": (0.656, 0.25), "posM": (0.656, -0.02), "posA": (0.656, -0.33), "posB": (0.76, -0.01)}
TABLE_Z = -0.22
ON_RADIUS = 0.07
#: How far (m) a bottom face may be from the surface below and still count as resting on it.
REST_TOLERANCE = 0.02
POSITION_DIMS = (0.1, 0.1, 0.0)


def perceived_from_truth(truth: Mapping[str, Any], positions: Mapping[str, Sequence[float]] = DEFAULT_POSITIONS,
                         table_z: float = TABLE_Z, radius: float = ON_RADIUS) -> Perceived:
    """Build a Perceived (state + landmarks) from a ground-truth dictionary of baxter_sim."""
    held = {o for o in (truth.get("grasped") or {}).values() if o}
    objects: dict[str, str] = {}
    landmarks: dict[str, Landmark] = {}
    for name, (x, y) in positions.items():
        objects[name] = "position"
        landmarks[name] = Landmark(name, "position", (float(x), float(y), table_z), dims=POSITION_DIMS)
    for name, o in sorted(truth["objects"].items()):
        t = str(o["type"]).lower()
        objects[name] = t
        landmarks[name] = Landmark(name, t, tuple(map(float, o["position"])),  # type: ignore[arg-type]
                                   tuple(map(float, o["orientation"])), tuple(map(float, o["dims"])))
    atoms: set[Atom] = set()
    supported: set[str] = set()
    for name in sorted(truth["objects"]):
        if name in held:
            continue
        lm = landmarks[name]
        bottom = lm.position[2] - lm.dims[2] / 2
        support = _support(lm, bottom, landmarks, positions, table_z, radius)
        if support is not None:
            atoms.add(Atom("on", (name, support)))
            supported.add(support)
    for name in objects:
        if name not in supported:
            atoms.add(Atom("clear", (name,)))
    stamp = float(truth.get("time", 0.0))
    return Perceived(State(objects, frozenset(atoms)), landmarks, stamp)


def _support(lm: Landmark, bottom: float, landmarks: Mapping[str, Landmark], positions: Mapping[str, Sequence[float]],
             table_z: float, radius: float) -> Optional[str]:
    """What ``lm`` rests on: the nearest object below whose top meets its bottom, else a position."""
    best: tuple[float, str] | None = None
    for other in landmarks.values():
        if other.name == lm.name or other.type == "position":
            continue
        d = math.dist(lm.position[:2], other.position[:2])
        top = other.position[2] + other.dims[2] / 2
        if d <= radius and abs(bottom - top) <= REST_TOLERANCE and (best is None or d < best[0]):
            best = (d, other.name)
    if best:
        return best[1]
    if abs(bottom - table_z) > REST_TOLERANCE:
        return None
    for name in sorted(positions, key=lambda n: math.dist(lm.position[:2], positions[n])):
        if math.dist(lm.position[:2], positions[name]) <= radius:
            return name
        break
    return None


class GroundTruthWorld:
    """TESTS ONLY. ``detect()`` from ``/baxter_sim/ground_truth`` plus the scene's positions."""

    def __init__(self, positions: Mapping[str, Sequence[float]] = DEFAULT_POSITIONS, table_z: float = TABLE_Z) -> None:
        self.positions, self.table_z = dict(positions), table_z

    def detect(self) -> Perceived:
        from iropro_testbed.sim_tools import ground_truth

        return perceived_from_truth(ground_truth(), self.positions, self.table_z)
