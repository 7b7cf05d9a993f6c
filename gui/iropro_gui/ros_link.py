"""ROS side of the GUI: joint states into the scene, robot status, Enable and the stop button's arm hold.

Why the status is derived from the age of /robot/state: a crashed simulator (or an unplugged
robot) sends nothing, so only silence tells; when it comes back, the subscriptions reconnect by
themselves (the master re-announces the publisher) and the status turns "connected" again. A
restarted robot starts disabled, so the "Enable robot" button appears whenever the robot is
connected but not enabled: the user recovers from the page, without a terminal.

The GUI also starts with no robot at all (issue 17 item 8): the status says *disconnected*, and
when ``/robot/state`` first arrives the link connects the GUI's robot port
(:class:`~iropro_gui.lazy_robot.RobotWhenUp`, which enables the robot) in the background.
"""

from __future__ import annotations

import re
import threading
import time
from typing import TYPE_CHECKING

import rospy
from baxter_core_msgs.msg import AssemblyState
from sensor_msgs.msg import JointState

from iropro_baxter.core.baxter import SIDES

from .app import GuiApp

if TYPE_CHECKING:
    from .lazy_robot import RobotWhenUp

STATE_TIMEOUT = 1.0  # s without /robot/state → "disconnected"
RETRY_CONNECT = 3.0  # s between attempts to connect the robot port while the robot is there


class RosLink:
    """Subscriptions that feed the app; only stores data and sets status (never blocks)."""

    def __init__(self, app: GuiApp, robot_io: RobotWhenUp | None = None) -> None:
        self.app = app
        self.robot_io = robot_io
        self._connecting = False
        self._next_try = 0.0
        self._said = ""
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
            return (
                "<span style='color:#b00'>disconnected</span> (no robot yet: start the simulator or the robot; "
                "the GUI connects by itself)"
            )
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
            text = self.status_text()
            self.app.set_robot_status(text)
            self._log_status(text)
            self.connect_when_up()
            want = self.needs_enable()
            if self.enable_button.visible != want:
                self.enable_button.visible = want
            time.sleep(0.2)

    def _log_status(self, text: str) -> None:
        """Each change of the status line in the node's log too (plain text, ages cut off)."""
        plain = re.sub(r"<[^>]+>", "", text).split(" (")[0]
        if plain != self._said:
            self._said = plain
            rospy.loginfo(f"iropro_gui: robot {plain}")

    def connect_when_up(self) -> None:
        """Connect the robot port in the background once the robot is there (never blocks)."""
        io = self.robot_io
        if io is None or io.connected or self._connecting or time.monotonic() < self._next_try:
            return
        with self._lock:
            fresh = self._state is not None and time.monotonic() - self._last_state <= STATE_TIMEOUT
        if not fresh:
            return
        self._connecting = True
        threading.Thread(target=self._connect, args=(io,), name="gui-connect-robot", daemon=True).start()

    def _connect(self, io: RobotWhenUp) -> None:
        try:
            io.connect()
            rospy.loginfo("iropro_gui: robot port connected")
        except Exception as e:  # e.g. the robot went away again, or it would not enable: retry later
            rospy.logwarn(f"iropro_gui: could not connect to the robot yet ({e}); retrying in {RETRY_CONNECT:.0f} s")
            self._next_try = time.monotonic() + RETRY_CONNECT
        finally:
            self._connecting = False
