"""``/robot/head/head_action`` (control_msgs/SingleJointPosition): pan Baxter's head, in Python 3.

Upstream behaviour and parameters (``HeadActionServer.cfg``, read at every goal): ``position`` is
the pan angle (rad), ``max_velocity`` the speed ratio 0-1 (below 0: 1.0). The server re-sends
the pan command at 20 Hz until the pan is within ``~goal`` rad (0.1396, the SDK's 8 degree
tolerance) of the target, then succeeds; after ``~timeout`` s (5; negative: no limit) it
aborts. Feedback carries the pan, its speed and the error. A cancel preempts at once (the
head then stays wherever it got to).
"""

from __future__ import annotations

import math
import threading
from typing import Any, Optional

import actionlib
import rospy
from baxter_core_msgs.msg import HeadPanCommand, HeadState
from control_msgs.msg import SingleJointPositionAction, SingleJointPositionFeedback, SingleJointPositionResult

from ..wait import wait_for

HEAD_PAN_ANGLE_TOLERANCE = 0.1396263401  # rad (8 degrees), the SDK's settings.HEAD_PAN_ANGLE_TOLERANCE
PAN_LIMIT = 1.5707963  # rad either way (URDF head_pan limits)
RATE = 20.0  # Hz


class HeadActionServer:
    """The head pan action; needs ``/robot/head/head_state``."""

    def __init__(self) -> None:
        self._state: Optional[HeadState] = None
        self._lock = threading.Lock()
        self._prev: Optional[tuple[float, float]] = None  # (time, pan) for the speed in the feedback
        self._sub = rospy.Subscriber("/robot/head/head_state", HeadState, self._on_state, queue_size=1)
        self._pub = rospy.Publisher("/robot/head/command_head_pan", HeadPanCommand, queue_size=10)
        wait_for(lambda: self._state is not None, 5.0, "/robot/head/head_state")
        self.server = actionlib.SimpleActionServer(
            "/robot/head/head_action", SingleJointPositionAction, execute_cb=self._execute, auto_start=False
        )
        self.server.start()

    def _on_state(self, msg: HeadState) -> None:
        with self._lock:
            self._state = msg

    def pan(self) -> float:
        with self._lock:
            assert self._state is not None
            return float(self._state.pan)

    def _params(self) -> tuple[float, float]:
        mine = rospy.get_param("~", {})
        out = []
        for key, default in (("timeout", 5.0), ("goal", HEAD_PAN_ANGLE_TOLERANCE)):
            try:
                out.append(float(mine.get(key, default)))
            except (TypeError, ValueError):
                raise ValueError(f"parameter ~{key} must be a number, got {mine.get(key)!r}") from None
        return out[0], out[1]

    def _feedback(self, target: float) -> SingleJointPositionFeedback:
        now, pan = rospy.get_time(), self.pan()
        speed = 0.0
        if self._prev is not None and now > self._prev[0]:
            speed = (pan - self._prev[1]) / (now - self._prev[0])
        self._prev = (now, pan)
        fb = SingleJointPositionFeedback(position=pan, velocity=speed, error=target - pan)
        fb.header.stamp = rospy.Time.now()
        return fb

    def _execute(self, goal: Any) -> None:
        target, ratio = float(goal.position), float(goal.max_velocity)
        try:
            timeout, dead_zone = self._params()
        except ValueError as e:
            self.server.set_aborted(SingleJointPositionResult(), str(e))
            return
        if not math.isfinite(target) or abs(target) > PAN_LIMIT:
            why = f"position must be a pan angle within +-{PAN_LIMIT:.4f} rad, got {target}"
            self.server.set_aborted(SingleJointPositionResult(), why)
            return
        if not math.isfinite(ratio) or ratio < HeadPanCommand.MIN_SPEED_RATIO:
            ratio = HeadPanCommand.MAX_SPEED_RATIO
        ratio = min(ratio, HeadPanCommand.MAX_SPEED_RATIO)
        cmd = HeadPanCommand(target=target, speed_ratio=ratio, enable_pan_request=HeadPanCommand.REQUEST_PAN_ENABLE)
        start, rate = rospy.get_time(), rospy.Rate(RATE)
        self._prev = None
        while not rospy.is_shutdown() and (timeout < 0 or rospy.get_time() - start < timeout):
            fb = self._feedback(target)
            if self.server.is_preempt_requested():
                self.server.set_preempted(SingleJointPositionResult(), "preempted")
                return
            self.server.publish_feedback(fb)
            if abs(fb.error) < dead_zone:
                self.server.set_succeeded(SingleJointPositionResult())
                return
            self._pub.publish(cmd)
            rate.sleep()
        why = f"the head did not reach pan {target:.3f} rad within {timeout:.1f} s (is the robot enabled?)"
        rospy.logerr(f"{rospy.get_name()}: {why}")
        self.server.set_aborted(SingleJointPositionResult(), why)
