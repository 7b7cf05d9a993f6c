"""IK through the product's IO (TrackedIO) never answers with the arm inside the robot's body
when another IK branch reaches the same pose clear of it (the head spheres caught the elbow in
1 of 5 gripper-down poses over the table from the stock seeds)."""

from __future__ import annotations

import math
from typing import Mapping, Optional

import pytest

from iropro_baxter.core import baxter as rm
from iropro_baxter.core.geometry import Pose, gripper_down_tilted
from iropro_baxter.motion.service import MotionService, TrackedIO

DOWN = gripper_down_tilted(0.0, 0.0)
#: gripper-down poses (left arm, base frame) where the stock seeds put the elbow in the head
HEAD_POSES = [(0.506, 0.336, 0.071), (0.641, 0.296, 0.228), (0.457, 0.451, 0.191), (0.727, 0.107, 0.229)]


class SolverIO:
    """The simulator's IK solver as a robot IO, both arms at the SDK's neutral pose."""

    def __init__(self, solver) -> None:  # type: ignore[no-untyped-def]
        self.solver = solver
        self.calls = 0

    def joint_angles(self, arm: str) -> dict[str, float]:
        return dict(zip(rm.arm_joint_names(arm), rm.NEUTRAL))

    def solve_ik(self, arm: str, pose: Pose, seed: Optional[Mapping[str, float]]) -> Optional[dict[str, float]]:
        self.calls += 1
        r = self.solver.solve(arm, pose[0], pose[1], user_seed=dict(seed) if seed else None)
        return dict(r.joints) if r.valid else None


@pytest.fixture(scope="module")
def tracked(solver):  # type: ignore[no-untyped-def]
    io = SolverIO(solver)
    service = MotionService(io, robot=rm.RobotConfig())
    return io, service, TrackedIO(io, service)  # type: ignore[arg-type]


@pytest.mark.parametrize("xyz", HEAD_POSES)
def test_an_answer_in_the_head_is_solved_again_clear_of_it(tracked, xyz) -> None:  # type: ignore[no-untyped-def]
    io, service, tio = tracked
    arm, p, q = "left", xyz, DOWN
    raw = io.solve_ik(arm, (p, q), None)
    assert raw is not None
    assert "head" in (service.body_hit(arm, raw) or ""), "the stock seeds no longer hit the head here"
    sol = tio.solve_ik(arm, (p, q), None)
    assert sol is not None and service.body_hit(arm, sol) is None
    (x, y, z), _ = service.endpoint(arm, sol)
    assert math.dist((x, y, z), p) < 0.002  # the same pose, on the other branch


def test_a_clear_answer_is_kept_as_is(tracked) -> None:  # type: ignore[no-untyped-def]
    io, service, tio = tracked
    pose = ((0.65, 0.3, 0.0), DOWN)
    raw = io.solve_ik("left", pose, None)
    assert raw is not None and service.body_hit("left", raw) is None
    before = io.calls
    assert tio.solve_ik("left", pose, None) == raw
    assert io.calls == before + 1  # no second solve


def test_unreachable_stays_none(tracked) -> None:  # type: ignore[no-untyped-def]
    _, _, tio = tracked
    assert tio.solve_ik("left", ((2.0, 0.3, 0.0), DOWN), None) is None


def test_for_side_mirrors_the_roll_joints() -> None:
    left = rm.ELBOW_OUT_SEEDS[0]
    right = rm.for_side("right", left)
    assert right[1::2] == left[1::2] and all(r == -v for r, v in zip(right[0::2], left[0::2]))
    with pytest.raises(ValueError, match="side"):
        rm.for_side("middle", left)
