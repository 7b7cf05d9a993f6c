"""The simulator's in-loop stream (``baxter_sim/ros_stream.py``) and its client's set-points
(``iropro_baxter/robot/sim_stream.py``), without ROS traffic: what a malformed stream is told,
and that the set-points sent at once are the ones the tick-by-tick stream sends."""

from __future__ import annotations

import math

import pytest
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from baxter_sim.ros_stream import MAX_POINTS, stream_problem
from iropro_baxter.core import baxter as rm
from iropro_baxter.core.ports import ArmTrajectory
from iropro_baxter.core.trajectory import time_parameterize
from iropro_baxter.robot.sim_stream import set_points

LEFT = rm.arm_joint_names("left")


def _msg(names: list[str], points: list[list[float]]) -> JointTrajectory:
    return JointTrajectory(joint_names=names, points=[JointTrajectoryPoint(positions=p) for p in points])


def test_a_well_formed_stream_has_no_problem() -> None:
    assert stream_problem(_msg(LEFT, [[0.0] * 7, [0.01] * 7]), set(LEFT)) is None


@pytest.mark.parametrize(
    ("names", "points", "says"),
    [
        ([], [[0.0]], "no joints named"),
        (["right_s0"], [[0.0]], "unknown joint name(s) ['right_s0']"),
        (["left_s0", "left_s0"], [[0.0, 0.0]], "named twice"),
        (["left_s0"], [], "no points"),
        (["left_s0", "left_s1"], [[0.0]], "point 0 has 1 positions for 2 joints"),
        (["left_s0"], [[0.0], [math.nan]], "point 1 has a non-finite position"),
        (["left_s0"], [[0.0]] * (MAX_POINTS + 1), "split the motion"),
    ],
)
def test_a_malformed_stream_is_refused_with_what_to_fix(names: list[str], points: list, says: str) -> None:
    problem = stream_problem(_msg(names, points), set(LEFT))
    assert problem is not None and says in problem


def test_the_set_points_are_the_tick_by_tick_streams() -> None:
    """t = 0, 10 ms, ... up to the first tick at or past the end, each the trajectory there: the
    first is the start, the last the end, and no two ticks are further apart than the trajectory
    moves in 10 ms."""
    start = tuple(0.1 * k for k in range(7))
    goal = tuple(v + 0.4 for v in start)
    motion = ArmTrajectory("left", tuple(LEFT), time_parameterize([start, goal], 0.3), "test")
    pts = set_points(motion, 0.01)
    duration = motion.trajectory.duration
    assert len(pts) == math.ceil(duration / 0.01 - 1e-9) + 1
    assert max(abs(a - b) for a, b in zip(pts[0], start)) < 1e-9
    assert max(abs(a - b) for a, b in zip(pts[-1], goal)) < 1e-9
    for k in (1, len(pts) // 2, len(pts) - 2):
        expect = motion.trajectory.at(k * 0.01).positions
        assert max(abs(a - b) for a, b in zip(pts[k], expect)) < 1e-6
