"""One Baxter arm: joint state, endpoint pose, and the four JointCommand modes.

Unlike the SDK's ``move_to_joint_positions``, which returns silently after its timeout,
:meth:`Limb.move_to_joint_positions` says whether the arm arrived and raises by default; it
raises :class:`~iropro_baxter.robot.wait.RobotLost` when ``/robot/joint_states`` falls silent
(robot or simulator gone) instead of waiting for a clock that may have stopped. :meth:`Limb.halt`
(the stop button) makes the arm hold *now*, also in the middle of a move, and refuses further
moves until :meth:`Limb.resume`.
"""

from __future__ import annotations

import math
import threading
from typing import Mapping, Optional

import rospy
from baxter_core_msgs.msg import EndpointState, JointCommand
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from ..core import baxter
from ..core.baxter import ARM_SUFFIXES, SIDES
from .wait import LOST_AFTER, Heartbeat, RobotLost, RobotTimeout, await_connections, wait_for

NEUTRAL = dict(zip(ARM_SUFFIXES, baxter.NEUTRAL))  # joint suffix -> angle
#: The SDK's arrival threshold (0.5 degree).
ARRIVAL_THRESHOLD = 0.008726646
SETTLE_SPEED = 0.02  # rad/s: slower than this on every joint, the arm counts as still (see Limb.settle)


class MotionTimeout(RobotTimeout):
    """The arm did not reach its target in time; ``errors`` holds the remaining error per joint."""

    def __init__(self, msg: str, errors: dict[str, float]) -> None:
        super().__init__(msg)
        self.errors = errors


class MotionHalted(RobotTimeout):
    """The move was interrupted by :meth:`Limb.halt`; the arm holds where it was."""


class Limb:
    """Arm ``side`` ('left' or 'right') over ``/robot/joint_states`` and ``/robot/limb/<side>/*``."""

    def __init__(self, side: str, timeout: float = 1.0, lost_after: float = LOST_AFTER) -> None:
        if side not in SIDES:
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        self.side = side
        self.joint_names = [f"{side}_{j}" for j in ARM_SUFFIXES]
        self._lock = threading.Lock()
        self._pos: dict[str, float] = {}
        self._vel: dict[str, float] = {}
        self._eff: dict[str, float] = {}
        self._endpoint: Optional[EndpointState] = None
        self.heartbeat = Heartbeat("/robot/joint_states", lost_after)
        self._halted = False
        ns = f"/robot/limb/{side}"
        self._pub_cmd = rospy.Publisher(f"{ns}/joint_command", JointCommand, queue_size=1, tcp_nodelay=True)
        self._pub_speed = rospy.Publisher(f"{ns}/set_speed_ratio", Float64, queue_size=1, latch=True)
        self._pub_timeout = rospy.Publisher(f"{ns}/joint_command_timeout", Float64, queue_size=1, latch=True)
        self._subs = [
            rospy.Subscriber("/robot/joint_states", JointState, self._on_joints, queue_size=1, tcp_nodelay=True),
            rospy.Subscriber(f"{ns}/endpoint_state", EndpointState, self._on_endpoint, queue_size=1, tcp_nodelay=True),
        ]
        await_connections([self._pub_cmd, *self._subs])  # no sim time while connecting
        wait_for(lambda: len(self._pos) == 7, timeout, f"{side} arm joint states on /robot/joint_states")
        wait_for(lambda: self._endpoint is not None, timeout, f"{ns}/endpoint_state")

    # ----------------------------------------------------------------- state
    def _on_joints(self, msg: JointState) -> None:
        self.heartbeat.beat()
        with self._lock:
            for i, name in enumerate(msg.name):
                if name in self.joint_names:
                    self._pos[name] = msg.position[i]
                    self._vel[name] = msg.velocity[i] if i < len(msg.velocity) else 0.0
                    self._eff[name] = msg.effort[i] if i < len(msg.effort) else 0.0

    def _on_endpoint(self, msg: EndpointState) -> None:
        with self._lock:
            self._endpoint = msg

    def joint_angles(self) -> dict[str, float]:
        with self._lock:
            return dict(self._pos)

    def joint_velocities(self) -> dict[str, float]:
        with self._lock:
            return dict(self._vel)

    def joint_efforts(self) -> dict[str, float]:
        with self._lock:
            return dict(self._eff)

    def endpoint_pose(self) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
        """Pose of ``<side>_gripper`` in ``base``: (x, y, z), quaternion (x, y, z, w)."""
        with self._lock:
            assert self._endpoint is not None
            p, q = self._endpoint.pose.position, self._endpoint.pose.orientation
        return (p.x, p.y, p.z), (q.x, q.y, q.z, q.w)

    def endpoint_state(self) -> EndpointState:
        with self._lock:
            assert self._endpoint is not None
            return self._endpoint

    # -------------------------------------------------------------- commands
    def _check(self, values: Mapping[str, float]) -> None:
        unknown = [n for n in values if n not in self.joint_names]
        if unknown:
            raise ValueError(f"unknown joint(s) {unknown} for the {self.side} arm; use {self.joint_names}")
        bad = [n for n, v in values.items() if not math.isfinite(v)]
        if bad:
            raise ValueError(f"non-finite value for joint(s) {bad}")

    def _send(self, mode: int, values: Mapping[str, float]) -> None:
        self._check(values)
        self._pub_cmd.publish(JointCommand(mode=mode, names=list(values), command=[float(v) for v in values.values()]))

    def set_joint_positions(self, positions: Mapping[str, float], raw: bool = False) -> None:
        """One POSITION (or RAW_POSITION) command; the robot moves at the speed ratio."""
        self._send(JointCommand.RAW_POSITION_MODE if raw else JointCommand.POSITION_MODE, positions)

    def set_joint_velocities(self, velocities: Mapping[str, float]) -> None:
        """VELOCITY command; re-send faster than the command timeout (0.2 s) or the arm holds."""
        self._send(JointCommand.VELOCITY_MODE, velocities)

    def set_joint_torques(self, torques: Mapping[str, float]) -> None:
        """TORQUE command (Nm on top of gravity compensation); same timeout rule as velocity."""
        self._send(JointCommand.TORQUE_MODE, torques)

    def set_speed_ratio(self, ratio: float) -> None:
        """Fraction [0, 1] of the maximum joint speed used in POSITION mode (robot default 0.3)."""
        if not 0.0 <= ratio <= 1.0:
            raise ValueError(f"speed ratio must be within [0, 1], got {ratio}")
        self._pub_speed.publish(Float64(ratio))

    def set_command_timeout(self, seconds: float) -> None:
        if not seconds > 0:
            raise ValueError(f"command timeout must be > 0 s, got {seconds}")
        self._pub_timeout.publish(Float64(seconds))

    def exit_control_mode(self, timeout: float = 0.2) -> None:
        """Leave velocity/torque streaming: hold the current angles in POSITION mode."""
        self.set_command_timeout(timeout)
        self.set_joint_positions(self.joint_angles())

    def move_to_joint_positions(
        self,
        positions: Mapping[str, float],
        timeout: float = 15.0,
        threshold: float = ARRIVAL_THRESHOLD,
        raise_on_timeout: bool = True,
    ) -> bool:
        """Stream the target at 100 Hz until every named joint is within ``threshold`` rad.

        Returns True on arrival. On timeout raises :class:`MotionTimeout` (or returns False when
        ``raise_on_timeout`` is False), so a missed move is never silent.
        """
        self._check(positions)
        target = dict(positions)
        if self._halted:
            raise MotionHalted(f"the {self.side} arm is halted (stop requested): call resume() before moving it")

        def errors() -> dict[str, float]:
            now = self.joint_angles()
            return {n: abs(v - now[n]) for n, v in target.items()}

        def command() -> None:
            if self._halted:  # halt() already commanded the hold; do not resume the move
                raise MotionHalted(f"the {self.side} arm was halted during its move; it holds its position")
            self.set_joint_positions(target)

        try:
            wait_for(
                lambda: max(errors().values()) < threshold,
                timeout,
                f"the {self.side} arm to reach its target",
                body=command,
                heartbeat=self.heartbeat,
            )
        except (MotionHalted, RobotLost):
            raise
        except RobotTimeout as e:
            if raise_on_timeout:
                raise MotionTimeout(
                    f"{e}; remaining error {max(errors().values()):.4f} rad "
                    "(is the robot enabled, the target within joint limits, and the arm free: not pressing on "
                    "an object or the table?)",
                    errors(),
                ) from None
            return False
        return True

    def settle(self, speed: float = SETTLE_SPEED, timeout: float = 1.0) -> bool:
        """Hold the last target until every joint moves slower than ``speed`` rad/s (at most
        ``timeout`` s); True when settled. Why: arrival is a position threshold, passed while the
        arm is still swinging by a few mm, and a gripper opened then places the object that far off."""
        try:
            wait_for(
                lambda: max(map(abs, self.joint_velocities().values()), default=0.0) < speed,
                timeout,
                f"the {self.side} arm to settle",
                heartbeat=self.heartbeat,
            )
        except RobotTimeout:
            return False
        return True

    def halt(self) -> None:
        """Stop now: hold the current angles (also mid-move) and refuse moves until :meth:`resume`.

        Called from another thread (a stop button, an action preempt); a move in progress raises
        :class:`MotionHalted` at its next poll (<= 10 ms) without sending its target again.
        """
        self._halted = True
        if self.joint_angles():
            self.set_joint_positions(self.joint_angles(), raw=True)

    def resume(self) -> None:
        """Allow moves again after :meth:`halt`."""
        self._halted = False

    @property
    def halted(self) -> bool:
        return self._halted

    def move_to_neutral(self, timeout: float = 15.0) -> bool:
        return self.move_to_joint_positions({f"{self.side}_{k}": v for k, v in NEUTRAL.items()}, timeout)
