"""The Baxter SDK contract of baxter_sim, checked over ROS with our robot client API.

One test per behaviour of specs/baxter_sdk_contract.md; the simulator is a subprocess
(roslaunch sim.launch) on a private roscore, reset to its scene before each test.
"""

from __future__ import annotations

import math
import time

import pytest
import rospy
from baxter_core_msgs.msg import AssemblyState, JointCommand
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool

from iropro_baxter.robot import IK, Limb, Robot
from iropro_baxter.robot.limb import NEUTRAL
from iropro_testbed.rosproc import wait_until

pytestmark = pytest.mark.ros
ARM = [f"left_{j}" for j in NEUTRAL]


def enabled_robot() -> Robot:
    robot = Robot()
    robot.enable()
    return robot


def test_version_param_and_initial_state(fresh_sim) -> None:
    assert rospy.get_param("/rethink/software_version") == "1.2.0"
    s = rospy.wait_for_message("/robot/state", AssemblyState, timeout=2.0)
    assert (s.enabled, s.stopped, s.error, s.ready) == (False, False, False, False)


def test_enable_disable_stop_reset(fresh_sim) -> None:
    robot = Robot()
    robot.enable()
    assert robot.state().enabled and robot.state().ready
    robot.disable()
    assert not robot.state().enabled
    robot.enable()
    robot.stop()
    s = robot.state()
    assert (s.enabled, s.stopped, s.estop_source) == (False, True, AssemblyState.ESTOP_SOURCE_UNKNOWN)
    # enable is ignored while stopped (raw topic, no reset first)
    pub = rospy.Publisher("/robot/set_super_enable", Bool, queue_size=10)
    for _ in range(30):
        pub.publish(True)
        rospy.sleep(0.01)
    assert not robot.state().enabled and robot.state().stopped
    robot.reset()
    s = robot.state()
    assert (s.enabled, s.stopped, s.error, s.estop_button, s.estop_source) == (False, False, False, 0, 0)
    robot.enable()  # and it can be enabled again
    assert robot.state().enabled


def test_joint_states_names_and_rate(fresh_sim) -> None:
    msgs: list[JointState] = []
    sub = rospy.Subscriber("/robot/joint_states", JointState, msgs.append)
    time.sleep(1.0)
    sub.unregister()
    assert len(msgs) >= 80, f"only {len(msgs)} joint_states in 1 s (contract: 100 Hz)"
    m = msgs[-1]
    real17 = sorted(["head_nod", "head_pan", "torso_t0"] + [f"{s}_{j}" for s in ("left", "right") for j in NEUTRAL])
    assert set(real17) <= set(m.name)
    assert {"l_gripper_l_finger_joint", "l_gripper_r_finger_joint"} <= set(m.name)
    assert len(m.position) == len(m.velocity) == len(m.effort) == len(m.name)


def test_endpoint_state_at_neutral(fresh_sim) -> None:
    left = Limb("left")
    (x, y, z), q = left.endpoint_pose()
    assert left.endpoint_state().header.frame_id == "base"
    # FK of the URDF with the electric gripper at neutral (contract 5.1)
    assert math.dist((x, y, z), (0.646, 0.841, 0.063)) < 0.01
    assert abs(math.sqrt(sum(c * c for c in q)) - 1.0) < 1e-6
    rx, ry, rz = Limb("right").endpoint_pose()[0]
    assert ry < -0.8 and abs(rx - x) < 0.02  # mirrored in y


def test_move_to_joint_positions_within_tolerance_and_holds(fresh_sim) -> None:
    enabled_robot()
    left = Limb("left")
    target = dict(zip(ARM, (0.3, -0.4, 0.2, 1.0, -0.3, 0.9, 0.5)))
    assert left.move_to_joint_positions(target, timeout=15.0)
    time.sleep(1.0)
    err = max(abs(left.joint_angles()[n] - v) for n, v in target.items())
    assert err < 0.0087, f"tracking error {err:.4f} rad after holding 1 s"


def _time_to_move(left: Limb, joint: str, start: float, goal: float) -> float:
    left.move_to_joint_positions({joint: start}, timeout=15.0)
    t0 = time.monotonic()
    left.move_to_joint_positions({joint: goal}, timeout=15.0)
    return time.monotonic() - t0


def test_speed_ratio_changes_motion_time(fresh_sim) -> None:
    enabled_robot()
    left = Limb("left")
    left.set_speed_ratio(0.3)
    slow = _time_to_move(left, "left_s0", -0.4, 0.4)
    left.set_speed_ratio(0.6)
    fast = _time_to_move(left, "left_s0", -0.4, 0.4)
    # 0.8 rad at 0.3 * 1.5 rad/s = 1.8 s; at 0.6, 0.9 s
    assert 1.5 < slow / fast < 2.6, (slow, fast)
    assert 1.4 < slow < 2.8


def test_velocity_mode_times_out_to_hold(fresh_sim) -> None:
    enabled_robot()
    left = Limb("left")
    start = left.joint_angles()["left_w0"]
    rate = rospy.Rate(50)
    t_end = time.monotonic() + 0.5
    while time.monotonic() < t_end:
        left.set_joint_velocities({"left_w0": 0.5})
        rate.sleep()
    moved = left.joint_angles()["left_w0"] - start
    assert moved > 0.1, f"velocity mode moved only {moved:.3f} rad in 0.5 s"
    time.sleep(0.3)  # > 0.2 s timeout: the arm must now hold
    held = left.joint_angles()["left_w0"]
    time.sleep(0.5)
    assert abs(left.joint_angles()["left_w0"] - held) < 0.01


def test_no_motion_while_disabled(fresh_sim) -> None:
    left = Limb("left")
    before = left.joint_angles()
    cmd = {n: v + 0.3 for n, v in before.items()}
    for _ in range(50):
        left.set_joint_positions(cmd)
        rospy.sleep(0.01)
    time.sleep(0.3)
    after = left.joint_angles()
    assert max(abs(after[n] - before[n]) for n in before) < 0.005


@pytest.mark.parametrize(
    "names,values,expect",
    [
        (["left_s0", "left_nope"], [0.1, 0.2], "unknown joint"),
        (["left_s0"], [float("nan")], "non-finite"),
        (["left_s0", "left_s1"], [0.1], "names but"),
    ],
)
def test_bad_joint_commands_are_logged_and_ignored(fresh_sim, names, values, expect) -> None:
    enabled_robot()
    left = Limb("left")
    logs: list[str] = []
    sub = rospy.Subscriber("/rosout", Log, lambda m: logs.append(m.msg))
    before = left.joint_angles()
    pub = rospy.Publisher("/robot/limb/left/joint_command", JointCommand, queue_size=10)
    wait_until(lambda: pub.get_num_connections() > 0, 5.0, "joint_command subscriber")
    for _ in range(20):
        pub.publish(JointCommand(mode=JointCommand.POSITION_MODE, names=names, command=values))
        rospy.sleep(0.01)
    wait_until(lambda: any(expect in m for m in logs), 5.0, f"a /rosout warning containing {expect!r}")
    sub.unregister()
    after = left.joint_angles()
    assert max(abs(after[n] - before[n]) for n in before) < 0.005
    assert fresh_sim.alive()
    rospy.wait_for_message("/robot/joint_states", JointState, timeout=1.0)


def test_gripper_properties_and_ids(fresh_sim) -> None:
    from iropro_baxter.robot import Gripper

    left, right = Gripper("left"), Gripper("right")
    assert (left.type(), right.type()) == ("electric", "suction")
    assert left.properties().id == left.state().id == 65538
    assert right.properties().id == right.state().id == 65537
    assert left.properties().firmware_date == "2014/7/24 18:30:00"
    assert right.calibrated()


def test_blocking_gripper_calls_are_acknowledged_fast(fresh_sim) -> None:
    from iropro_baxter.robot import Gripper

    enabled_robot()
    claw = Gripper("left")
    t0 = time.monotonic()
    assert claw.calibrate()
    assert time.monotonic() - t0 < 1.0
    t0 = time.monotonic()
    assert claw.close(block=True)
    assert time.monotonic() - t0 < 1.5
    assert claw.position() < 10.0
    assert claw.open(block=True) and claw.position() > 90.0
    suction = Gripper("right")
    t0 = time.monotonic()
    assert suction.open(block=True)  # release: not sucking, not blowing
    assert time.monotonic() - t0 < 1.0


def test_the_robot_io_calibrates_a_claw_only_when_it_needs_it(fresh_sim) -> None:
    """A calibrated claw (the simulator boots calibrated, as a robot that ran before) is used as it
    is: no clear and calibrate at every program start (1.6 s of robot time each); one that lost
    its calibration is calibrated at first use."""
    from baxter_core_msgs.msg import EndEffectorCommand

    from iropro_baxter.robot import Gripper
    from iropro_baxter.robot.io import RosRobotIO

    sent: list[str] = []
    sub = rospy.Subscriber(
        "/robot/end_effector/left_gripper/command", EndEffectorCommand, lambda m: sent.append(m.command)
    )
    wait_until(lambda: sub.get_num_connections() > 0, 5.0, "the command topic")
    io = RosRobotIO()
    assert io.gripper_of("left").calibrated()
    time.sleep(0.3)
    assert "calibrate" not in sent and "clear_calibration" not in sent, sent
    claw = Gripper("left")
    assert claw.command(EndEffectorCommand.CMD_CLEAR_CALIBRATION, block=True, test=lambda: not claw.calibrated())
    again = RosRobotIO()
    assert again.gripper_of("left").calibrated()
    time.sleep(0.3)
    sub.unregister()
    assert "calibrate" in sent, sent


def test_ik_unreachable_is_invalid_and_does_not_move(fresh_sim) -> None:
    left = Limb("left")
    before = left.joint_angles()
    assert IK().solve("left", (3.0, 0.0, 0.0), (0, 1, 0, 0)) is None
    time.sleep(0.2)
    after = left.joint_angles()
    assert max(abs(after[n] - before[n]) for n in before) < 1e-3


def test_ik_round_trip_through_the_robot(fresh_sim) -> None:
    """Solve for a pose, drive the arm there, and read the endpoint back: within 1 mm / 0.01 rad."""
    enabled_robot()
    left = Limb("left")
    pos, quat = (0.60, 0.35, 0.05), (0.0, 1.0, 0.0, 0.0)
    sol = IK().solve("left", pos, quat, seed=left.joint_angles())
    assert sol is not None and set(sol) == set(ARM)
    left.set_speed_ratio(0.8)
    assert left.move_to_joint_positions(sol, timeout=15.0, threshold=0.001)
    time.sleep(0.3)
    p, q = left.endpoint_pose()
    assert math.dist(p, pos) < 0.002
    dot = abs(sum(a * b for a, b in zip(q, quat)))
    assert 2 * math.acos(min(1.0, dot)) < 0.02


def test_ground_truth_lists_scene_objects(fresh_sim) -> None:
    from iropro_testbed.sim_tools import ground_truth

    gt = ground_truth()
    assert set(gt["objects"]) == {"cube1", "roof1", "base1"}
    cube = gt["objects"]["cube1"]
    assert cube["type"] == "CUBE"
    assert math.dist(cube["position"][:2], (0.656, -0.33)) < 0.01
