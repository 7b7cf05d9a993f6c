"""Set-point streams played inside the simulator's loop: the sim-time fast path for planned motions.

Why: a client that streams a planned motion sends one POSITION set-point per 10 ms tick and, in
sim-time mode, holds the clock to its stream (``robot/sim_lease.py`` :class:`Pacer`), so every
tick costs a round trip between two processes. Measured on Table I task 1: 24 s of sim time of
streaming took 4.2-5 s of wall clock (~5x real time) where the simulator alone steps at ~15x.
Here the client sends the whole stream at once, the set-points the tick would have received,
and the simulator applies point k at the k-th tick after the stream arrived, exactly as if they
had come one by one on ``/robot/limb/<side>/joint_command`` in POSITION mode: same set-points,
same ticks, same physics, no round trips.

Interface (baxter_sim only; a real Baxter has none, and clients stream themselves there):

* ``/baxter_sim/limb/<side>/stream`` (trajectory_msgs/JointTrajectory, in): one point per tick,
  positions only, for joints of that arm; ``header.frame_id`` is the stream's id (any string).
* ``/baxter_sim/limb/<side>/stream_state`` (actionlib_msgs/GoalStatus, out, latched):
  ``goal_id.id`` the stream's id; ACTIVE when it starts (``goal_id.stamp``: the sim time
  at which its last point's tick ends), SUCCEEDED once its last point was
  applied (the arm then holds that set-point), PREEMPTED when a RAW_POSITION, VELOCITY or
  TORQUE command for the arm came (a halt's hold, a stop, another controller; a POSITION command
  is overridden by the tick's point, as a streaming client's next set-point would), ABORTED
  when the robot is disabled or the simulator reset, REJECTED for a malformed stream (``text``
  says what and how to fix it).

Threading: messages go through :class:`~baxter_sim.ros_bridge.SdkBridge`'s inbox, so a stream
and the joint commands around it are applied in the order they arrived, on the main thread.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, Optional

import rospy
from actionlib_msgs.msg import GoalID, GoalStatus
from baxter_core_msgs.msg import JointCommand
from trajectory_msgs.msg import JointTrajectory

from iropro_baxter.core.baxter import SIDES, arm_joint_names
from iropro_baxter.robot.sim_stream import STATE_TOPIC, STREAM_TOPIC

#: Points one stream may hold (10 min of motion at 100 Hz).
MAX_POINTS = 60_000


@dataclass
class _Stream:
    id: str
    names: list[str]
    points: list[tuple[float, ...]]
    next: int = 0


def stream_problem(msg: JointTrajectory, allowed: set[str]) -> Optional[str]:
    """Why ``msg`` cannot be played on an arm with joints ``allowed``, or None."""
    names = list(msg.joint_names)
    if not names:
        return "no joints named; name the arm's joints in joint_names"
    unknown = [n for n in names if n not in allowed]
    if unknown:
        return f"unknown joint name(s) {unknown[:5]}; this arm's joints are {sorted(allowed)}"
    if len(set(names)) != len(names):
        return "a joint is named twice in joint_names"
    if not msg.points:
        return "the stream has no points; send one point per 10 ms tick"
    if len(msg.points) > MAX_POINTS:
        return f"{len(msg.points)} points is more than {MAX_POINTS}; split the motion"
    for k, p in enumerate(msg.points):
        if len(p.positions) != len(names):
            return f"point {k} has {len(p.positions)} positions for {len(names)} joints"
        if not all(math.isfinite(v) for v in p.positions):
            return f"point {k} has a non-finite position (NaN or inf)"
    return None


class StreamPlayer:
    """Plays one stream per arm, one point per tick (see the module docstring)."""

    def __init__(self, bridge: Any, sync_publish: bool = False) -> None:
        self.bridge = bridge
        self._active: dict[str, _Stream] = {}
        self._allowed = {side: set(arm_joint_names(side)) for side in SIDES}
        q = None if sync_publish else 10  # sim time: sent at once, the client waits for it
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SyntaxWarning)  # rospy's note on queue_size=None
            self._pub = {
                side: rospy.Publisher(STATE_TOPIC.format(side=side), GoalStatus, queue_size=q, latch=True)
                for side in SIDES
            }
        for side in SIDES:
            bridge.subscribe(STREAM_TOPIC.format(side=side), JointTrajectory, lambda m, s=side: self._on_stream(s, m))
        bridge.on_joint_command = self._on_command

    def _state(self, side: str, stream_id: str, status: int, text: str = "", at: Optional[float] = None) -> None:
        stamp = rospy.Time.from_sec(at) if at is not None else rospy.Time.now()
        self._pub[side].publish(GoalStatus(goal_id=GoalID(stamp=stamp, id=stream_id), status=status, text=text))

    def _on_stream(self, side: str, msg: JointTrajectory) -> None:
        """A new stream (main thread, in arrival order): replaces the arm's current one."""
        stream_id = msg.header.frame_id
        problem = stream_problem(msg, self._allowed[side])
        if problem:
            rospy.logwarn_throttle_identical(1.0, f"baxter_sim: stream {stream_id!r} on {side} refused: {problem}")
            self._state(side, stream_id, GoalStatus.REJECTED, problem)
            return
        if not self.bridge.robot.enabled:
            self._state(side, stream_id, GoalStatus.REJECTED, "the robot is disabled: enable it first")
            return
        self._end(side, GoalStatus.PREEMPTED, "a new stream for the arm replaced it")
        self._active[side] = _Stream(stream_id, list(msg.joint_names), [tuple(p.positions) for p in msg.points])
        # stamped with the sim time at which the last point's tick ends: the client holds the
        # clock there until it has seen the end (robot/sim_stream.py)
        end = self.bridge.world.time + len(msg.points) * self.bridge.world.dt
        self._state(side, stream_id, GoalStatus.ACTIVE, at=end)

    def _on_command(self, side: str, mode: int) -> None:
        """A joint command for ``side`` was applied. A RAW_POSITION, VELOCITY or TORQUE command
        (a halt's hold, a stop, another controller) ends the stream. A POSITION command does not:
        it is what the stream itself sends, this tick's point overrides it as a streaming client's
        next set-point would, and one the client sent before the stream (its last arrival command)
        may arrive after it, on another connection."""
        if mode != JointCommand.POSITION_MODE:
            self._end(side, GoalStatus.PREEMPTED, f"a command on /robot/limb/{side}/joint_command came first")

    def _end(self, side: str, status: int, text: str = "") -> None:
        s = self._active.pop(side, None)
        if s is not None:
            self._state(side, s.id, status, text)

    def abort_all(self, why: str) -> None:
        """End every stream (the simulator reset: its world is gone)."""
        for side in list(self._active):
            self._end(side, GoalStatus.ABORTED, why)

    def step(self) -> None:
        """Apply this tick's point of each stream (main thread, after the queued commands)."""
        for side in list(self._active):
            if not self.bridge.robot.enabled:
                self._end(side, GoalStatus.ABORTED, "the robot was disabled during the stream")
                continue
            s = self._active[side]
            self.bridge.world.arm(side).set_positions(dict(zip(s.names, s.points[s.next])), raw=False)
            s.next += 1
            if s.next == len(s.points):
                self._end(side, GoalStatus.SUCCEEDED)
