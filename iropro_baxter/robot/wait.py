"""Polling with a deadline on ROS time (so it also works under /use_sim_time), and robot liveness.

Under sim time the simulator may run 10-20x faster than the wall clock, but connecting to a topic
takes wall time. A wait therefore ends only when ``timeout`` has passed on *both* clocks: the
budget is the same as on a real robot, and a fast simulation cannot starve a connection.

Why the polling sleeps on the wall clock: under sim time ``rospy.Rate.sleep`` waits for ``/clock``
to advance, so when the simulator dies (kill -9, crash) the clock freezes and every wait would
hang for ever. A :class:`Heartbeat` measures the silence of a state topic on the wall clock; a wait
given one raises :class:`RobotLost` ("no /robot/joint_states for 3.1 s") instead of hanging.
Sim time that jumps backwards (the simulator restarted from t = 0) is tolerated: only forward
steps count towards the ROS-time budget, and a ROS clock frozen for ``LOST_AFTER`` s no longer
holds a wait open (the wall-clock budget alone decides then).
"""

from __future__ import annotations

import time
from typing import Any, Callable, Optional, Sequence

import rospy

from ..core.errors import IroproRobotError
from .sim_lease import clock_held, time_passing

#: s of wall clock :func:`await_connections` waits at most (a robot's topics connect in < 0.2 s).
CONNECT_TIMEOUT = 2.0
#: Wall-clock seconds without a state message after which the robot counts as lost. The robot and
#: baxter_sim publish their state at 100 Hz; 3 s tolerates a heavily loaded machine.
LOST_AFTER = 3.0


class RobotTimeout(IroproRobotError, TimeoutError):
    """The robot did not reach the expected state in time; the message says what was awaited."""


class RobotLost(RobotTimeout):
    """The robot stopped publishing its state (crashed, hung, unplugged, or baxter_sim was killed).

    ``silent_s`` is how long the topic ``topic`` has been silent (wall clock).
    """

    def __init__(self, topic: str, silent_s: float) -> None:
        super().__init__(
            f"robot lost: no {topic} for {silent_s:.1f} s (is the robot or baxter_sim running, "
            "and the network up? start it again, then retry)"
        )
        self.topic, self.silent_s = topic, silent_s

    #: Marker read by the ROS-free plan executor (it cannot import this module).
    robot_lost = True


class ServiceLost(RobotTimeout):
    """A robot service (e.g. IK) does not answer: its node is gone. Counts as a lost robot."""

    robot_lost = True


class Heartbeat:
    """Wall-clock time of the last message on a state topic; call :meth:`beat` from its callback."""

    def __init__(self, topic: str, lost_after: float = LOST_AFTER) -> None:
        self.topic, self.lost_after = topic, lost_after
        self._last: Optional[float] = None
        self._created = time.monotonic()

    def beat(self) -> None:
        self._last = time.monotonic()

    def silent_for(self) -> float:
        """Seconds since the last message (since creation when none came yet)."""
        return time.monotonic() - (self._last if self._last is not None else self._created)

    def alive(self) -> bool:
        return self.silent_for() <= self.lost_after

    def check(self) -> None:
        """Raise :class:`RobotLost` when the topic has been silent longer than ``lost_after``."""
        silent = self.silent_for()
        if silent > self.lost_after:
            raise RobotLost(self.topic, silent)


def wait_for(
    test: Callable[[], bool],
    timeout: float,
    what: str,
    rate: float = 100.0,
    body: Optional[Callable[[], None]] = None,
    heartbeat: Optional[Heartbeat] = None,
) -> None:
    """Poll ``test`` at ``rate`` Hz (wall clock, running ``body`` each time) until it holds, else raise.

    Raises:
        RobotTimeout: after ``timeout`` seconds of ROS time and of wall time, naming ``what``.
        RobotLost: when ``heartbeat``'s topic is silent for longer than its ``lost_after``.
    """
    if test():
        return
    with time_passing():  # held for a computation, this process's clock must run while it waits
        _poll(test, timeout, what, rate, body, heartbeat)


def await_connections(endpoints: Sequence[Any], timeout: float = CONNECT_TIMEOUT) -> bool:
    """Wait (wall clock, at most ``timeout`` s) until every rospy Publisher and Subscriber in
    ``endpoints`` has a peer; True if they all do. Never raises: the waits for the first
    messages after it name what is missing.

    Why, and why with the clock held (:func:`~iropro_baxter.robot.sim_lease.clock_held`):
    connecting to a topic takes wall time only (the master, then a TCP handshake), 0.1-0.2 s,
    and a simulator that ran on meanwhile did 1-1.6 s of sim time nobody needed at every new
    limb or gripper. And a command published before its subscriber is connected is lost (a
    gripper's first configure, its first command until the next repeat)."""
    end = time.monotonic() + timeout
    with clock_held():
        while not all(e.get_num_connections() > 0 for e in endpoints):
            if time.monotonic() > end or rospy.is_shutdown():
                return False
            time.sleep(0.002)
    return True


def _poll(
    test: Callable[[], bool],
    timeout: float,
    what: str,
    rate: float,
    body: Optional[Callable[[], None]],
    heartbeat: Optional[Heartbeat],
) -> None:
    wall_deadline = time.monotonic() + timeout
    ros_elapsed, ros_last = 0.0, rospy.get_time()
    ros_moved = time.monotonic()
    period = 1.0 / rate
    while not test():
        if rospy.is_shutdown():
            raise RobotTimeout(f"ROS shut down while waiting for {what}")
        now, wall = rospy.get_time(), time.monotonic()
        if now > ros_last:
            ros_elapsed += now - ros_last
            ros_moved = wall
        ros_last = now  # a jump back (simulator restarted at t = 0) costs nothing
        ros_done = ros_elapsed > timeout or wall - ros_moved > LOST_AFTER  # a frozen clock cannot hold us
        if ros_done and wall > wall_deadline:
            raise RobotTimeout(f"timed out after {timeout:.1f} s waiting for {what}")
        if heartbeat is not None:
            heartbeat.check()
        if body is not None:
            body()
        time.sleep(period)
