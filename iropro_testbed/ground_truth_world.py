"""TESTS AND BENCHMARKS ONLY: a :class:`WorldSource` that reads the simulator's ground truth.

A real Baxter has no ground truth; the perception package provides the real ``detect()``
(``iropro_baxter.robot.perception.detect_world``). Until that is used everywhere, teaching tests
need a world source whose answer is certain, so a failing test means teaching is wrong, not
perception. :func:`perceived_from_truth` is the pure part: the ``on``/``clear`` rules of
:func:`iropro_baxter.core.tabletop.on_clear_atoms` (iRoPro's, reference §B.4, plus stacking;
the perception test scenes use the same ones), and a held object is on nothing.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from iropro_baxter.core import tabletop
from iropro_baxter.core.tabletop import Body, on_clear_atoms
from iropro_baxter.core.world import Landmark, Perceived, State

#: iRoPro's marked table positions (reference §B.2) as placed by baxter_sim's default scene.
DEFAULT_POSITIONS: dict[str, tuple[float, float]] = tabletop.position_xy()
TABLE_Z = tabletop.TABLE.top_z


def perceived_from_truth(
    truth: Mapping[str, Any],
    positions: Mapping[str, Sequence[float]] = DEFAULT_POSITIONS,
    table_z: float = TABLE_Z,
    radius: float = tabletop.ON_RADIUS,
) -> Perceived:
    """Build a Perceived (state + landmarks) from a ground-truth dictionary of baxter_sim.

    Positions are landmarks on the table top of the tabletop's mark size, as perception reports them.
    """
    held = {o for o in (truth.get("grasped") or {}).values() if o}
    objects: dict[str, str] = {}
    landmarks: dict[str, Landmark] = {}
    for name, (x, y) in positions.items():
        objects[name] = "position"
        landmarks[name] = Landmark(name, "position", (float(x), float(y), table_z), dims=tabletop.MARK_DIMS)
    bodies: dict[str, Body] = {}
    for name, o in sorted(truth["objects"].items()):
        t = str(o["type"]).lower()
        objects[name] = t
        landmarks[name] = Landmark(
            name,
            t,
            tuple(map(float, o["position"])),  # type: ignore[arg-type]
            tuple(map(float, o["orientation"])),
            tuple(map(float, o["dims"])),
        )
        bodies[name] = Body(landmarks[name].position, landmarks[name].dims[2])
    atoms = on_clear_atoms(bodies, positions, table_z, held, on_radius=radius)
    stamp = float(truth.get("time", 0.0))
    return Perceived(State(objects, atoms), landmarks, stamp)


class GroundTruthWorld:
    """TESTS ONLY. ``detect()`` from ``/baxter_sim/ground_truth`` plus the scene's positions."""

    def __init__(self, positions: Mapping[str, Sequence[float]] = DEFAULT_POSITIONS, table_z: float = TABLE_Z) -> None:
        self.positions, self.table_z = dict(positions), table_z

    def detect(self) -> Perceived:
        from iropro_testbed.sim_tools import ground_truth

        return perceived_from_truth(ground_truth(), self.positions, self.table_z)
