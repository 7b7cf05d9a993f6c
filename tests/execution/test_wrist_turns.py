"""How the executor keeps the wrist sane: symmetric grips, slerped lines, side-grasp approaches.

A kinematic fake arm whose one "wrist" joint is the tool's yaw, limited to ±3.05 rad like
Baxter's w2, and whose IK continues from the seed's yaw (as a seeded solver does); positions
are joints too. Failures seen in the simulator motivated each test (see the docstrings).
"""

from __future__ import annotations

import math
from typing import Mapping, Optional

import pytest

from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program
from iropro_baxter.core.geometry import Pose, angle_between, gripper_down_tilted, quat_from_euler, tool_axis, top_down
from iropro_baxter.core.moves import line_joints
from iropro_baxter.core.poses import turned_about
from iropro_baxter.core.world import Landmark
from iropro_baxter.execution import program_executor as pe

W2_LIMIT = 3.05


def _yaw_of(q: tuple[float, float, float, float]) -> float:
    """Heading of the tool's x axis about the vertical (the wrist roll of a top-down tool)."""
    from iropro_baxter.core.geometry import rotate

    x = rotate(q, (1.0, 0.0, 0.0))
    return math.atan2(x[1], x[0])


class WristArm:
    def __init__(self, yaw: float = 0.0, jump_at: Optional[float] = None) -> None:
        self.pose: Pose = ((0.6, 0.1, 0.0), top_down(yaw))
        self.w2 = yaw
        self.moves: list[dict[str, float]] = []
        self.closed: list[Pose] = []
        self.jump_at = jump_at  # y beyond which IK answers in the other wrist branch (w2 - 2π·sign)

    def _joints(self, pose: Pose, w2: float) -> dict[str, float]:
        (x, y, z), q = pose
        return {"x": x, "y": y, "z": z, "w2": w2, "qx": q[0], "qy": q[1], "qz": q[2], "qw": q[3]}

    def endpoint_pose(self, arm: str) -> Pose:
        return self.pose

    def joint_angles(self, arm: str) -> dict[str, float]:
        """Only the "joints" (the orientation rides along in IK answers so moves can set it)."""
        j = self._joints(self.pose, self.w2)
        return {k: j[k] for k in ("x", "y", "z", "w2")}

    def solve_ik(self, arm: str, pose: Pose, seed: Optional[Mapping[str, float]]) -> Optional[dict[str, float]]:
        ref = (seed or {}).get("w2", self.w2)
        yaw = _yaw_of(pose[1])
        w2 = yaw + 2 * math.pi * round((ref - yaw) / (2 * math.pi))  # the branch nearest the seed
        if abs(w2) > W2_LIMIT:
            w2 -= math.copysign(2 * math.pi, w2)  # past the limit: the other branch, a long way round
        if self.jump_at is not None and pose[0][1] < self.jump_at and ref > -1.0:
            w2 -= 2 * math.pi * 0.8  # a solver that answers in a far configuration here
        return self._joints(pose, w2)

    def move_joints(self, arm: str, joints: Mapping[str, float], timeout: float, threshold: float) -> None:
        self.moves.append(dict(joints))
        self.w2 = joints["w2"]
        self.pose = ((joints["x"], joints["y"], joints["z"]), (joints["qx"], joints["qy"], joints["qz"], joints["qw"]))

    def follow_trajectory(self, arm: str, motion, timeout: float, threshold: float) -> None:  # type: ignore[no-untyped-def]
        """A planned motion ends at its last point (recorded as a move)."""
        self.move_joints(arm, motion.final(), timeout, threshold)

    def gripper(self, arm: str, close: bool) -> bool:
        if close:
            self.closed.append(self.pose)
        return True

    def hold(self, arm: str) -> None:
        pass


def _cube(yaw: float) -> Landmark:
    return Landmark("c", "cube", (0.65, 0.05, -0.195), quat_from_euler(0, 0, yaw), (0.066, 0.066, 0.05))


def _pick(q: tuple[float, float, float, float] = top_down(0.0)) -> Program:
    """Open, go to the object's top, close (a pick, demonstrated with the wrist at yaw 0)."""
    return Program("left", (GripperStep(False), PoseKeyframe("obj", ((0.0, 0.0, -0.02), q)), GripperStep(True)))


@pytest.mark.parametrize("perceived_yaw", [math.pi / 2 - 0.05, -math.pi / 2 + 0.05, math.pi - 0.1, 0.1])
def test_a_cube_is_gripped_from_the_side_that_turns_the_wrist_least(perceived_yaw: float) -> None:
    """A CUBE's frame yaw is only known up to its symmetry; following it blindly made the wrist turn
    ~90° or more, and past the w2 limit unwind most of a revolution, sweeping the arm through a
    stack (`iropro run scenarios/table1_task1_tower3.yaml`, seeds 4-6, session 2)."""
    arm = WristArm()
    pe.ProgramExecutor(arm, approach=0.1).run(_pick(), {"obj": _cube(perceived_yaw)})
    assert abs(arm.w2) < 0.2
    assert max(abs(m["w2"]) for m in arm.moves) < 0.2
    assert arm.closed[0][0] == pytest.approx((0.65, 0.05, -0.19), abs=1e-6)


def test_a_box_only_turns_by_half_turns() -> None:
    """A BASE looks the same turned by π, not by π/2: at a perceived 90° the grip follows it."""
    arm = WristArm()
    base = Landmark("b", "base", (0.65, 0.05, -0.2), quat_from_euler(0, 0, math.pi / 2), (0.04, 0.11, 0.04))
    pe.ProgramExecutor(arm, approach=0.1).run(_pick(), {"obj": base})
    assert abs(abs(arm.w2) - math.pi / 2) < 0.05


def test_turning_about_a_pivot_keeps_the_offset_from_the_object() -> None:
    pose = ((0.70, 0.05, -0.1), top_down(0.0))
    (x, y, z), q = turned_about(pose, math.pi / 2, (0.65, 0.05))
    assert (x, y, z) == pytest.approx((0.65, 0.10, -0.1))
    assert angle_between(q, top_down(math.pi / 2)) < 1e-6


def test_straight_lines_spread_a_wrist_turn_over_the_waypoints() -> None:
    """A line's IK waypoints are at most LINE_SPACING apart with the orientation slerped, so a
    wrist turn is spread over the line instead of happening at its first waypoint."""
    arm = WristArm(yaw=0.0)
    configs = line_joints(arm, "left", arm.pose, ((0.6, 0.3, 0.0), top_down(1.0)), arm.joint_angles("left"))
    steps = [c["w2"] for c in configs]
    assert steps[0] == 0.0 and steps[-1] == pytest.approx(1.0, abs=1e-6)
    assert len(configs) == 21  # 20 cm at 1 cm, plus where it starts
    assert max(abs(b - a) for a, b in zip(steps, steps[1:])) <= 0.05 + 1e-6


def test_a_side_grasp_is_approached_along_the_tool_axis_and_a_release_from_above() -> None:
    q = gripper_down_tilted(0.0, 1.2)
    prog = Program(
        "left",
        (
            GripperStep(False),
            PoseKeyframe("obj", ((0.0, 0.0, -0.012), q)),
            GripperStep(True),
            PoseKeyframe("to", ((0.0, 0.0, 0.041), q)),
            GripperStep(False),
        ),
    )
    frames = {"obj": _cube(0.0), "to": Landmark("to", "position", (0.65, -0.16, -0.22))}
    targets = pe.ProgramExecutor(WristArm(), approach=0.1).plan(prog, frames)
    pick, place = targets[1], targets[3]
    back = [p - t for p, t in zip(pick.above[0][0], pick.pose[0])]
    assert back == pytest.approx([-0.1 * a for a in tool_axis(pick.pose[1])], abs=1e-6)
    assert back[0] < -0.08  # from the robot's side, not from above the pile
    up = [p - t for p, t in zip(place.above[0][0], place.pose[0])]
    assert up == pytest.approx([0.0, 0.0, 0.1], abs=1e-6)


@pytest.mark.parametrize("perceived_yaw", [math.pi / 2 - 0.05, math.pi + 0.05, -math.pi / 2])
def test_a_side_grasp_comes_from_the_robot_whatever_the_cube_frame(perceived_yaw: float) -> None:
    """A turned side grasp came in from beside the tower and knocked it over (session 2): a tilted
    gripper keeps coming from the robot's side, pointing away from it."""
    rel = gripper_down_tilted(0.0, 1.2)  # demonstrated on a CUBE whose frame had yaw 0
    prog = Program("left", (GripperStep(False), PoseKeyframe("obj", ((0.0, 0.0, -0.012), rel)), GripperStep(True)))
    t = pe.ProgramExecutor(WristArm(), approach=0.1).plan(prog, {"obj": _cube(perceived_yaw)})[1]
    ax = tool_axis(t.pose[1])
    assert ax[0] > 0.9 * math.hypot(ax[0], ax[1])
