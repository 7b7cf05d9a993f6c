"""A Baxter gripper (electric claw or suction cup) over ``/robot/end_effector/<side>_gripper/*``.

Commands follow the SDK protocol: each has ``sender = <node>_<command>`` and a fresh
``sequence``; a blocking call re-sends it until the robot echoes (sender, sequence) in its state,
then waits for the command's own success test (e.g. fingers at the target, or vacuum).
"""

from __future__ import annotations

import json
import threading
from typing import Any, Callable, Optional

import rospy
from baxter_core_msgs.msg import EndEffectorCommand, EndEffectorProperties, EndEffectorState

from ..core.baxter import SIDES
from ..core.errors import IroproRobotError
from .wait import LOST_AFTER, Heartbeat, RobotLost, RobotTimeout, await_connections, wait_for

UI_TYPES = {
    EndEffectorProperties.SUCTION_CUP_GRIPPER: "suction",
    EndEffectorProperties.ELECTRIC_GRIPPER: "electric",
    EndEffectorProperties.PASSIVE_GRIPPER: "custom",
}
ELECTRIC_DEFAULTS = {"velocity": 50.0, "moving_force": 40.0, "holding_force": 30.0, "dead_zone": 5.0}
SUCTION_DEFAULTS = {"vacuum_sensor_threshold": 18.0, "blow_off_seconds": 0.4}


class GripperError(IroproRobotError, RuntimeError):
    """A gripper command is not possible (e.g. not calibrated, no gripper mounted)."""


class Gripper:
    """Gripper on arm ``side``; :meth:`type` is 'electric', 'suction' or 'custom'."""

    def __init__(self, side: str, timeout: float = 5.0, lost_after: float = LOST_AFTER) -> None:
        if side not in SIDES:
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        self.side = side
        ns = f"/robot/end_effector/{side}_gripper"
        self._lock = threading.Lock()
        self._state: Optional[EndEffectorState] = None
        self._props: Optional[EndEffectorProperties] = None
        self._seq = 0
        self.heartbeat = Heartbeat(f"{ns}/state", lost_after)
        self._pub = rospy.Publisher(f"{ns}/command", EndEffectorCommand, queue_size=10, tcp_nodelay=True)
        self._subs = [
            rospy.Subscriber(f"{ns}/state", EndEffectorState, self._on_state, queue_size=1),
            rospy.Subscriber(f"{ns}/properties", EndEffectorProperties, self._on_props, queue_size=1),
        ]
        await_connections([self._pub, *self._subs])  # no sim time while connecting; no lost command
        wait_for(lambda: self._state is not None, timeout, f"{ns}/state")
        wait_for(lambda: self._props is not None, timeout, f"{ns}/properties")
        if self.type() is None:
            raise GripperError(f"{side} gripper reports ui_type {self.properties().ui_type} (no gripper)")
        self.configure()

    def _on_state(self, msg: EndEffectorState) -> None:
        self.heartbeat.beat()
        with self._lock:
            self._state = msg

    def _on_props(self, msg: EndEffectorProperties) -> None:
        with self._lock:
            self._props = msg

    def state(self) -> EndEffectorState:
        with self._lock:
            assert self._state is not None
            return self._state

    def properties(self) -> EndEffectorProperties:
        with self._lock:
            assert self._props is not None
            return self._props

    def type(self) -> Optional[str]:
        return UI_TYPES.get(self.properties().ui_type)

    # ------------------------------------------------------------- protocol
    def command(
        self,
        cmd: str,
        args: Optional[dict] = None,
        block: bool = False,
        timeout: float = 5.0,
        test: Optional[Callable[[], bool]] = None,
    ) -> bool:
        """Send one command; with ``block``, wait for the echo and then for ``test``.

        Returns True when the command was acknowledged and its test held, False on timeout.
        Raises :class:`~iropro_baxter.robot.wait.RobotLost` when the gripper state falls silent.
        """
        self._seq += 1
        msg = EndEffectorCommand(
            id=self.state().id,
            command=cmd,
            args=json.dumps(args) if args else "",
            sender=f"{rospy.get_name()}_{cmd}",
            sequence=self._seq,
        )
        self._pub.publish(msg)
        if not block:
            return True
        start = rospy.get_time()

        def acked() -> bool:
            s = self.state()
            return s.command_sender == msg.sender and s.command_sequence in (msg.sequence, 0)

        try:
            wait_for(
                acked,
                timeout,
                f"{self.side} gripper to acknowledge '{cmd}'",
                body=lambda: self._pub.publish(msg),
                heartbeat=self.heartbeat,
            )
            if test is not None:
                remaining = min(timeout, max(0.5, timeout - (rospy.get_time() - start)))
                wait_for(test, remaining, f"{self.side} gripper to finish '{cmd}'", heartbeat=self.heartbeat)
        except RobotLost:
            raise
        except RobotTimeout:
            return False
        return True

    def configure(self, **params: float) -> None:
        """Store gripper parameters (velocity, forces, dead zone; or suction threshold/blow-off)."""
        kind = self.type()
        base = dict(ELECTRIC_DEFAULTS if kind == "electric" else SUCTION_DEFAULTS if kind == "suction" else {})
        unknown = set(params) - set(base)
        if unknown:
            raise ValueError(f"unknown {kind} gripper parameter(s) {sorted(unknown)}; known: {sorted(base)}")
        base.update(params)
        self._params = base
        self.command(EndEffectorCommand.CMD_CONFIGURE, base)

    def calibrate(self, timeout: float = 5.0) -> bool:
        """Calibrate an electric gripper (no-op for suction, which is always calibrated)."""
        if self.type() != "electric":
            return True
        s = self.state()
        if s.calibrated == 1:
            self.command(
                EndEffectorCommand.CMD_CLEAR_CALIBRATION,
                block=True,
                timeout=2.0,
                test=lambda: self.state().calibrated == 0 and self.state().ready == 1,
            )
        if s.error == 1:
            self.command(
                EndEffectorCommand.CMD_RESET,
                block=True,
                timeout=2.0,
                test=lambda: self.state().error == 0 and self.state().ready == 1,
            )
        return self.command(
            EndEffectorCommand.CMD_CALIBRATE,
            block=True,
            timeout=timeout,
            test=lambda: self.state().calibrated == 1 and self.state().ready == 1,
        )

    def command_position(self, position: float, block: bool = False, timeout: float = 5.0) -> bool:
        """Electric: fingers to ``position`` % (0 closed, 100 open); blocking waits for arrival or grip."""
        if self.type() != "electric":
            raise GripperError(f"command_position needs an electric gripper; the {self.side} one is {self.type()}")
        if self.state().calibrated != 1:
            raise GripperError(f"{self.side} gripper is not calibrated: call calibrate() first")
        p = min(max(float(position), 0.0), 100.0)
        dead_zone = self._params.get("dead_zone", 5.0)
        return self.command(
            EndEffectorCommand.CMD_GO,
            {"position": p},
            block,
            timeout,
            test=lambda: abs(self.state().position - p) < dead_zone or self.state().gripping == 1,
        )

    def open(self, block: bool = False, timeout: float = 5.0) -> bool:
        if self.type() == "suction":
            return self.command(
                EndEffectorCommand.CMD_RELEASE,
                block=block,
                timeout=max(timeout, 5.0),
                test=lambda: not self.sucking() and not self.blowing(),
            )
        return self.command_position(100.0, block, timeout)

    def close(self, block: bool = False, timeout: float = 5.0) -> bool:
        if self.type() == "suction":
            return self.command(
                EndEffectorCommand.CMD_GO, {"grip_attempt_seconds": timeout}, block, timeout, test=self.vacuum
            )
        return self.command_position(0.0, block, timeout)

    def settled_grip(self, timeout: float = 1.0, still_for: float = 0.1) -> bool:
        """After a blocking close: whether the claw holds something, once it has stopped.

        Why not :meth:`gripping` straight away: a blocking close also ends when the fingers come
        within the dead zone (5 %, about 1 mm) of closed, and an object barely wider than the
        closed claw (a ROOF's 4 cm side; closed is 3.6 cm) is squeezed to there a few ticks
        before the gripper reports it held. Reading then said "missed" while the object was in
        the claw. This waits for ``gripping``, or for the fingers to have reported not moving
        for ``still_for`` seconds (ROS time), at most ``timeout``.
        """
        still_since: Optional[float] = None  # ROS time since which the fingers report not moving

        def done() -> bool:
            nonlocal still_since
            s = self.state()
            if s.gripping == 1:
                return True
            now = rospy.get_time()
            still_since = None if s.moving == 1 else (now if still_since is None else still_since)
            return still_since is not None and now - still_since >= still_for

        try:
            wait_for(done, timeout, f"{self.side} gripper to stop", heartbeat=self.heartbeat)
        except RobotTimeout:
            pass  # still moving after `timeout`: report what it holds now
        return self.gripping()

    # ---------------------------------------------------------------- status
    def position(self) -> float:
        return float(self.state().position)

    def gripping(self) -> bool:
        return self.state().gripping == 1

    def missed(self) -> bool:
        return self.state().missed == 1

    def ready(self) -> bool:
        return self.state().ready == 1

    def calibrated(self) -> bool:
        return self.state().calibrated == 1

    def _suction(self) -> dict[str, Any]:
        try:
            return json.loads(self.state().state or "{}")
        except ValueError:
            return {}

    def vacuum(self) -> bool:
        return bool(self._suction().get("vacuum", False))

    def sucking(self) -> bool:
        return bool(self._suction().get("sucking", False))

    def blowing(self) -> bool:
        return bool(self._suction().get("blowing", False))
