"""Planned motions played inside baxter_sim's loop (sim time only): the client side.

Why: streaming a motion from this process costs, in sim-time mode, one round trip per 10 ms tick
(the stream holds the simulator's clock to its set-points, ``sim_lease.Pacer``); on Table I task 1
that was 24 s of sim time in 4.2-5 s of wall clock. baxter_sim can play the same set-points
itself, one per tick (``baxter_sim/ros_stream.py``): :func:`sim_streams` returns the client when
it can (sim time, the simulator listens on the stream topic, ``IROPRO_SIM_STREAM`` is not
``0``), and ``io.stream_trajectory`` sends the whole motion at once. The set-points are the ones
the tick-by-tick stream sends (:func:`set_points`), so the motion is the same; a real robot has
no such topic and is streamed to as before.

Topics (names shared with the simulator): ``/baxter_sim/limb/<side>/stream``
(trajectory_msgs/JointTrajectory, one point per tick, ``header.frame_id`` = the stream's id) and
``/baxter_sim/limb/<side>/stream_state`` (actionlib_msgs/GoalStatus, latched).
"""

from __future__ import annotations

import itertools
import os
import threading
import time
import warnings
from typing import Any, Callable, Optional

import rospy
from actionlib_msgs.msg import GoalStatus
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from ..core.ports import ArmTrajectory
from .sim_lease import clock_held, current_lease

STREAM_TOPIC = "/baxter_sim/limb/{side}/stream"
STATE_TOPIC = "/baxter_sim/limb/{side}/stream_state"
#: Environment variable: ``0`` makes this process stream tick by tick even when the simulator
#: could play the motion (to compare the two, or to rule the fast path out).
ENV = "IROPRO_SIM_STREAM"
#: s of wall clock to wait for the simulator's stream topics to connect on first use.
CONNECT_S = 3.0
#: Final states of a stream.
ENDED = (GoalStatus.SUCCEEDED, GoalStatus.PREEMPTED, GoalStatus.ABORTED, GoalStatus.REJECTED)


def set_points(motion: ArmTrajectory, period: float) -> list[tuple[float, ...]]:
    """The set-points a tick-by-tick stream sends for ``motion``: at t = 0, period, 2 period, ...
    up to and including the first t at or past the end (``io._stream`` on an unloaded clock)."""
    traj, out, t = motion.trajectory, [], 0.0
    while True:
        out.append(tuple(float(v) for v in traj.at(t).positions))
        if t >= traj.duration:
            return out
        t += period


class SimStreams:
    """This process's stream publishers and state subscribers, one pair per arm (lazily)."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._states: dict[str, tuple[int, str]] = {}
        self._on_active: dict[str, Callable[[float], None]] = {}
        self._pubs: dict[str, Any] = {}
        self._subs: dict[str, Any] = {}
        self._ids = itertools.count(1)
        self._prefix = f"{rospy.get_name()}/{os.getpid()}/"

    def _on_state(self, msg: GoalStatus) -> None:
        with self._cond:
            self._states[msg.goal_id.id] = (int(msg.status), str(msg.text))
            started = self._on_active.pop(msg.goal_id.id, None) if msg.status == GoalStatus.ACTIVE else None
            self._cond.notify_all()
        if started is not None:
            started(msg.goal_id.stamp.to_sec())

    def connected(self, side: str) -> bool:
        """Whether the simulator listens on ``side``'s stream topic and this process hears its
        states (waits up to :data:`CONNECT_S` s of wall clock the first time)."""
        if side not in self._pubs:
            with warnings.catch_warnings():  # queue_size=None: sent in the calling thread, no thread hop
                warnings.simplefilter("ignore", SyntaxWarning)
                self._pubs[side] = rospy.Publisher(
                    STREAM_TOPIC.format(side=side), JointTrajectory, queue_size=None, tcp_nodelay=True
                )
            self._subs[side] = rospy.Subscriber(
                STATE_TOPIC.format(side=side), GoalStatus, self._on_state, queue_size=10, tcp_nodelay=True
            )
            end = time.monotonic() + CONNECT_S
            with clock_held():  # connecting takes no sim time: the first motion starts where it would
                while time.monotonic() < end and not self._up(side):
                    time.sleep(0.01)
        return self._up(side)

    def _up(self, side: str) -> bool:
        return self._pubs[side].get_num_connections() > 0 and self._subs[side].get_num_connections() > 0

    def send(self, motion: ArmTrajectory, period: float, on_active: Callable[[float], None]) -> str:
        """Send ``motion``'s set-points; returns the stream's id for :meth:`wait`. ``on_active``
        gets the sim time at which the stream will end once the simulator has started it (on a
        rospy thread): the caller holds the clock there (``Pacer.reach``), so the world does not
        run on after the motion before this process has seen its end, however loaded it is."""
        msg = JointTrajectory(joint_names=list(motion.names))
        msg.header.frame_id = self._prefix + str(next(self._ids))
        msg.points = [JointTrajectoryPoint(positions=p) for p in set_points(motion, period)]
        with self._cond:
            self._on_active[msg.header.frame_id] = on_active
        self._pubs[motion.arm].publish(msg)
        return msg.header.frame_id

    def wait(self, stream_id: str, wall_max: float) -> Optional[tuple[int, str]]:
        """The stream's state once it ended, or None after ``wall_max`` s (the caller checks halts
        and heartbeats in between and asks again)."""
        end = time.monotonic() + wall_max
        with self._cond:
            while True:
                st = self._states.get(stream_id)
                if st is not None and st[0] in ENDED:
                    del self._states[stream_id]
                    self._on_active.pop(stream_id, None)
                    return st
                left = end - time.monotonic()
                if left <= 0:
                    return None
                self._cond.wait(left)


_streams: Optional[SimStreams] = None
_lock = threading.Lock()


def sim_streams(side: str) -> Optional[SimStreams]:
    """The client when the simulator plays streams for ``side`` (see the module docstring), else None."""
    global _streams
    if current_lease() is None or os.environ.get(ENV, "1") == "0":
        return None
    with _lock:
        if _streams is None:
            _streams = SimStreams()
    return _streams if _streams.connected(side) else None
