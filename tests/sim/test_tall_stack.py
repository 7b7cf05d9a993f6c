"""A tall CUBE stack settles after a CUBE is let go on top (the physics core, no ROS).

Why: with too few contact-solver iterations the 5-CUBE tower of scenarios/tower5.yaml kept
swaying about a millimetre per second after the suction cup released its top CUBE, so the
"nothing else disturbed" check saw objects the step never touched move."""

from __future__ import annotations

import math

from simkit import make_world

from baxter_sim.world import SimWorld

Vec3 = tuple[float, float, float]


def _positions(w: SimWorld) -> dict[str, Vec3]:
    return {n: tuple(w.pb.getBasePositionAndOrientation(b)[0]) for n, b in w.bodies.items()}  # type: ignore[misc]


def test_a_five_cube_tower_is_still_after_the_top_cube_is_dropped_on_it() -> None:
    stack = [{"name": "c1", "type": "CUBE", "at": "posM"}]
    stack += [{"name": f"c{i}", "type": "CUBE", "on": f"c{i - 1}"} for i in range(2, 5)]
    w = make_world({"objects": [*stack, {"name": "c5", "type": "CUBE", "at": "posA"}]})
    hz = round(1.0 / w.dt)
    for _ in range(hz):
        w.step()
    top = _positions(w)["c4"]
    # let go 1 cm above the top face, slightly off centre, as the suction cup releases it
    w.pb.resetBasePositionAndOrientation(w.bodies["c5"], (top[0] + 0.003, top[1] - 0.002, top[2] + 0.06), (0, 0, 0, 1))
    w.pb.resetBaseVelocity(w.bodies["c5"], (0, 0, 0), (0, 0, 0))
    start = _positions(w)
    for _ in range(hz):
        w.step()
    settled = _positions(w)
    for _ in range(2 * hz):
        w.step()
    end = _positions(w)
    sway = {n: 1000 * math.dist(settled[n], end[n]) for n in end}
    assert max(sway.values()) < 0.5, f"the tower still moves between 1 s and 3 s after the drop (mm): {sway}"
    assert end["c5"][2] > end["c4"][2] + 0.045, "the dropped CUBE did not stay on the tower"
    drift = {n: 1000 * math.dist(start[n][:2], end[n][:2]) for n in ("c1", "c2", "c3", "c4")}
    assert max(drift.values()) < 1.0, f"the tower under the dropped CUBE slid (mm): {drift}"
