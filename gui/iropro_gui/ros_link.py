"""ROS side of the GUI: joint states into the scene, robot status, the stop button's arm hold."""

from __future__ import annotations

import threading
import time

import rospy
from baxter_core_msgs.msg import AssemblyState
from sensor_msgs.msg import JointState

from .app import GuiApp

STATE_TIMEOUT = 1.0  # s without /robot/state → "disconnected"


class RosLink:
    """Subscriptions that feed the app; only stores data and sets status (never blocks)."""

    def __init__(self, app: GuiApp) -> None:
        self.app = app
        self._last_state = 0.0
        self._state: AssemblyState | None = None
        self._lock = threading.Lock()
        rospy.Subscriber("/robot/joint_states", JointState, self._on_joints, queue_size=1)
        rospy.Subscriber("/robot/state", AssemblyState, self._on_state, queue_size=1)
        try:  # detected objects (latched by the perception node) drawn as boxes
            from iropro_msgs.msg import Landmarks

            rospy.Subscriber("/iropro/landmarks", Landmarks, self._on_landmarks, queue_size=1)
        except ImportError as e:
            rospy.logwarn(f"iropro_gui: no iropro_msgs ({e}); detected objects are shown only after Detect")
        app.stop_handlers.append(self.hold_arms)

    def _on_joints(self, msg: JointState) -> None:
        self.app.scene.set_joints(msg.name, msg.position)

    def _on_landmarks(self, msg: "object") -> None:
        from iropro_baxter.robot.perception import landmark_from_msg

        self.app.scene.set_landmarks([landmark_from_msg(m) for m in msg.landmarks])  # type: ignore[attr-defined]

    def _on_state(self, msg: AssemblyState) -> None:
        with self._lock:
            self._state, self._last_state = msg, time.monotonic()

    def status_text(self) -> str:
        with self._lock:
            s, age = self._state, time.monotonic() - self._last_state
        if s is None:
            return "waiting for the robot (no /robot/state yet)"
        if age > STATE_TIMEOUT:
            return f"<span style='color:#b00'>disconnected</span> (no state for {age:.0f} s)"
        if s.stopped:
            return "<span style='color:#b00'>stopped</span> (press Enable to reset and enable)"
        return "enabled" if s.enabled else "disabled"

    def hold_arms(self) -> None:
        """Hold both arms where they are (POSITION mode at the current angles)."""
        from iropro_baxter.robot import Limb

        for side in ("left", "right"):
            try:
                Limb(side, timeout=0.5).exit_control_mode()
            except Exception as e:
                rospy.logwarn(f"iropro_gui: could not hold the {side} arm: {e}")

    def spin(self) -> None:
        rate = rospy.Rate(5)
        while not rospy.is_shutdown():
            self.app.set_robot_status(self.status_text())
            try:
                rate.sleep()
            except rospy.ROSInterruptException:
                break
