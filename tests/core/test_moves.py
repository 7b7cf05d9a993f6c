"""Motion helpers over the robot port (core/moves.py): optional abilities and teleoperation."""

from __future__ import annotations

from typing import Mapping, Optional

import pytest

from iropro_baxter.core.actions.program import ProgramError
from iropro_baxter.core.geometry import Pose, top_down
from iropro_baxter.core.moves import gripper_kind, halt_arm, resume_arm, settle_arm, teleop_to
from iropro_baxter.core.ports import Haltable, Settling


class PlainArm:
    """Only the required RobotIO methods; IK fails beyond x = 0.9."""

    def __init__(self) -> None:
        self.pose: Pose = ((0.5, 0.0, 0.0), top_down())
        self.moves: list[tuple[float, ...]] = []
        self.thresholds: list[float] = []

    def endpoint_pose(self, arm: str) -> Pose:
        return self.pose

    def joint_angles(self, arm: str) -> dict[str, float]:
        return dict(zip("xyz", self.pose[0]))

    def gripper(self, arm: str, close: bool) -> bool:
        return True

    def solve_ik(self, arm: str, pose: Pose, seed: Optional[Mapping[str, float]]) -> Optional[dict[str, float]]:
        return None if pose[0][0] > 0.9 else dict(zip("xyz", pose[0]))

    def move_joints(self, arm: str, joints: Mapping[str, float], timeout: float, threshold: float) -> None:
        self.pose = ((joints["x"], joints["y"], joints["z"]), self.pose[1])
        self.moves.append(self.pose[0])
        self.thresholds.append(threshold)

    def hold(self, arm: str) -> None:
        pass


class RobotArm(PlainArm):
    def __init__(self) -> None:
        super().__init__()
        self.calls: list[str] = []

    def halt(self, arm: str) -> None:
        self.calls.append("halt " + arm)

    def resume(self, arm: str) -> None:
        self.calls.append("resume " + arm)

    def settle(self, arm: str) -> bool:
        self.calls.append("settle " + arm)
        return False

    def gripper_type(self, arm: str) -> Optional[str]:
        return "suction" if arm == "right" else "electric"


def test_optional_abilities_are_used_when_there_and_skipped_when_not() -> None:
    plain, robot = PlainArm(), RobotArm()
    assert not isinstance(plain, Haltable) and isinstance(robot, Haltable) and isinstance(robot, Settling)
    assert halt_arm(plain, "left") is False and settle_arm(plain, "left") is True and gripper_kind(plain, "x") is None
    resume_arm(plain, "left")  # nothing to resume: no error
    assert halt_arm(robot, "left") is True
    resume_arm(robot, "left")
    assert settle_arm(robot, "right") is False
    assert robot.calls == ["halt left", "resume left", "settle right"]
    assert gripper_kind(robot, "right") == "suction" and gripper_kind(robot, "left") == "electric"


def test_teleop_moves_on_a_straight_line_and_arrives_precisely() -> None:
    arm = PlainArm()
    teleop_to(arm, "left", (0.5, 0.2, 0.0), top_down(), linear_steps=4)
    assert [m[1] for m in arm.moves] == pytest.approx([0.05, 0.1, 0.15, 0.2])
    assert arm.thresholds == [0.01, 0.01, 0.01, 0.004]
    teleop_to(arm, "left", (0.6, 0.2, 0.0), top_down())
    assert arm.moves[-1] == pytest.approx((0.6, 0.2, 0.0)) and len(arm.moves) == 5


@pytest.mark.parametrize(
    "position,orientation,words",
    [
        ((0.5, 0.0), top_down(), r"3 \+ 4 finite numbers"),
        ((0.5, float("nan"), 0.0), top_down(), "finite"),
        ((1.2, 0.0, 0.0), top_down(), "out of reach"),
    ],
)
def test_a_bad_or_unreachable_target_is_refused_before_moving(position, orientation, words) -> None:  # type: ignore[no-untyped-def]
    arm = PlainArm()
    with pytest.raises(ProgramError, match=words):
        teleop_to(arm, "left", position, orientation)
    assert arm.moves == []


class BlockedAbove:
    """A motion port whose lines are blocked when they rise above z = 0.05 (a CUBE over the
    fingers); records what it planned and what it was allowed to touch."""

    def __init__(self) -> None:
        self.planned: list[tuple[tuple[float, ...], tuple[str, ...]]] = []

    def scene(self, landmarks=None):  # type: ignore[no-untyped-def]
        return None

    def touching(self, arm, joints, scene=None):  # type: ignore[no-untyped-def]
        return ("cube1",)

    def line(self, arm, waypoints, scene=None, *, allow=(), label=""):  # type: ignore[no-untyped-def]
        end = tuple(waypoints[-1][c] for c in "xyz")
        if any(w["z"] > 0.05 for w in waypoints):
            raise ProgramError(f"the straight move to {label} is blocked by cube2 on cube1")
        self.planned.append((end, tuple(allow)))
        return ("plan", end)


class FollowingArm(PlainArm):
    def __init__(self) -> None:
        super().__init__()
        self.followed: list[tuple[float, ...]] = []

    def follow_trajectory(self, arm, motion, timeout, threshold):  # type: ignore[no-untyped-def]
        self.followed.append(motion[1])
        self.pose = (motion[1], self.pose[1])


def test_leave_contact_takes_the_first_free_way_out_planned_whole_before_moving() -> None:
    from iropro_baxter.core.moves import leave_contact

    io, port = FollowingArm(), BlockedAbove()
    q = io.pose[1]
    up = [((0.5, 0.0, 0.1), q)]  # blocked: rises past the CUBE above
    back_then_up = [((0.45, 0.0, 0.0), q), ((0.45, 0.0, 0.2), q)]  # its second line is blocked
    back = [((0.4, 0.0, 0.0), q), ((0.4, 0.0, 0.04), q)]
    assert leave_contact(io, port, "left", [up, back_then_up, back])  # type: ignore[arg-type]
    assert io.followed == [(0.4, 0.0, 0.0), (0.4, 0.0, 0.04)]  # nothing of the blocked paths moved
    assert all(allow == ("cube1",) for _, allow in port.planned)  # only what it touched at the start
    io2 = FollowingArm()
    assert not leave_contact(io2, BlockedAbove(), "left", [up])  # type: ignore[arg-type]
    assert io2.followed == []
