"""Enable / disable / reset / stop the robot (``/robot/state`` and ``/robot/set_super_*``)."""

from __future__ import annotations

import re
import threading
from typing import Optional

import rospy
from baxter_core_msgs.msg import AssemblyState
from std_msgs.msg import Bool, Empty

from .wait import LOST_AFTER, Heartbeat, RobotTimeout, wait_for

SUPPORTED_VERSIONS = ("1.2.0",)


class Robot:
    """The robot's enable state machine, as the SDK's ``RobotEnable`` but with clear errors."""

    def __init__(self, versioned: bool = True, timeout: float = 2.0, lost_after: float = LOST_AFTER) -> None:
        self._state: Optional[AssemblyState] = None
        self.heartbeat = Heartbeat("/robot/state", lost_after)
        self._lock = threading.Lock()
        self._sub = rospy.Subscriber("/robot/state", AssemblyState, self._on_state)
        self._pub_enable = rospy.Publisher("/robot/set_super_enable", Bool, queue_size=10)
        self._pub_reset = rospy.Publisher("/robot/set_super_reset", Empty, queue_size=10)
        self._pub_stop = rospy.Publisher("/robot/set_super_stop", Empty, queue_size=10)
        wait_for(
            lambda: self._state is not None,
            timeout,
            "/robot/state (is the robot or baxter_sim running, and ROS_MASTER_URI right?)",
        )
        if versioned:
            version = str(rospy.get_param("/rethink/software_version", ""))
            m = re.match(r"^([0-9]+)\.([0-9]+)\.([0-9]+)", version)
            if not m or m.group(0) not in SUPPORTED_VERSIONS:
                raise RuntimeError(
                    f"robot software version {version!r} is not supported (supported: {', '.join(SUPPORTED_VERSIONS)})"
                )

    def _on_state(self, msg: AssemblyState) -> None:
        self.heartbeat.beat()
        with self._lock:
            self._state = msg

    def state(self) -> AssemblyState:
        """The latest ``/robot/state``."""
        with self._lock:
            assert self._state is not None
            return self._state

    def alive(self) -> bool:
        """True while ``/robot/state`` arrives (a robot or baxter_sim is connected and running)."""
        return self._state is not None and self.heartbeat.alive()

    def wait_alive(self, timeout: float = 10.0) -> None:
        """Wait until ``/robot/state`` arrives again (e.g. after a simulator restart); raises RobotTimeout."""
        wait_for(self.heartbeat.alive, timeout, "/robot/state (is the robot or baxter_sim running?)", rate=20.0)

    @property
    def enabled(self) -> bool:
        return bool(self.state().enabled)

    def enable(self, timeout: float = 2.0) -> None:
        """Enable the motors (resets first if the robot is stopped)."""
        if self.state().stopped:
            self.reset()
        wait_for(
            lambda: self.state().enabled,
            timeout,
            "the robot to enable",
            body=lambda: self._pub_enable.publish(True),
            heartbeat=self.heartbeat,
        )

    def disable(self, timeout: float = 5.0) -> None:
        wait_for(
            lambda: not self.state().enabled,
            timeout,
            "the robot to disable",
            body=lambda: self._pub_enable.publish(False),
        )

    def reset(self, timeout: float = 3.0) -> None:
        """Clear errors and a software stop; the robot ends disabled."""
        s = self.state()
        if s.stopped and s.estop_button == AssemblyState.ESTOP_BUTTON_PRESSED:
            raise RobotTimeout("the e-stop button is pressed: release it, then reset")

        def is_reset() -> bool:
            s = self.state()
            return not (s.enabled or s.stopped or s.error or s.estop_button or s.estop_source)

        wait_for(is_reset, timeout, "the robot to reset", body=self._pub_reset.publish)

    def stop(self, timeout: float = 3.0) -> None:
        """Software e-stop: motors off, robot stopped until reset."""
        wait_for(lambda: self.state().stopped, timeout, "the robot to stop", body=self._pub_stop.publish)
