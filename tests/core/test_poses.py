"""The pose maths of programs and execution (core/poses.py): approach and retreat points, the
turns an object's symmetry allows, straight lines and joint-space substeps."""

from __future__ import annotations

import math

import pytest

from iropro_baxter.core.actions.program import BASE, GripperStep, PoseKeyframe
from iropro_baxter.core.geometry import (
    angle_between,
    gripper_down_tilted,
    quat_from_euler,
    tool_axis,
    top_down,
    turned_about_vertical,
)
from iropro_baxter.core.poses import (
    HALF_TURN,
    SYMMETRY,
    approach_pose,
    grip_candidates,
    grip_turns,
    heading_match,
    is_vertical,
    joint_substeps,
    landmark_pose,
    largest_joint_step,
    line_waypoints,
    pivot_of,
    raised,
    retreat_pose,
    upright,
)
from iropro_baxter.core.world import Landmark

CUBE = Landmark("c", "cube", (0.65, 0.05, -0.195), quat_from_euler(0, 0, 0.3), (0.066, 0.066, 0.05))
BOX = Landmark("b", "base", (0.7, -0.2, -0.2), dims=(0.04, 0.11, 0.04))
SPOT = Landmark("p", "position", (0.76, -0.01, -0.22))
SIDE = gripper_down_tilted(0.0, 1.2)  # a side grasp, tool pointing away from the robot and down


def test_a_landmark_frame_is_its_top_face_and_a_position_its_origin() -> None:
    assert landmark_pose(CUBE)[0] == pytest.approx((0.65, 0.05, -0.17))
    assert landmark_pose(SPOT)[0] == pytest.approx((0.76, -0.01, -0.22))


def test_a_grasp_is_approached_along_the_tool_and_a_release_from_above() -> None:
    pose = ((0.6, 0.0, -0.1), SIDE)
    grasp = approach_pose(pose, 0.1, closes=True)
    back = [a - b for a, b in zip(grasp[0], pose[0])]
    assert back == pytest.approx([-0.1 * c for c in tool_axis(SIDE)])
    assert back[0] < -0.08  # from the robot's side, not from above
    assert approach_pose(pose, 0.1, closes=False)[0] == pytest.approx((0.6, 0.0, 0.0))
    assert grasp[1] == SIDE  # the orientation never changes on the way in


def test_a_grasp_point_is_left_upwards_with_an_object_and_back_along_the_tool_without() -> None:
    pose = ((0.6, 0.0, -0.1), SIDE)
    assert retreat_pose(pose, 0.1, holding=True) == raised(pose, 0.1)
    assert retreat_pose(pose, 0.1, holding=False) == approach_pose(pose, 0.1, closes=True)
    assert raised(pose, -0.004)[0] == pytest.approx((0.6, 0.0, -0.104))


def test_the_turns_follow_the_gripped_object_for_a_pick_and_the_held_one_for_a_place() -> None:
    steps = (
        GripperStep(False),
        PoseKeyframe("obj", ((0, 0, 0), top_down())),
        GripperStep(True),
        PoseKeyframe("to", ((0, 0, 0.01), top_down())),
        GripperStep(False),
        PoseKeyframe(BASE, ((0.5, 0, 0), top_down())),
    )
    frames = {"obj": CUBE, "to": BOX}
    assert grip_turns(steps, 1, frames) == SYMMETRY["cube"]  # the CUBE itself
    assert grip_turns(steps, 3, frames) == SYMMETRY["cube"]  # placing the held CUBE on a BASE
    assert grip_turns(steps, 5, frames) == (0.0,)  # a pose in the base frame: no turn
    assert grip_turns(steps, 1, {"obj": BOX, "to": SPOT}) == HALF_TURN
    assert pivot_of("obj", frames) == (0.65, 0.05) and pivot_of("gone", frames) == (0.0, 0.0)


def test_a_top_grasp_may_use_every_turn_about_the_object() -> None:
    pose = ((0.70, 0.05, -0.1), top_down(0.0))
    cands = grip_candidates(pose, SYMMETRY["cube"], (0.65, 0.05))
    assert len(cands) == 4
    assert cands[1][0] == pytest.approx((0.65, 0.10, -0.1))  # a quarter turn about the pivot
    assert angle_between(cands[1][1], top_down(math.pi / 2)) < 1e-6
    assert all(math.dist(c[0][:2], (0.65, 0.05)) == pytest.approx(0.05) for c in cands)


@pytest.mark.parametrize("frame_yaw", [0.0, math.pi / 2, math.pi, -math.pi / 2 + 0.1])
def test_a_side_grasp_keeps_only_the_turn_that_comes_from_the_robot(frame_yaw: float) -> None:
    """Demonstrated on a CUBE whose frame had another yaw: the side grasp still comes from the
    robot's side (a turned one came in from beside a tower and knocked it over, session 2)."""
    pose = ((0.62, 0.05, -0.18), turned_about_vertical(SIDE, frame_yaw))
    (only,) = grip_candidates(pose, SYMMETRY["cube"], (0.65, 0.05))
    ax = tool_axis(only[1])
    assert ax[0] > 0.9 * math.hypot(ax[0], ax[1])  # pointing away from the robot


def test_upright_keeps_the_heading_and_points_down() -> None:
    q = gripper_down_tilted(0.7, 1.0)
    assert not is_vertical(q) and is_vertical(upright(q)) and is_vertical(top_down(2.0))
    a, b = tool_axis(q), tool_axis(upright(q))
    assert b[2] == pytest.approx(-1.0)
    assert heading_match(q, (math.cos(0.7), math.sin(0.7))) == pytest.approx(1.0)
    assert heading_match(top_down(), (1.0, 0.0)) == 0.0  # no horizontal heading
    assert math.atan2(a[1], a[0]) == pytest.approx(0.7)


def test_a_line_is_split_by_spacing_and_spreads_the_wrist_turn() -> None:
    start, end = ((0.6, 0.0, 0.0), top_down(0.0)), ((0.6, 0.3, 0.0), top_down(1.0))
    pts = line_waypoints(start, end, min_steps=5, spacing=0.04)
    assert len(pts) == 8  # 0.30 m / 0.04 m, more than 5
    assert pts[-1][0] == pytest.approx(end[0]) and angle_between(pts[-1][1], end[1]) < 1e-9
    turns = [angle_between(a[1], b[1]) for a, b in zip([start] + pts, pts)]
    assert max(turns) == pytest.approx(1.0 / 8, abs=1e-6)
    assert len(line_waypoints(start, start, 0, 0.04)) == 1  # at least the end itself


def test_a_configuration_change_is_crossed_in_small_synchronous_joint_steps() -> None:
    a, b = {"s0": 0.0, "w2": 3.0, "only_a": 1.0}, {"s0": 0.1, "w2": -3.0}
    assert largest_joint_step(a, b) == ("w2", pytest.approx(6.0))
    assert largest_joint_step({"x": 1.0}, {"y": 2.0}) == ("", 0.0)
    steps = joint_substeps(a, b, 0.1)
    assert len(steps) == 60 and steps[-1] == pytest.approx({"s0": 0.1, "w2": -3.0})
    prev = a
    for s in steps:
        assert set(s) == {"s0", "w2"}
        assert largest_joint_step(prev, s)[1] <= 0.1 + 1e-9
        prev = s
    assert len(joint_substeps({"j": 0.0}, {"j": 0.01}, 0.1)) == 2  # never a single jump
