"""An arm that hides a landmark swings aside at the shoulder before a detection instead of
parking at neutral (``ClearViewWorld._swing_aside``), with the real IK solver, motion planner
and occlusion rule: the claw waiting 10 cm above the CUBE it put on posB hides posC from the
Kinect; turning its shoulder yaw a little clears the view, a fraction of the way to neutral."""

from __future__ import annotations

from typing import Any

import pytest
from motionkit import SolverIO

from iropro_baxter.core import baxter as rm
from iropro_baxter.core.geometry import top_down
from iropro_baxter.core.perception.occlusion import ArmView
from iropro_baxter.core.perception.robot_body import RobotBody
from iropro_baxter.core.tabletop import DEFAULT_POSITIONS, MARK_DIMS, OBJECT_TYPES, TABLE
from iropro_baxter.core.world import Landmark, Perceived, State
from iropro_baxter.motion.service import MotionService
from iropro_baxter.robot import clear_view as cv

TOP = TABLE.top_z
POSITIONS = [
    Landmark(p.name, "position", (p.x, p.y, TOP + MARK_DIMS[2] / 2), dims=MARK_DIMS) for p in DEFAULT_POSITIONS
]
CUBE_B = Landmark("cube1", "cube", (0.76, -0.01, TOP + 0.025), dims=OBJECT_TYPES["CUBE"].dims)
ABOVE_B = ((0.76, -0.01, TOP + 0.15), top_down(0.0))  # 10 cm above cube1's top
NEUTRAL = dict(zip(rm.arm_joint_names("left"), rm.NEUTRAL))


@pytest.fixture(scope="module")
def view() -> ArmView:
    from baxter_sim.camera import optical_pose

    return ArmView(RobotBody.from_urdf(rm.build_urdf()), optical_pose()[0])


PERCEIVED = Perceived(
    State({lm.name: lm.type for lm in [*POSITIONS, CUBE_B]}, frozenset()),
    {lm.name: lm for lm in [*POSITIONS, CUBE_B]},
    0.0,
)


def _after_a_place(solver: Any, view: ArmView) -> tuple[SolverIO, MotionService, cv.ClearViewWorld, list[int]]:
    """A world whose previous detection was made with the arm at neutral; the claw now waits
    10 cm above the CUBE it put on posB."""
    io = SolverIO(solver)
    svc = MotionService(io, robot=rm.RobotConfig(), latest=lambda: PERCEIVED)  # type: ignore[arg-type]
    io.service = svc
    calls: list[int] = []

    def detect() -> Perceived:
        calls.append(1)
        return PERCEIVED

    world = cv.ClearViewWorld(io, detect, svc, lambda: view)  # type: ignore[arg-type]
    world.detect()
    above = io.solve_ik("left", ABOVE_B, NEUTRAL)
    assert above is not None
    io.q["left"] = above
    calls.clear()
    return io, svc, world, calls


def test_the_claw_swings_aside_clear_of_every_landmark(solver, view: ArmView) -> None:  # type: ignore[no-untyped-def]
    io, svc, world, calls = _after_a_place(solver, view)
    above = io.joint_angles("left")
    assert {o.landmark for o in view.occlusions(above, PERCEIVED.landmarks.values(), arms=("left",))} >= {"posC"}
    world.detect()
    assert len(calls) == 1  # moved before the detection: the previous one's posC was hidden
    assert [label for label, _ in io.followed] == ["a pose out of the camera's view"]
    now = io.joint_angles("left")
    assert view.occlusions(now, PERCEIVED.landmarks.values(), arms=("left",)) == []
    lms = list(PERCEIVED.landmarks.values())
    assert world.hides("left", above, lms) and not world.hides("left", now, lms)  # the rule programs end by
    turned = {n for n in now if abs(now[n] - above[n]) > 1e-9}
    assert turned == {"left_s0"} and abs(now["left_s0"] - above["left_s0"]) <= cv.SWING_STEP * cv.SWING_STEPS + 1e-9
    to_neutral = svc.transit("left", above, NEUTRAL, svc.scene(), label="neutral")
    assert io.followed[0][1] < 0.5 * to_neutral.duration  # well under half the way to neutral
    assert "swung aside" not in str(world.parked) and "hides" in str(world.parked[0])


def test_an_arm_that_cannot_swing_clear_is_parked(solver, view: ArmView, monkeypatch: pytest.MonkeyPatch) -> None:  # type: ignore[no-untyped-def]
    io, _, world, calls = _after_a_place(solver, view)
    parked: list[str] = []
    monkeypatch.setattr(cv, "SWING_STEPS", 0)  # no swing to try
    monkeypatch.setattr(cv, "park", lambda io_, arm, motion=None: parked.append(arm))
    world.detect()
    assert parked == ["left"] and io.followed == [] and len(calls) == 1
