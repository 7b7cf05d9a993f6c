"""The ROS adapter of the :class:`~iropro_baxter.core.ports.RobotIO` port: the Baxter SDK topics.

Why an adapter: teaching and execution only know the port, so the same code records a real
Baxter moved by hand (gravity compensation through the cuff) and the simulator moved by
teleoperation (:func:`~iropro_baxter.core.moves.teleop_to`). This class is that port over
:class:`Robot`, :class:`Limb`, :class:`Gripper` and :class:`IK`; it also offers the optional
abilities (:class:`~iropro_baxter.core.ports.Haltable`, ``Settling``, ``GripperKind``) and the
robot-level calls the executor node needs (``robot``, ``limb``, ``gripper_of``).
Build it through :mod:`iropro_baxter.compose` (it needs ``rospy.init_node`` first).

Planned motions are streamed (:meth:`RosRobotIO.follow_trajectory`): every 10 ms a POSITION
set-point sampled from the trajectory, as the SDK's joint trajectory action server does in its
``position`` mode. Why POSITION and not RAW_POSITION (the server's default): a real Baxter takes
both streamed; POSITION has no command timeout (the arm holds the last set-point, so a late tick
is harmless), keeps the robot's own collision avoidance as a safety net, and limits each joint
to the speed ratio, which the trajectory already respects (it is planned at this IO's ratio), so
the limiter only smooths a set-point that arrives late. The trajectory's clock is ROS time (the
simulator's under sim time), but it never advances more than the clock did since the last tick,
nor more than :data:`MAX_ADVANCE` per tick: when the robot's clock runs ahead of this loop (a
loaded machine, a fast simulation) or the loop stalls, the arm follows the same path later or
more slowly, never faster than planned (which would make the speed-limited joints lag unevenly
and leave the checked path). The stream ends with POSITION commands of the last
point until the arm is within the threshold (as ``move_joints``).

Under sim time the stream paces the simulator (:meth:`~iropro_baxter.robot.sim_lease.SimLease.pace`):
the simulator steps one tick past each set-point and waits for the next, so a motion takes in
sim time what it was planned to take, whatever the machine's load (before, the free-running
simulator passed several ticks per set-point, and a 1 s motion took several seconds of sim time).
"""

from __future__ import annotations

import time
from typing import Mapping, Optional

import rospy
from actionlib_msgs.msg import GoalStatus

from ..core.geometry import Pose
from ..core.ports import ArmTrajectory
from ..core.trajectory import VELOCITY_LIMITS
from .gripper import Gripper
from .ik import IK
from .limb import ARRIVAL_THRESHOLD, Limb, MotionHalted, MotionTimeout
from .robot import Robot
from .sim_lease import Pacer, current_lease
from .sim_stream import SimStreams, sim_streams

#: Hz of the set-point stream (the SDK's trajectory action server also streams at 100 Hz).
STREAM_RATE = 100.0
#: s of trajectory time one tick may advance at most (two ticks: a tick late by one period is
#: made up; a longer stall is not: the motion resumes where it was).
MAX_ADVANCE = 2.0 / STREAM_RATE
#: A trajectory faster than the velocity limits x the speed ratio by more than this is refused.
SPEED_SLACK = 1.05
#: s a close waits for the suction cup's vacuum. A cup on a flat top seals within a few ticks
#: (the simulator: 1-4 ticks of 10 ms); one that has not sealed by then will not, and the caller
#: presses and retries (the demonstration) or reports the missed grasp (the executor). Was 3 s:
#: every unsealed close of a scripted demonstration cost 3 s of robot time.
SUCTION_SEAL_TIMEOUT = 1.0
#: s a claw close may take (fully open to closed on an object).
CLAW_CLOSE_TIMEOUT = 3.0


class RosRobotIO:
    """:class:`~iropro_baxter.core.ports.RobotIO` over the Baxter SDK topics (real robot or
    baxter_sim); needs ``rospy.init_node``."""

    def __init__(self, enable: bool = True, speed_ratio: float = 0.6) -> None:
        self.robot = Robot()
        if enable:
            self.robot.enable()
        self.ik = IK()
        self._speed = speed_ratio
        self._limbs: dict[str, Limb] = {}
        self._grippers: dict[str, Gripper] = {}

    def limb(self, arm: str) -> Limb:
        if arm not in self._limbs:
            self._limbs[arm] = Limb(arm)
            self._limbs[arm].set_speed_ratio(self._speed)
        return self._limbs[arm]

    def gripper_of(self, arm: str) -> Gripper:
        """``arm``'s gripper; an electric one is calibrated at first use only when it is not
        calibrated yet (or in error). Why not always: a calibration is for a gripper that has
        none (after a boot or a reboot); redoing it in every process cost 1.6 s of robot time per
        program start (clear, then calibrate: the fingers open and close), and the
        action servers never redo it either."""
        if arm not in self._grippers:
            g = Gripper(arm)
            s = g.state()
            if s.calibrated != 1 or s.error == 1:
                g.calibrate()
            self._grippers[arm] = g
        return self._grippers[arm]

    def gripper_type(self, arm: str) -> Optional[str]:
        return self.gripper_of(arm).type()

    def endpoint_pose(self, arm: str) -> Pose:
        return self.limb(arm).endpoint_pose()

    def joint_angles(self, arm: str) -> dict[str, float]:
        return self.limb(arm).joint_angles()

    def gripper(self, arm: str, close: bool) -> bool:
        g = self.gripper_of(arm)
        if not close:
            return g.open(block=True)
        suction = g.type() == "suction"
        g.close(block=True, timeout=SUCTION_SEAL_TIMEOUT if suction else CLAW_CLOSE_TIMEOUT)
        return g.vacuum() if suction else g.settled_grip()

    def solve_ik(self, arm: str, pose: Pose, seed: Optional[Mapping[str, float]]) -> Optional[dict[str, float]]:
        return self.ik.solve(arm, pose[0], pose[1], seed=dict(seed) if seed else self.joint_angles(arm))

    def move_joints(
        self, arm: str, joints: Mapping[str, float], timeout: float = 15.0, threshold: float = 0.008
    ) -> None:
        self.limb(arm).move_to_joint_positions(dict(joints), timeout=timeout, threshold=threshold)

    @property
    def speed_ratio(self) -> float:
        """Fraction of Baxter's joint velocity limits this IO moves at (POSITION mode and the
        trajectories planned for it)."""
        return self._speed

    def follow_trajectory(
        self, arm: str, motion: ArmTrajectory, timeout: float = 15.0, threshold: float = ARRIVAL_THRESHOLD
    ) -> None:
        """Stream ``motion`` (see the module docstring), then wait for arrival at its last point.

        Raises MotionHalted when :meth:`halt` stops it (checked every tick: the arm holds within
        10 ms), RobotLost when the joint states fall silent, MotionTimeout when the arm does not
        arrive within ``timeout`` s after the trajectory's end; ValueError for a trajectory that
        is not this arm's or is faster than the speed ratio allows."""
        stream_trajectory(self.limb(arm), motion, self._speed, timeout, threshold)

    def settle(self, arm: str) -> bool:
        """Wait (≤ 1 s) until ``arm`` is still; see :meth:`Limb.settle`."""
        return self.limb(arm).settle()

    def hold(self, arm: str) -> None:
        limb = self.limb(arm)
        limb.set_joint_positions(limb.joint_angles())

    def halt(self, arm: str) -> None:
        """Hold now, also mid-move (from another thread: a stop button); moves refused until resume."""
        self.limb(arm).halt()

    def resume(self, arm: str) -> None:
        self.limb(arm).resume()


def _check_speed(motion: ArmTrajectory, speed_ratio: float) -> None:
    suffixes = [n.split("_", 1)[-1] for n in motion.names]
    limits = dict(zip(("s0", "s1", "e0", "e1", "w0", "w1", "w2"), VELOCITY_LIMITS))
    cap = [limits.get(s, float("inf")) * max(speed_ratio, 1e-6) * SPEED_SLACK for s in suffixes]
    for pt in motion.trajectory.sample(STREAM_RATE):
        for n, v, c in zip(motion.names, pt.velocities, cap):
            if abs(v) > c:
                raise ValueError(
                    f"trajectory: {n} at {abs(v):.2f} rad/s exceeds the limit x speed ratio "
                    f"{speed_ratio:.2f} ({c / SPEED_SLACK:.2f} rad/s); plan it at this IO's speed ratio"
                )


def stream_trajectory(
    limb: Limb, motion: ArmTrajectory, speed_ratio: float, timeout: float, threshold: float = ARRIVAL_THRESHOLD
) -> None:
    """Send ``motion``'s set-points to ``limb`` at :data:`STREAM_RATE` on ROS time, then command its
    last point until the arm is within ``threshold`` (see :meth:`RosRobotIO.follow_trajectory`)."""
    lease = current_lease()
    if lease is None:  # wall clock (a real robot): stream tick by tick
        _check_stream(limb, motion, speed_ratio)
        _stream(limb, motion, timeout, None)
    else:
        with lease.pace() as pacer:
            # the clock stands from the call: the checks (and, on a loaded machine, waiting for a
            # core) take no sim time, so a motion starts at the sim time it was asked for
            pacer.reach(rospy.get_time())
            _check_stream(limb, motion, speed_ratio)
            streams = sim_streams(limb.side)
            if streams is not None:  # the simulator plays the same set-points itself
                _play_in_sim(limb, motion, timeout, streams, pacer)
            else:
                _stream(limb, motion, timeout, pacer)
    limb.move_to_joint_positions(motion.final(), timeout=timeout, threshold=threshold)


def _check_stream(limb: Limb, motion: ArmTrajectory, speed_ratio: float) -> None:
    """ValueError for another arm's or a too fast trajectory; MotionHalted while ``limb`` is halted."""
    if motion.arm != limb.side or any(not n.startswith(limb.side + "_") for n in motion.names):
        raise ValueError(
            f"trajectory: joints {list(motion.names)} are not the {limb.side} arm's; plan it for the {limb.side} arm"
        )
    _check_speed(motion, speed_ratio)
    if limb.halted:
        raise MotionHalted(f"the {limb.side} arm is halted (stop requested): call resume() before moving it")


def _play_in_sim(limb: Limb, motion: ArmTrajectory, timeout: float, streams: SimStreams, pacer: Pacer) -> None:
    """:func:`_stream`'s set-points sent at once to baxter_sim, which applies one per tick
    (``robot/sim_stream.py``); the same checks while it plays: a halt (its hold command ends the
    stream in the simulator), the heartbeat, shutdown and the wall-clock budget."""
    duration = motion.trajectory.duration
    wall0 = time.monotonic()
    # the clock stands until the simulator has the stream (it takes it while waiting), then runs
    # to the stream's end: the motion starts and ends at the same sim time however loaded we are
    pacer.reach(rospy.get_time())
    ends: list[float] = []

    def on_active(end: float) -> None:
        ends.append(end)
        pacer.reach(end)

    stream_id = streams.send(motion, 1.0 / STREAM_RATE, on_active)
    while True:
        state = streams.wait(stream_id, 0.05)
        if limb.halted:
            raise MotionHalted(f"the {limb.side} arm was halted during its move; it holds its position")
        if state is not None:
            status, text = state
            if status == GoalStatus.SUCCEEDED:
                _clock_at_least(ends[-1] if ends else None)
                return
            raise MotionTimeout(f"the simulator ended the {limb.side} arm's {duration:.1f} s trajectory: {text}", {})
        limb.heartbeat.check()
        _check_going(limb.side, duration, wall0, timeout)


def _clock_at_least(end: Optional[float], wall_max: float = 1.0) -> None:
    """Wait (at most ``wall_max`` s of wall clock) until this process's ROS time has reached
    ``end``, the sim time at which a played stream ended. Why: the end state and ``/clock`` come on
    different connections, and on a loaded machine the state can be handled first. Returning
    then, the caller's clock read up to 3 ticks before the motion's end (a 0.89 s motion measured
    0.88 s in CI); the clock is held at ``end``, so it gets there at once."""
    if end is None:
        return
    stop = time.monotonic() + wall_max
    while rospy.get_time() < end - 1e-6 and time.monotonic() < stop and not rospy.is_shutdown():
        time.sleep(0.001)


def _check_going(side: str, duration: float, wall0: float, timeout: float) -> None:
    """Raise MotionTimeout when ROS shut down, or when a ``duration`` s trajectory started at
    ``wall0`` (monotonic) has taken more than 20 x its duration + ``timeout`` s of wall clock:
    a clock that slow is a robot in trouble."""
    if rospy.is_shutdown():
        raise MotionTimeout("ROS shut down during a trajectory", {})
    wall_budget = 20.0 * duration + timeout
    if time.monotonic() - wall0 > wall_budget:
        raise MotionTimeout(
            f"the {side} arm's {duration:.1f} s trajectory did not finish in "
            f"{wall_budget:.0f} s of wall clock (is the robot's clock running?)",
            {},
        )


def _stream(limb: Limb, motion: ArmTrajectory, timeout: float, pacer: Optional[Pacer]) -> None:
    """The set-point loop of :func:`stream_trajectory` (``pacer``: sim time, hold the clock to it)."""
    traj, names = motion.trajectory, list(motion.names)
    t0, wall0 = rospy.get_time(), time.monotonic()
    ros_last, t = t0, 0.0
    period = 1.0 / STREAM_RATE
    while True:
        if limb.halted:
            raise MotionHalted(f"the {limb.side} arm was halted during its move; it holds its position")
        limb.heartbeat.check()
        now = rospy.get_time()
        # never faster than planned, never catching up: after a stall (this loop starved of CPU
        # while the robot's clock ran on) the arm resumes from the set-point it holds, on the
        # path; a catch-up at twice the planned speed made the speed-limited joints lag unevenly
        # and cut the path's corner (a tilted claw swept a tower it was planned to clear by 4 cm)
        t += min(max(0.0, now - ros_last), MAX_ADVANCE)  # a clock that jumps back costs nothing
        ros_last = now
        limb.set_joint_positions(dict(zip(names, traj.at(t).positions)))
        if limb.halted:  # halt() raced with this set-point: hold where the arm is, as halt does
            limb.set_joint_positions(limb.joint_angles(), raw=True)
            raise MotionHalted(f"the {limb.side} arm was halted during its move; it holds its position")
        if t >= traj.duration:
            break
        _check_going(limb.side, traj.duration, wall0, timeout)
        if pacer is None:
            time.sleep(period)
        else:
            pacer.acted(now)  # the simulator may step one tick past this set-point
            _wait_clock_past(now, period)


def _wait_clock_past(t: float, wall_max: float) -> None:
    """Until ROS time is past ``t`` or ``wall_max`` s of wall clock went by (then the loop checks
    the heartbeat and halts again, and re-sends the set-point if the clock stands still)."""
    end = time.monotonic() + wall_max
    while rospy.get_time() <= t and time.monotonic() < end:
        time.sleep(0.0005)
