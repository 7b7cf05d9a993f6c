"""Safety semantics over ROS: no motion while stopped, cancel halts a running plan execution and
the arm holds within 0.2 s (of the simulator's clock), velocity and torque streams time out to a hold.

(No motion while *disabled* and the velocity timeout are in tests/ros/test_sim_contract.py; the
torque timeout of the physics core in tests/sim/test_arm_modes.py.) The cancel test goes through
the executor node's actionlib preempt, the path of the GUI's and scripts' stop button.
"""

from __future__ import annotations

import time
from typing import Iterator

import pytest
import rospy
from sensor_msgs.msg import JointState

from iropro_baxter.robot import Limb, Robot
from iropro_testbed.rosproc import Proc, wait_until

pytestmark = pytest.mark.ros
#: rad/s below which a joint counts as holding: 3 % of the 1.5 rad/s joint speed limit. A stopped
#: arm decays from ~1 rad/s to ~0.02 rad/s in 0.2 s; the velocity noise at rest is ~0.004 rad/s.
STILL = 0.05
HOLD_WITHIN = 0.2  # s of simulator time after the stop request


class JointLog:
    """(stamp, positions, velocities) of one arm's joints from /robot/joint_states."""

    def __init__(self, side: str) -> None:
        self.side, self.rows = side, []
        self._sub = rospy.Subscriber("/robot/joint_states", JointState, self._on, queue_size=100)

    def _on(self, m: JointState) -> None:
        idx = [i for i, n in enumerate(m.name) if n.startswith(self.side + "_")]
        self.rows.append((m.header.stamp.to_sec(), [m.position[i] for i in idx], [m.velocity[i] for i in idx]))

    def close(self) -> None:
        self._sub.unregister()

    def moving(self) -> bool:
        return bool(self.rows) and max(abs(v) for v in self.rows[-1][2]) > 0.1

    def after(self, t: float) -> list[tuple[float, list[float], list[float]]]:
        return [r for r in self.rows if r[0] >= t]


def assert_holds_after(log: JointLog, t_stop: float, span: float = 0.8) -> None:
    """From ``t_stop + HOLD_WITHIN`` on (sim time) the arm is still and does not drift."""
    wait_until(lambda: log.rows and log.rows[-1][0] > t_stop + HOLD_WITHIN + span, 10.0, "joint states after stop")
    held = log.after(t_stop + HOLD_WITHIN)
    vmax = max(abs(v) for _, _, vs in held for v in vs)
    drift = max(abs(a - b) for a, b in zip(held[0][1], held[-1][1]))
    assert vmax < STILL, f"an arm joint still moves at {vmax:.3f} rad/s {HOLD_WITHIN} s after the stop"
    assert drift < 0.005, f"the arm drifted {drift:.4f} rad while it should hold"


def test_no_motion_while_stopped(fresh_sim) -> None:
    robot = Robot()
    robot.enable()
    robot.stop()  # /robot/set_super_stop: the software e-stop
    left = Limb("left")
    before = left.joint_angles()
    for _ in range(30):
        left.set_joint_positions({n: v + 0.3 for n, v in before.items()})
        left.set_joint_velocities({"left_w0": 0.5})
        rospy.sleep(0.01)
    time.sleep(0.3)
    after = left.joint_angles()
    assert robot.state().stopped and not robot.state().enabled
    assert max(abs(after[n] - before[n]) for n in before) < 0.005


def test_super_stop_mid_motion_holds_within_0_2_s(fresh_sim) -> None:
    robot = Robot()
    robot.enable()
    left = Limb("left")
    left.set_speed_ratio(0.6)
    log = JointLog("left")
    try:
        target = {"left_s0": 0.6, "left_e1": 1.4}
        wait_until(lambda: (left.set_joint_positions(target), log.moving())[1], 10.0, "the left arm to move")
        t_stop = rospy.get_time()
        robot.stop()
        assert_holds_after(log, t_stop)
    finally:
        log.close()


def test_torque_stream_times_out_to_a_hold(fresh_sim) -> None:
    robot = Robot()
    robot.enable()
    left = Limb("left")
    start = left.joint_angles()["left_w2"]
    t_end = time.monotonic() + 0.4
    while time.monotonic() < t_end:
        left.set_joint_torques({"left_w2": 1.0})
        rospy.sleep(0.02)
    moved = abs(left.joint_angles()["left_w2"] - start)
    assert moved > 0.02, f"torque mode moved only {moved:.3f} rad"
    log = JointLog("left")
    try:
        t_last = rospy.get_time()  # the stream ends: after the 0.2 s timeout the arm holds
        assert_holds_after(log, t_last + 0.2)
    finally:
        log.close()


@pytest.fixture(scope="module")
def executor(sim, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Proc]:
    """The executor node (ground-truth world) with the suction 'move' action in its library."""
    import actionlib
    from faultkit import move_action
    from iropro_msgs.msg import ExecutePlanAction

    from iropro_baxter.core.library import Library

    work = tmp_path_factory.mktemp("executor")
    lib = Library(work / "library.db")
    lib.create_domain("house")
    lib.save_action("house", move_action())
    lib.close()
    import os

    proc = Proc(
        ["roslaunch", "iropro_baxter", "executor.launch", f"library:={work / 'library.db'}", "world:=ground_truth"],
        dict(os.environ),
        work / "executor.log",
    )
    client = actionlib.SimpleActionClient("/executor/execute_plan", ExecutePlanAction)
    assert client.wait_for_server(rospy.Duration(90.0)), proc.output()[-3000:]
    proc.client = client  # type: ignore[attr-defined]
    yield proc
    proc.stop()


def test_cancel_of_a_running_plan_halts_the_arm_within_0_2_s(fresh_sim, executor) -> None:
    from actionlib_msgs.msg import GoalStatus
    from iropro_msgs.msg import ExecutePlanGoal

    from iropro_testbed.sim_tools import ground_truth

    client = executor.client
    Robot().enable()  # else the executor may still see the state from before the reset (enabled) and skip it
    log = JointLog("right")
    try:
        client.send_goal(ExecutePlanGoal(domain="house", goals=["(on cube1 posB)"]))
        wait_until(lambda: log.moving() or client.get_state() > GoalStatus.ACTIVE, 60.0, "the right arm to move")
        assert client.get_state() <= GoalStatus.ACTIVE, client.get_result()
        t_cancel = rospy.get_time()
        client.cancel_goal()
        assert client.wait_for_result(rospy.Duration(30.0)), executor.output()[-3000:]
        r = client.get_result()
        assert client.get_state() == GoalStatus.PREEMPTED and r.cancelled and not r.success, r.message
        assert "arms hold" in r.message
        assert_holds_after(log, t_cancel)
    finally:
        log.close()
    assert ground_truth()["grasped"]["right"] is None  # cancelled before the grasp: nothing was taken
