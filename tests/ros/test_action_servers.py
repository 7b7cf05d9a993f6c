"""The Baxter action servers and the collision-avoidance topics, driven as their upstream clients do.

A client built from the control_msgs definitions (actionlib's SimpleActionClient, as MoveIt and
baxter_examples' joint_trajectory_client.py) sends FollowJointTrajectory goals of 5-20 points to
``roslaunch iropro_baxter action_servers.launch`` beside the session's simulator; the arms must end
within the goal tolerance (read from /robot/joint_states, not from the server), a cancel must stop
the arm, and bad goals must be refused in words. The gripper and head actions open, close and pan.
``collision_avoidance_state`` is published every simulator tick (100 Hz) and reports the torso once the arms are tucked.
The unit tests at the top check the interpolation and tolerance rules without ROS.
"""

from __future__ import annotations

import math
import subprocess
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Iterator

import numpy as np
import pytest
import rospy

from iropro_baxter.robot.action_servers.interpolation import Interpolator, TrajectoryError
from iropro_baxter.robot.action_servers.tolerances import goal_violation, path_violation, tolerances_for

TUCK = {"left": [-1.0, -2.07, 3.0, 2.55, 0.0, 0.01, 0.0], "right": [1.0, -2.07, -3.0, 2.55, -0.0, 0.01, 0.0]}
pytestmark = pytest.mark.ros
NEUTRAL = [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]
SUFFIXES = ["s0", "s1", "e0", "e1", "w0", "w1", "w2"]


# ------------------------------------------------------------------ pure rules (no ROS)
@pytest.mark.parametrize("method", ["bezier", "minjerk", "bezier_with_velocity"])
def test_interpolation_passes_waypoints_and_ends_at_rest(method: str) -> None:
    t = [0.0, 0.5, 1.2, 2.0, 3.0]
    p = [[0.0, 1.0], [0.2, 0.8], [0.5, 0.9], [0.4, 1.3], [0.1, 1.0]]
    v = [[0.0, 0.0], [0.5, -0.2], [0.2, 0.4], [-0.4, 0.3], [0.0, 0.0]]
    it = Interpolator(t, p, v if method == "bezier_with_velocity" else None, method=method)
    for tk, pk in zip(t, p):
        assert np.allclose(it.sample(tk)[0], pk, atol=1e-9)
    pos, vel, _ = it.sample(3.5)
    assert np.allclose(pos, p[-1]) and np.allclose(vel, 0.0)
    # smooth: no jump in position or velocity across a waypoint
    before, after = it.sample(1.2 - 1e-6), it.sample(1.2 + 1e-6)
    assert np.allclose(before[0], after[0], atol=1e-5) and np.allclose(before[1], after[1], atol=1e-3)
    # the sampled velocity is the derivative of the sampled position
    a, b = it.sample(1.5), it.sample(1.5 + 1e-6)
    assert np.allclose((b[0] - a[0]) / 1e-6, a[1], atol=1e-3)


def test_interpolation_refuses_bad_waypoints_in_words() -> None:
    with pytest.raises(TrajectoryError, match="increase strictly: point 2"):
        Interpolator([0.0, 1.0, 1.0], [[0.0], [1.0], [2.0]])
    with pytest.raises(TrajectoryError, match="needs velocities"):
        Interpolator([0.0, 1.0], [[0.0], [1.0]], method="bezier_with_velocity")
    with pytest.raises(TrajectoryError, match="finite"):
        Interpolator([0.0, 1.0], [[0.0], [math.nan]])


def _tol(name: str, position: float) -> SimpleNamespace:
    return SimpleNamespace(name=name, position=position, velocity=0.0, acceleration=0.0)


def test_tolerance_rules_follow_upstream() -> None:
    goal = SimpleNamespace(
        path_tolerance=[_tol("left_s0", 0.05), _tol("left_s1", -1.0), _tol("left_e0", 0.0)],
        goal_tolerance=[_tol("left_s0", 0.01)],
        goal_time_tolerance=SimpleNamespace(to_sec=lambda: 0.0),
    )
    tol = tolerances_for(goal, ["left_s0", "left_s1", "left_e0"], "position_w_id", {"left_e0_trajectory": 0.4})
    assert tol.path == {"left_s0": 0.05, "left_s1": -1.0, "left_e0": 0.4}  # goal wins, -1 erases, 0 keeps the param
    assert tol.goal["left_s0"] == 0.01 and tol.goal["left_e0"] == -1.0 and tol.goal_time == 0.1
    assert path_violation(tol, {"left_s0": 0.06, "left_s1": 3.0, "left_e0": 0.0}).startswith("left_s0 is +0.060")
    assert path_violation(tol, {"left_s0": 0.04, "left_s1": 3.0, "left_e0": 0.39}) is None
    assert "still moves" in goal_violation(tol, {"left_s0": 0.0}, {"left_s0": 0.3})
    assert goal_violation(tol, {"left_s0": 0.005, "left_e0": 1.0}, {"left_s0": 0.1}) is None
    with pytest.raises(ValueError, match="~goal_time must be a number"):
        tolerances_for(goal, ["left_s0"], "position", {"goal_time": "soon"})


def test_launch_files_parse_with_the_new_args() -> None:
    """rviz cannot open headless: check what roslaunch would start, and the config's displays."""
    import yaml

    out = subprocess.run(
        ["roslaunch", "--nodes", "iropro_baxter", "iropro.launch", "rviz:=true", "action_servers:=true"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    nodes = set(out.stdout.split())
    assert {"/rviz", "/rsdk_gripper_action_server", "/rsdk_head_action_server"} <= nodes
    assert "/rsdk_position_w_id_joint_trajectory_action_server" in nodes
    sim = subprocess.run(
        ["roslaunch", "--nodes", "iropro_baxter", "sim.launch", "action_servers:=true"], capture_output=True, text=True
    )
    assert "/rsdk_head_action_server" in sim.stdout.split(), sim.stderr[-2000:]
    cfg = yaml.safe_load((Path(__file__).resolve().parents[2] / "launch" / "iropro.rviz").read_text())
    vm = cfg["Visualization Manager"]
    assert vm["Global Options"]["Fixed Frame"] == "base"
    shown = {d["Class"]: d for d in vm["Displays"]}
    assert shown["rviz/RobotModel"]["Robot Description"] == "robot_description"
    assert shown["rviz/PointCloud2"]["Topic"] == "/camera/depth_registered/points"
    assert shown["rviz/MarkerArray"]["Marker Topic"] == "/iropro/landmark_markers"
    assert "rviz/TF" in shown


# ------------------------------------------------------------------ over ROS, beside the simulator
@pytest.fixture(scope="module")
def servers(sim, ros_master: dict[str, str], tmp_path_factory: pytest.TempPathFactory) -> Iterator[object]:
    """action_servers.launch on the session's master, its action servers connected."""
    import actionlib
    from control_msgs.msg import FollowJointTrajectoryAction, GripperCommandAction, SingleJointPositionAction

    from iropro_testbed.rosproc import Proc

    log = tmp_path_factory.mktemp("action_servers") / "servers.log"
    proc = Proc(["roslaunch", "iropro_baxter", "action_servers.launch"], ros_master, log)
    clients = SimpleNamespace(
        arm={
            s: actionlib.SimpleActionClient(f"/robot/limb/{s}/follow_joint_trajectory", FollowJointTrajectoryAction)
            for s in ("left", "right")
        },
        gripper={
            s: actionlib.SimpleActionClient(f"/robot/end_effector/{s}_gripper/gripper_action", GripperCommandAction)
            for s in ("left", "right")
        },
        head=actionlib.SimpleActionClient("/robot/head/head_action", SingleJointPositionAction),
        proc=proc,
    )
    try:
        for c in [*clients.arm.values(), *clients.gripper.values(), clients.head]:
            assert c.wait_for_server(rospy.Duration(40.0)), proc.output()[-3000:]
        yield clients
    finally:
        proc.stop()


def _enabled_robot():
    from iropro_baxter.robot import Robot

    robot = Robot()
    robot.enable()
    return robot


def _goal(side: str, waypoints: list[list[float]], duration: float, goal_tol: float = 0.02):
    from control_msgs.msg import FollowJointTrajectoryGoal, JointTolerance
    from trajectory_msgs.msg import JointTrajectoryPoint

    g = FollowJointTrajectoryGoal()
    g.trajectory.joint_names = [f"{side}_{j}" for j in SUFFIXES]
    for k, q in enumerate(waypoints):
        t = duration * (k + 1) / len(waypoints)
        g.trajectory.points.append(JointTrajectoryPoint(positions=q, time_from_start=rospy.Duration.from_sec(t)))
    g.goal_tolerance = [JointTolerance(name=n, position=goal_tol) for n in g.trajectory.joint_names]
    g.goal_time_tolerance = rospy.Duration.from_sec(1.0)
    return g


def _joints(side: str) -> list[float]:
    from sensor_msgs.msg import JointState

    m = rospy.wait_for_message("/robot/joint_states", JointState, timeout=2.0)
    pos = dict(zip(m.name, m.position))
    return [pos[f"{side}_{j}"] for j in SUFFIXES]


def _sweep(start: list[float], end: list[float], n: int) -> list[list[float]]:
    """n waypoints from just after ``start`` to ``end`` along a curved path (a bump on s1/e1)."""
    out = []
    for k in range(1, n + 1):
        s = k / n
        q = [a + (b - a) * s for a, b in zip(start, end)]
        q[1] -= 0.25 * math.sin(math.pi * s)
        q[3] += 0.3 * math.sin(math.pi * s)
        out.append(q)
    return out


def test_trajectories_reach_their_last_point_on_both_arms(fresh_sim, servers) -> None:
    from actionlib import GoalStatus
    from control_msgs.msg import FollowJointTrajectoryResult

    _enabled_robot()
    targets = {"left": [0.3, -0.4, -0.2, 1.0, 0.2, 0.9, -0.3], "right": [-0.35, -0.3, 0.25, 1.1, -0.2, 0.8, 0.4]}
    feedback = {"left": [], "right": []}
    for side, n in (("left", 6), ("right", 17)):
        goal = _goal(side, _sweep(_joints(side), targets[side], n), duration=2.5)
        servers.arm[side].send_goal(goal, feedback_cb=feedback[side].append)
    for side in ("left", "right"):
        assert servers.arm[side].wait_for_result(rospy.Duration(10.0)), f"{side}: no result"
        res = servers.arm[side].get_result()
        assert servers.arm[side].get_state() == GoalStatus.SUCCEEDED, (side, res.error_code, res.error_string)
        assert res.error_code == FollowJointTrajectoryResult.SUCCESSFUL
        err = max(abs(a - b) for a, b in zip(_joints(side), targets[side]))
        assert err < 0.02, f"{side} arm ended {err:.4f} rad from the last point"
        times = [f.desired.time_from_start.to_sec() for f in feedback[side]]
        assert len(times) > 100 and times == sorted(times), "feedback every tick, in time order"
        assert max(max(abs(e) for e in f.error.positions) for f in feedback[side]) < 0.1


def test_cancel_stops_the_arm(fresh_sim, servers) -> None:
    from actionlib import GoalStatus

    _enabled_robot()
    start = _joints("left")
    end = [0.6, -0.2, -0.5, 1.4, 0.5, 0.6, -0.6]
    servers.arm["left"].send_goal(_goal("left", _sweep(start, end, 10), duration=5.0))
    time.sleep(1.2)
    servers.arm["left"].cancel_goal()
    assert servers.arm["left"].wait_for_result(rospy.Duration(3.0))
    assert servers.arm["left"].get_state() == GoalStatus.PREEMPTED
    time.sleep(0.5)
    held = _joints("left")
    time.sleep(0.6)
    later = _joints("left")
    drift = max(abs(a - b) for a, b in zip(held, later))
    assert drift < 0.01, f"the arm moved {drift:.3f} rad in the 0.6 s after the cancel"
    assert max(abs(a - b) for a, b in zip(later, end)) > 0.2, "the arm reached the end: the cancel came too late"
    assert max(abs(a - b) for a, b in zip(later, start)) > 0.02, "the arm never moved"


def test_bad_goals_are_refused_in_words(fresh_sim, servers) -> None:
    from actionlib import GoalStatus
    from control_msgs.msg import FollowJointTrajectoryGoal, FollowJointTrajectoryResult

    _enabled_robot()
    goal = _goal("left", [NEUTRAL, NEUTRAL, NEUTRAL, NEUTRAL, NEUTRAL], 1.0)
    goal.trajectory.joint_names[2] = "right_e0"
    c = servers.arm["left"]
    c.send_goal(goal)
    assert c.wait_for_result(rospy.Duration(3.0))
    res = c.get_result()
    assert c.get_state() == GoalStatus.ABORTED and res.error_code == FollowJointTrajectoryResult.INVALID_JOINTS
    assert "right_e0" in res.error_string and "left_e0" in res.error_string, res.error_string
    c.send_goal(FollowJointTrajectoryGoal())
    assert c.wait_for_result(rospy.Duration(3.0))
    assert c.get_result().error_code == FollowJointTrajectoryResult.INVALID_JOINTS
    goal = _goal("left", [NEUTRAL] * 5, 1.0)
    goal.trajectory.points[3].time_from_start = goal.trajectory.points[1].time_from_start
    c.send_goal(goal)
    assert c.wait_for_result(rospy.Duration(3.0))
    res = c.get_result()
    assert res.error_code == FollowJointTrajectoryResult.INVALID_GOAL and "increase strictly" in res.error_string


def test_gripper_and_head_actions(fresh_sim, servers) -> None:
    from actionlib import GoalStatus
    from control_msgs.msg import GripperCommand, GripperCommandGoal, SingleJointPositionGoal

    _enabled_robot()
    claw = servers.gripper["left"]
    for position in (0.0, 100.0):
        claw.send_goal(GripperCommandGoal(command=GripperCommand(position=position, max_effort=0.0)))
        assert claw.wait_for_result(rospy.Duration(8.0))
        res = claw.get_result()
        assert claw.get_state() == GoalStatus.SUCCEEDED and res.reached_goal, (position, res)
        assert abs(res.position - position) < 5.0
    cup = servers.gripper["right"]
    cup.send_goal(GripperCommandGoal(command=GripperCommand(position=100.0, max_effort=0.0)))
    assert cup.wait_for_result(rospy.Duration(8.0)) and cup.get_state() == GoalStatus.SUCCEEDED
    servers.head.send_goal(SingleJointPositionGoal(position=0.6, max_velocity=1.0))
    assert servers.head.wait_for_result(rospy.Duration(8.0))
    assert servers.head.get_state() == GoalStatus.SUCCEEDED


def test_collision_avoidance_state_reports_the_tucked_arms(fresh_sim, servers) -> None:
    from baxter_core_msgs.msg import CollisionAvoidanceState
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Empty

    from iropro_testbed.rosproc import wait_until

    got: dict[str, list] = {"left": [], "right": []}
    ticks: list = []
    subs = [
        rospy.Subscriber(f"/robot/limb/{s}/collision_avoidance_state", CollisionAvoidanceState, got[s].append)
        for s in got
    ] + [rospy.Subscriber("/robot/joint_states", JointState, ticks.append)]
    suppress = rospy.Publisher("/robot/limb/left/suppress_collision_avoidance", Empty, queue_size=10)
    try:
        wait_until(lambda: len(got["left"]) > 5 and len(ticks) > 5, 5.0, "collision_avoidance_state")
        n0, k0, t0 = len(got["left"]), len(ticks), time.monotonic()
        time.sleep(1.0)
        n, k, dt = len(got["left"]) - n0, len(ticks) - k0, time.monotonic() - t0
        # one state per simulator tick, like /robot/joint_states (100 Hz on a quiet machine; less under load)
        assert n >= 0.9 * k and n / dt > 20, (
            f"collision_avoidance_state at {n / dt:.0f} Hz, joint_states {k / dt:.0f} Hz"
        )
        assert got["left"][-1].collision_object == [] and not got["left"][-1].other_arm  # neutral: free
        _enabled_robot()
        goals = {s: _goal(s, _sweep(_joints(s), TUCK[s], 5), duration=3.0, goal_tol=0.05) for s in TUCK}
        for s, g in goals.items():
            g.path_tolerance = [type(g.goal_tolerance[0])(name=n, position=-1.0) for n in g.trajectory.joint_names]
            servers.arm[s].send_goal(g)
        for s in goals:
            suppress.publish(Empty())
            assert servers.arm[s].wait_for_result(rospy.Duration(10.0)), s
        for s in got:
            wait_until(lambda s=s: "torso" in got[s][-1].collision_object, 2.0, f"{s} arm against the torso")
            assert got[s][-1].header.frame_id == "base"
    finally:
        for sub in subs:
            sub.unregister()
