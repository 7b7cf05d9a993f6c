"""Polling with a deadline on ROS time (so it also works under /use_sim_time)."""

from __future__ import annotations

from typing import Callable, Optional

import rospy


class RobotTimeout(TimeoutError):
    """The robot did not reach the expected state in time; the message says what was awaited."""


def wait_for(test: Callable[[], bool], timeout: float, what: str, rate: float = 100.0,
             body: Optional[Callable[[], None]] = None) -> None:
    """Poll ``test`` at ``rate`` Hz (running ``body`` each time) until it holds, else raise.

    Raises:
        RobotTimeout: after ``timeout`` seconds of ROS time, naming ``what``.
    """
    deadline = rospy.get_time() + timeout
    r = rospy.Rate(rate)
    while not test():
        if rospy.is_shutdown():
            raise RobotTimeout(f"ROS shut down while waiting for {what}")
        if rospy.get_time() > deadline:
            raise RobotTimeout(f"timed out after {timeout:.1f} s waiting for {what}")
        if body is not None:
            body()
        r.sleep()
