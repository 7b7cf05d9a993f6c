"""Polling with a deadline on ROS time (so it also works under /use_sim_time).

Under sim time the simulator may run 10-20x faster than the wall clock, but connecting to a topic
takes wall time. A wait therefore ends only when ``timeout`` has passed on *both* clocks: the
budget is the same as on a real robot, and a fast simulation cannot starve a connection.
"""

from __future__ import annotations

import time
from typing import Callable, Optional

import rospy


class RobotTimeout(TimeoutError):
    """The robot did not reach the expected state in time; the message says what was awaited."""


def wait_for(test: Callable[[], bool], timeout: float, what: str, rate: float = 100.0,
             body: Optional[Callable[[], None]] = None) -> None:
    """Poll ``test`` at ``rate`` Hz (running ``body`` each time) until it holds, else raise.

    Raises:
        RobotTimeout: after ``timeout`` seconds of ROS time and of wall time, naming ``what``.
    """
    deadline = rospy.get_time() + timeout
    wall_deadline = time.monotonic() + timeout
    r = rospy.Rate(rate)
    while not test():
        if rospy.is_shutdown():
            raise RobotTimeout(f"ROS shut down while waiting for {what}")
        if rospy.get_time() > deadline and time.monotonic() > wall_deadline:
            raise RobotTimeout(f"timed out after {timeout:.1f} s waiting for {what}")
        if body is not None:
            body()
        r.sleep()
