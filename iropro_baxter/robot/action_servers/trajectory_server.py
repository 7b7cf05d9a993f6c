"""``/robot/limb/<side>/follow_joint_trajectory``: the Baxter joint trajectory action server, in Python 3.

Why: MoveIt, Rapid PbD / iRoPro and baxter_examples' ``joint_trajectory_client.py`` drive a Baxter
through this action (control_msgs/FollowJointTrajectory). Rethink's server is Python 2 only; this
one has its names, parameters and behaviour and runs beside a real robot or baxter_sim:

* modes (``-m``/``~mode``): ``position_w_id`` (default: RAW_POSITION set-points plus the
  feed-forward point on ``/robot/limb/<side>/inverse_dynamics_command``), ``position``
  (POSITION set-points, so the robot's speed ratio applies) and ``velocity`` (VELOCITY commands:
  the set-point's velocity plus a PID on the position error);
* a set-point every control tick (``-r``/``~rate``, 100 Hz) from the waypoints, interpolated as
  ``-i``/``~interpolation`` says (``interpolation.py``); a trajectory whose first point is later
  than 0 s (or that has one point) starts from the arm's current angles;
* tolerances and gains from the goal and the node's parameters (``tolerances.py``);
  ``header.stamp`` in the future delays the start;
* feedback (desired, actual, error) every tick; a cancel or a new goal preempts at the next tick;
* after a goal ends the server keeps holding the arm at the end (or stop) angles until the next
  goal, the robot is disabled, or the arm's cuff is squeezed (then it lets go: exit_control_mode),
  as upstream does.

Results: SUCCESSFUL, or an abort whose ``error_code`` is upstream's and whose ``error_string``
says in words what was wrong (unknown joints, bad points, robot disabled, which joint broke which
tolerance by how much).
"""

from __future__ import annotations

import math
from typing import Any

import actionlib
import rospy
from baxter_core_msgs.msg import DigitalIOState
from control_msgs.msg import FollowJointTrajectoryAction, FollowJointTrajectoryFeedback, FollowJointTrajectoryResult
from std_msgs.msg import UInt16
from trajectory_msgs.msg import JointTrajectoryPoint

from ..limb import Limb
from ..robot import Robot
from .interpolation import METHODS, Interpolator, TrajectoryError
from .tolerances import MODES, Tolerances, goal_violation, path_violation, tolerances_for

R = FollowJointTrajectoryResult


class JointTrajectoryActionServer:
    """One arm's FollowJointTrajectory server (``side`` 'left' or 'right')."""

    def __init__(
        self, side: str, robot: Robot, mode: str = "position_w_id", rate: float = 100.0, interpolation: str = "bezier"
    ) -> None:
        if mode not in MODES:
            raise ValueError(f"mode must be one of {list(MODES)}, got {mode!r}")
        if interpolation not in METHODS:
            raise ValueError(f"interpolation must be one of {list(METHODS)}, got {interpolation!r}")
        if not (math.isfinite(rate) and 1.0 <= rate <= 1000.0):
            raise ValueError(f"rate must be within 1-1000 Hz, got {rate}")
        self.side, self.mode, self.rate, self.interpolation = side, mode, float(rate), interpolation
        self._robot = robot
        self._limb = Limb(side, timeout=5.0)
        self._cuff = False
        self._cuff_sub = rospy.Subscriber(f"/robot/digital_io/{side}_lower_cuff/state", DigitalIOState, self._on_cuff)
        self._pub_rate = rospy.Publisher("/robot/joint_state_publish_rate", UInt16, queue_size=1, latch=True)
        self._pub_rate.publish(UInt16(int(self.rate)))
        ns = f"/robot/limb/{side}"
        self._pub_ff = rospy.Publisher(f"{ns}/inverse_dynamics_command", JointTrajectoryPoint, queue_size=1)
        self._integral: dict[str, float] = {}
        self._last_err: dict[str, float] = {}
        self._gains: dict[str, tuple[float, float, float]] = {}
        self._alive = True
        self.server = actionlib.SimpleActionServer(
            f"{ns}/follow_joint_trajectory", FollowJointTrajectoryAction, execute_cb=self._execute, auto_start=False
        )
        self.server.start()

    def _on_cuff(self, msg: DigitalIOState) -> None:
        self._cuff = msg.state == DigitalIOState.PRESSED

    def shutdown(self) -> None:
        """Stop holding and hand the arm back in position mode (rospy.on_shutdown)."""
        self._alive = False
        try:
            self._limb.exit_control_mode()
        except Exception:  # ROS is going down: nothing left to tell the arm
            pass

    # ----------------------------------------------------------------- the goal
    def _abort(self, code: int, why: str) -> None:
        rospy.logerr(f"{rospy.get_name()}: {self.side} trajectory aborted: {why}")
        self.server.set_aborted(R(error_code=code, error_string=why), why)

    def _execute(self, goal: Any) -> None:
        traj = goal.trajectory
        joints = list(traj.joint_names)
        own = self._limb.joint_names
        unknown = [j for j in joints if j not in own]
        if unknown or not joints or len(set(joints)) != len(joints):
            why = (
                f"unknown joint(s) {unknown}"
                if unknown
                else "no joint named"
                if not joints
                else "a joint is named twice"
            )
            return self._abort(R.INVALID_JOINTS, f"{why}; the {self.side} arm's joints are {own}")
        try:
            tol = tolerances_for(goal, joints, self.mode, rospy.get_param("~", {}))
        except ValueError as e:
            return self._abort(R.INVALID_GOAL, str(e))
        if not self._robot.enabled:
            return self._abort(R.INVALID_GOAL, "the robot is disabled: enable it first (Robot().enable())")
        try:
            interp = self._interpolator(traj.points, joints)
        except TrajectoryError as e:
            return self._abort(R.INVALID_GOAL, str(e))
        start = traj.header.stamp.to_sec() or rospy.get_time()
        if rospy.get_time() - start > interp.end_time + tol.goal_time:
            return self._abort(R.OLD_HEADER_TIMESTAMP, f"the trajectory started at {start:.3f} s and is over already")
        self._integral = {j: 0.0 for j in joints}
        self._last_err = {}
        self._gains = tol.gains
        rospy.loginfo(
            f"{rospy.get_name()}: {self.side} trajectory of {len(traj.points)} point(s), {interp.end_time:.2f} s"
        )
        self._run(joints, interp, tol, start)

    def _interpolator(self, points: list, joints: list[str]) -> Interpolator:
        n = len(joints)
        if not points:
            raise TrajectoryError("the trajectory has no points")
        for k, p in enumerate(points):
            if len(p.positions) != n:
                raise TrajectoryError(f"point {k} has {len(p.positions)} positions for {n} joints")
        with_vel = bool(points[0].velocities) and bool(points[-1].velocities)
        with_acc = bool(points[0].accelerations) and bool(points[-1].accelerations)
        for k, p in enumerate(points):
            if with_vel and len(p.velocities) != n:
                raise TrajectoryError(f"point {k} has {len(p.velocities)} velocities for {n} joints")
            if with_acc and len(p.accelerations) != n:
                raise TrajectoryError(f"point {k} has {len(p.accelerations)} accelerations for {n} joints")
        times = [p.time_from_start.to_sec() for p in points]
        pos = [list(p.positions) for p in points]
        vel = [list(p.velocities) for p in points] if with_vel else None
        acc = [list(p.accelerations) for p in points] if with_acc else None
        if len(points) == 1 or times[0] > 0.0:  # start from where the arm is
            now = self._limb.joint_angles()
            times.insert(0, 0.0)
            pos.insert(0, [now[j] for j in joints])
            if vel is not None:
                vel.insert(0, list(vel[0]) if len(points) == 1 else [0.0] * n)
            if acc is not None:
                acc.insert(0, list(acc[0]) if len(points) == 1 else [0.0] * n)
        return Interpolator(times, pos, vel, acc, self.interpolation)

    def _run(self, joints: list[str], interp: Interpolator, tol: Tolerances, start: float) -> None:
        rate = rospy.Rate(self.rate)
        while rospy.get_time() < start and not rospy.is_shutdown():  # a start stamp in the future
            if self.server.is_preempt_requested():
                self.server.set_preempted(R(error_string="preempted before the start"))
                return
            rate.sleep()
        last_pos = interp.sample(interp.end_time)[0]
        end_angles = dict(zip(joints, last_pos))
        deadline = interp.end_time + tol.goal_time
        while not rospy.is_shutdown():
            t = rospy.get_time() - start
            pos, vel, acc = interp.sample(t)
            desired = dict(zip(joints, pos))
            actual = self._limb.joint_angles()
            errors = {j: desired[j] - actual[j] for j in joints}
            self._feedback(joints, pos, vel, acc, actual, t)
            if self.server.is_preempt_requested():
                rospy.loginfo(f"{rospy.get_name()}: {self.side} trajectory preempted at {t:.2f} s")
                self.server.set_preempted(R(error_string=f"preempted at {t:.2f} s of the trajectory"))
                return self._hold(joints, self._limb.joint_angles())
            if not self._robot.enabled:
                self._abort(R.PATH_TOLERANCE_VIOLATED, f"the robot was disabled at {t:.2f} s of the trajectory")
                return
            if t <= interp.end_time:
                why = path_violation(tol, errors)
                if why:
                    self._abort(R.PATH_TOLERANCE_VIOLATED, f"{why} at {t:.2f} s")
                    return self._hold(joints, self._limb.joint_angles())
            else:
                speeds = self._limb.joint_velocities()
                final = {j: end_angles[j] - actual[j] for j in joints}
                why = goal_violation(tol, final, {j: speeds[j] for j in joints})
                if why is None:
                    rospy.loginfo(f"{rospy.get_name()}: {self.side} trajectory succeeded")
                    self.server.set_succeeded(R(error_code=R.SUCCESSFUL))
                    return self._hold(joints, end_angles)
                if t > deadline:
                    self._abort(R.GOAL_TOLERANCE_VIOLATED, f"{why} {tol.goal_time:.2f} s after the trajectory's end")
                    return self._hold(joints, end_angles)
            self._command(joints, desired, dict(zip(joints, vel)), errors, acc, t)
            rate.sleep()

    # ----------------------------------------------------------------- commands
    def _command(self, joints: list[str], desired: dict, vel: dict, errors: dict, acc: Any, t: float) -> None:
        if self.mode == "velocity":
            dt = 1.0 / self.rate
            out = {}
            for j in joints:
                kp, ki, kd = self._gains.get(j, (2.0, 0.0, 0.0))
                self._integral[j] += errors[j] * dt
                deriv = (errors[j] - self._last_err.get(j, errors[j])) / dt
                out[j] = vel[j] + kp * errors[j] + ki * self._integral[j] + kd * deriv
            self._last_err = dict(errors)
            self._limb.set_joint_velocities(out)
            return
        self._limb.set_joint_positions(desired, raw=self.mode == "position_w_id")
        if self.mode == "position_w_id":
            self._publish_ff(desired, vel, dict(zip(joints, acc)), t)

    def _publish_ff(self, desired: dict, vel: dict, acc: dict, t: float) -> None:
        """The feed-forward point, in the arm's joint order (joints not in the goal: where they are, at rest)."""
        now = self._limb.joint_angles()
        own = self._limb.joint_names
        self._pub_ff.publish(
            JointTrajectoryPoint(
                positions=[float(desired.get(j, now.get(j, 0.0))) for j in own],
                velocities=[float(vel.get(j, 0.0)) for j in own],
                accelerations=[float(acc.get(j, 0.0)) for j in own],
                time_from_start=rospy.Duration.from_sec(max(t, 0.0)),
            )
        )

    def _feedback(self, joints: list[str], pos: Any, vel: Any, acc: Any, actual: dict, t: float) -> None:  # noqa: ANN401
        fb = FollowJointTrajectoryFeedback()
        fb.header.stamp = rospy.Time.now()
        fb.joint_names = joints
        stamp = rospy.Duration.from_sec(max(t, 0.0))
        speeds = self._limb.joint_velocities()
        fb.desired = JointTrajectoryPoint(
            positions=[float(x) for x in pos],
            velocities=[float(x) for x in vel],
            accelerations=[float(x) for x in acc],
            time_from_start=stamp,
        )
        fb.actual = JointTrajectoryPoint(
            positions=[actual[j] for j in joints],
            velocities=[speeds.get(j, 0.0) for j in joints],
            time_from_start=stamp,
        )
        fb.error = JointTrajectoryPoint(
            positions=[float(p) - actual[j] for p, j in zip(pos, joints)],
            velocities=[float(v) - speeds.get(j, 0.0) for v, j in zip(vel, joints)],
            time_from_start=stamp,
        )
        self.server.publish_feedback(fb)

    def _hold(self, joints: list[str], angles: dict[str, float]) -> None:
        """Keep the arm at ``angles`` until a new goal, shutdown, a disabled robot or a squeezed cuff."""
        target = {j: float(angles[j]) for j in joints}
        zero = {j: 0.0 for j in joints}
        rate = rospy.Rate(self.rate)
        while self._alive and not rospy.is_shutdown() and not self.server.is_new_goal_available():
            if not self._robot.enabled:
                return
            if self._cuff:  # the user takes the arm by hand
                self._limb.exit_control_mode()
                return
            if self.mode == "velocity":
                self._limb.set_joint_velocities(zero)
            else:
                self._limb.set_joint_positions(target, raw=self.mode == "position_w_id")
            rate.sleep()


def serve(sides: list[str], mode: str, rate: float, interpolation: str) -> list[JointTrajectoryActionServer]:
    """Start one server per side (after ``rospy.init_node``); they shut down with ROS."""
    robot = Robot()
    servers = [JointTrajectoryActionServer(s, robot, mode, rate, interpolation) for s in sides]
    rospy.on_shutdown(lambda: [s.shutdown() for s in servers])
    return servers
