"""ROS side of the GUI: joint states into the scene, robot status, Enable and the stop button's arm hold.

Why the status is derived from the age of /robot/state: a crashed simulator (or an unplugged
robot) sends nothing, so only silence tells; when it comes back, the subscriptions reconnect by
themselves (the master re-announces the publisher) and the status turns "connected" again. A
restarted robot starts disabled, so the "Enable robot" button appears whenever the robot is
connected but not enabled: the user recovers from the page, without a terminal.
"""

from __future__ import annotations

import threading
import time

import rospy
from baxter_core_msgs.msg import AssemblyState
from sensor_msgs.msg import JointState

from iropro_baxter.core.baxter import SIDES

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
        self._robot: object = None
        self.enable_button = app.server.gui.add_button(
            "Enable robot",
            order=2.5,
            color="green",
            visible=False,
            hint="Reset and enable Baxter's motors (after a restart or a stop)",
        )
        self.enable_button.on_click(lambda _: app.jobs.submit("Enabling the robot", lambda job: self.enable()))

    def _on_joints(self, msg: JointState) -> None:
        self.app.scene.set_joints(msg.name, msg.position)

    def _on_landmarks(self, msg: object) -> None:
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
            return (
                f"<span style='color:#b00'>disconnected</span> (no state for {age:.0f} s: is the simulator "
                "or the robot running? The GUI reconnects by itself)"
            )
        if s.stopped:
            return "connected, <span style='color:#b00'>stopped</span> (press Enable robot to reset and enable)"
        return "connected, enabled" if s.enabled else "connected, disabled (press Enable robot)"

    def needs_enable(self) -> bool:
        """Connected but the motors are off (fresh start, restart, stop): offer the Enable button."""
        with self._lock:
            s, age = self._state, time.monotonic() - self._last_state
        return s is not None and age <= STATE_TIMEOUT and not s.enabled

    def enable(self) -> None:
        """The Enable button (a job): reset if stopped, then enable."""
        from iropro_baxter.robot import Robot

        if self._robot is None:
            self._robot = Robot()
        self._robot.enable(timeout=5.0)  # type: ignore[attr-defined]

    def hold_arms(self) -> None:
        """Hold both arms where they are (POSITION mode at the current angles)."""
        from iropro_baxter.robot import Limb

        for side in SIDES:
            try:
                Limb(side, timeout=0.5).exit_control_mode()
            except Exception as e:
                rospy.logwarn(f"iropro_gui: could not hold the {side} arm: {e}")

    def spin(self) -> None:
        """Refresh the status at 5 Hz of *wall* time: with sim time a dead simulator stops /clock,
        and a rospy.Rate would then sleep forever instead of reporting "disconnected"."""
        while not rospy.is_shutdown() and self.app.running:
            self.app.set_robot_status(self.status_text())
            want = self.needs_enable()
            if self.enable_button.visible != want:
                self.enable_button.visible = want
            time.sleep(0.2)
