"""Gripper command protocol of the Baxter SDK, as state machines decoupled from physics.

``baxter_interface.Gripper`` talks to ``/robot/end_effector/<side>_gripper/{command,state,
properties}``. Its blocking calls re-publish one ``EndEffectorCommand`` at 100 Hz until
``state.command_sender/command_sequence`` echo it, then poll a command-specific test
(baxter_sdk_contract.md §1.3). The classes here implement that contract without ROS or
pybullet, so it can be unit tested with fake feedback:

* the ROS bridge calls :meth:`GripperProtocol.handle` for every received command and
  publishes :meth:`~GripperProtocol.state_fields` / :meth:`~GripperProtocol.properties_fields`;
* the simulation tick (10 ms) calls :meth:`~GripperProtocol.update` with what the physics
  measured (:class:`FingerFeedback` / :class:`SuctionFeedback`) and applies the returned
  :class:`FingerRequest` / :class:`SuctionRequest`.

Protocol rules shared by all grippers:

* Only commands whose ``id`` equals the published ``state.id`` are handled (the SDK sends
  ``state.id``); others are dropped with a reason in :meth:`~GripperProtocol.drain_log`.
* ``args`` is JSON (``""`` means ``{}``); bad JSON or a non-object is dropped with a reason.
  So is ``args`` longer than :data:`MAX_ARGS_CHARS` or nested deeper than :data:`MAX_ARGS_DEPTH`
  (checked before parsing: Python's JSON parser recurses, so deep text raised RecursionError).
* Numeric fields must be finite numbers that fit a float (a 400-digit integer raised
  OverflowError and killed the simulator); in-range clipping then applies as on the robot. A
  command with a bad field is ignored and the reason logged, as a real robot does.
* A handled command is echoed at once in ``command``, ``command_sender`` and
  ``command_sequence``. Dropped commands are not echoed.
* Repeats of one command (same sender, sequence, command and args, each arriving within
  :data:`DEDUPE_WINDOW_S` of the previous copy) count as ONE command: the SDK re-sends while
  it waits, and re-running ``calibrate`` or ``go`` 100 times per second would never finish.
  The window lets a restarted client that reuses sender and sequence be heard again.

Vacuum mapping (suction): the sensor is a raw count 0..255 and the SDK's
``vacuum_sensor_threshold`` is a percentage, so ``vacuum = sensor * 100 / 255 >
threshold`` (default 18 % ≈ 46 counts). :data:`VACUUM_SENSOR_SEALED` (200 ≈ 78 %) and
:data:`VACUUM_SENSOR_OPEN_AIR` (8 ≈ 3 %) are the readings the physics should report for a
sealed and an open cup while sucking.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Any, Union

from .gripper_args import MAX_ARGS_CHARS, MAX_ARGS_DEPTH, finite_number, parse_args, shown  # noqa: F401

DEDUPE_WINDOW_S = 1.0
CALIBRATION_TIME_S = 0.5
#: Electric fingers count as "at the target" within this many percent.
REACH_TOLERANCE_PCT = 1.0
#: Consecutive 10 ms ticks without finger motion short of the target that end a move.
STALL_TICKS = 5
MOVE_TIMEOUT_S = 10.0
VACUUM_SENSOR_SEALED = 200
VACUUM_SENSOR_OPEN_AIR = 8
STATE_FALSE, STATE_TRUE = 0, 1


@dataclass(frozen=True)
class GripperCommand:
    """Plain mirror of ``baxter_core_msgs/EndEffectorCommand``."""

    id: int
    command: str
    args: str = ""
    sender: str = ""
    sequence: int = 0


@dataclass(frozen=True)
class FingerFeedback:
    """What the physics measured for an electric gripper this tick (0 % closed, 100 % open)."""

    position_pct: float
    moving: bool
    contact_object: str | None = None
    gripping: bool = False
    force_pct: float = 0.0


@dataclass(frozen=True)
class SuctionFeedback:
    """Suction cup measurement: raw vacuum count 0..255 and the object held, if any."""

    vacuum_sensor: int
    attached_object: str | None = None


@dataclass(frozen=True)
class FingerRequest:
    """Finger set-point for the physics: target opening and force limit, both in %."""

    position_pct: float
    force_pct: float
    velocity_pct: float = 50.0


@dataclass(frozen=True)
class SuctionRequest:
    """Suction set-point: ``on`` sucks (attach on contact); ``blow`` pushes the object off."""

    on: bool
    blow: bool = False


ActuatorRequest = Union[FingerRequest, SuctionRequest, None]
#: Feedback is duck-typed: any object with the attributes of :class:`FingerFeedback` or
#: :class:`SuctionFeedback` works (the physics module defines its own matching dataclasses).
Feedback = Any


class GripperProtocol:
    """Command handling shared by every gripper kind; subclasses add the behaviour.

    Not meant to be used directly: use :class:`ElectricGripperProtocol`,
    :class:`SuctionGripperProtocol` or :class:`NoGripperProtocol` (or :func:`make_gripper_protocol`).
    All public methods take one lock, so ROS callbacks and the physics tick may call them from
    different threads.
    """

    UI_TYPE = 0
    DEFAULT_ID = 0
    PROPERTIES: dict[str, Any] = {}

    def __init__(self, hardware_id: int | None = None) -> None:
        self._lock = threading.RLock()
        self.id = self.DEFAULT_ID if hardware_id is None else hardware_id
        self.enabled, self.calibrated, self.ready, self.error = 1, 1, 1, 0
        self.moving, self.gripping, self.missed, self.reverse = 0, 0, 0, 0
        self.position, self.force = 0.0, 0.0
        self.params: dict[str, Any] = {}
        self._echo = ("", "", 0)  # command, sender, sequence
        self._last_key: tuple[str, int, str, str] | None = None
        self._last_key_time = -math.inf
        self._log: list[str] = []
        #: Reason the last *new* command was dropped or refused (None if it was carried out).
        self.last_reason: str | None = None

    # -- public API --------------------------------------------------------------------------

    def handle(self, cmd: GripperCommand, now: float) -> None:
        """Process one received command (a repeat of the previous one is a no-op)."""
        with self._lock:
            self._advance(now)
            key = (cmd.sender, cmd.sequence, cmd.command, cmd.args)
            if key == self._last_key and now - self._last_key_time <= DEDUPE_WINDOW_S:
                self._last_key_time = now
                return
            self._last_key, self._last_key_time = key, now
            self.last_reason = None
            name = shown(cmd.command)
            if cmd.id != self.id:
                return self._note(f"ignored {name} from {shown(cmd.sender)}: id {cmd.id} != gripper id {self.id}")
            args, why = parse_args(cmd.args)
            if args is None:
                return self._note(f"ignored {name}: {why}")
            handler = getattr(self, f"_cmd_{cmd.command}", None) if cmd.command.isidentifier() else None
            if handler is None:
                return self._note(f"ignored unknown command {name}")
            previous, self._echo = self._echo, (cmd.command, cmd.sender, cmd.sequence)
            try:
                reason = handler(args, now)
            except Exception as exc:  # a field no check foresaw must not kill the simulator
                self._echo = previous
                return self._note(
                    f"ignored {name}: it could not be applied ({type(exc).__name__}: "
                    f"{shown(str(exc))}); check its args {shown(cmd.args)}"
                )
            if reason:
                self._note(f"{cmd.command}: {reason}")

    def update(self, now: float, feedback: Feedback = None) -> ActuatorRequest:
        """Advance timers with the physics' measurement; return what the physics should do."""
        with self._lock:
            self._advance(now)
            return self._update(now, feedback)

    def state_fields(self, now: float) -> dict[str, Any]:
        """Every ``EndEffectorState`` field; ``timestamp`` is ``now`` in float seconds."""
        with self._lock:
            self._advance(now)
            command, sender, sequence = self._echo
            return {
                "timestamp": now,
                "id": self.id,
                "enabled": self.enabled,
                "calibrated": self.calibrated,
                "ready": self.ready,
                "moving": self.moving,
                "gripping": self.gripping,
                "missed": self.missed,
                "error": self.error,
                "reverse": self.reverse,
                "position": float(self.position),
                "force": float(self.force),
                "state": self._state_json(),
                "command": command,
                "command_sender": sender,
                "command_sequence": sequence,
            }

    def properties_fields(self) -> dict[str, Any]:
        """Every ``EndEffectorProperties`` field (``id`` always equals the state's id)."""
        with self._lock:
            defaults: dict[str, Any] = {
                "manufacturer": "",
                "product": "",
                "serial_number": "",
                "hardware_rev": "",
                "firmware_rev": "",
                "firmware_date": "",
                "has_calibration": False,
                "controls_grip": False,
                "senses_grip": False,
                "reverses_grip": False,
                "controls_force": False,
                "senses_force": False,
                "controls_position": False,
                "senses_position": False,
                "properties": "",
            }
            return {"id": self.id, "ui_type": self.UI_TYPE, **defaults, **self.PROPERTIES}

    def drain_log(self) -> list[str]:
        """Messages (dropped or refused commands) since the last call, for the bridge to log."""
        with self._lock:
            out, self._log = self._log, []
            return out

    # -- hooks for subclasses ----------------------------------------------------------------

    def _advance(self, now: float) -> None:
        """Timed transitions that need no feedback (calibration end, blow-off end)."""

    def _update(self, now: float, feedback: Feedback) -> ActuatorRequest:
        return None

    def _state_json(self) -> str:
        return ""

    def _configure(self, args: dict[str, Any], ranges: dict[str, tuple[float, float]]) -> str | None:
        """Store known numeric parameters clipped to their range; report the rest."""
        bad = []
        for name, value in args.items():
            x = finite_number(value)
            if name not in ranges or x is None:
                bad.append(name)
                continue
            lo, hi = ranges[name]
            self.params[name] = min(max(x, lo), hi)
        if not bad:
            return None
        listed = shown(sorted(bad)[:10]) + (f" and {len(bad) - 10} more" if len(bad) > 10 else "")
        return (
            f"ignored parameters {listed}: each must be one of {sorted(ranges)} with a finite number "
            f"(clipped to its range)"
        )

    def _note(self, message: str) -> None:
        self.last_reason = message
        self._log.append(message)

    # Commands every kind accepts (acknowledged, no effect unless overridden).
    def _cmd_no_op(self, args: dict[str, Any], now: float) -> str | None:
        return None

    def _cmd_configure(self, args: dict[str, Any], now: float) -> str | None:
        self.params.update(args)
        return None

    def _cmd_reset(self, args: dict[str, Any], now: float) -> str | None:
        self.error, self.ready = 0, 1
        return None

    def _cmd_reboot(self, args: dict[str, Any], now: float) -> str | None:
        self.enabled, self.ready, self.error = 1, 1, 0
        return None

    def _unsupported(self, args: dict[str, Any], now: float) -> str | None:
        return f"not supported by a {type(self).__name__}, acknowledged without effect"

    _cmd_calibrate = _cmd_clear_calibration = _cmd_go = _cmd_release = _cmd_stop = _unsupported
    _cmd_set = _cmd_prepare_to_grip = _cmd_grip = _unsupported


_ELECTRIC_RANGES = {
    "velocity": (0.0, 100.0),
    "moving_force": (0.0, 100.0),
    "holding_force": (0.0, 100.0),
    "dead_zone": (0.0, 100.0),
}
_SUCTION_RANGES = {"vacuum_sensor_threshold": (0.0, 100.0), "blow_off_seconds": (0.0, 10.0)}
_FIRMWARE = {
    "manufacturer": "Rethink Robotics",
    "serial_number": "3712199347",
    "hardware_rev": "2",
    "firmware_rev": "3.0.0 5.5",
    "firmware_date": "2014/7/24 18:30:00",
}


class NoGripperProtocol(GripperProtocol):
    """No gripper mounted: an SDK "custom" end effector (``ui_type`` 3, id 131073).

    ``ui_type`` 0 (NO_GRIPPER) would make ``Gripper()`` fail in the SDK, so, like the Gazebo
    emulator, an empty wrist reports the SDK's default custom end effector. Every command is
    acknowledged and has no effect; ``rsdk/set_state`` / ``rsdk/set_properties`` overrides go
    through :meth:`apply_custom_state` / :meth:`apply_custom_properties`.
    """

    UI_TYPE = 3
    DEFAULT_ID = 131073
    PROPERTIES = {"manufacturer": "Rethink Research Robot", "product": "SDK End Effector"}

    def __init__(self, hardware_id: int | None = None) -> None:
        super().__init__(hardware_id)
        self.PROPERTIES = dict(type(self).PROPERTIES)
        self._custom_state = ""

    def apply_custom_state(self, fields: dict[str, Any]) -> None:
        """Apply an ``EndEffectorState`` sent by a client on ``rsdk/set_state``.

        Each field must fit its message type (a flag 0..255, ``id`` 0..2**32-1, ``position`` and
        ``force`` finite): the state is published every tick, and a value that cannot be
        serialised would fail there, in the main loop. A bad field is ignored with a reason.
        """
        with self._lock:
            for name in (
                "id",
                "enabled",
                "calibrated",
                "ready",
                "moving",
                "gripping",
                "missed",
                "error",
                "reverse",
                "position",
                "force",
            ):
                if name not in fields:
                    continue
                value = fields[name]
                if name in ("position", "force"):
                    x = finite_number(value)
                    if x is None:
                        self._note(f"set_state: ignored {name} {shown(value)}: use a finite number")
                        continue
                    setattr(self, name, x)
                elif (
                    isinstance(value, bool)
                    or not isinstance(value, int)
                    or not 0 <= value <= (2**32 - 1 if name == "id" else 255)
                ):
                    self._note(
                        f"set_state: ignored {name} {shown(value)}: use a whole number "
                        f"{'0..4294967295' if name == 'id' else '0..255'}"
                    )
                else:
                    setattr(self, name, value)
            if "state" in fields:
                self._custom_state = str(fields["state"])[:MAX_ARGS_CHARS]

    def apply_custom_properties(self, fields: dict[str, Any]) -> None:
        """Apply ``EndEffectorProperties`` from ``rsdk/set_properties`` (``ui_type`` stays 3).

        Only known fields of the right type are taken (text fields as text, flags as booleans).
        """
        with self._lock:
            if "id" in fields:
                value = fields["id"]
                if isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 2**32 - 1:
                    self.id = value
                else:
                    self._note(f"set_properties: ignored id {shown(value)}: use a whole number 0..4294967295")
            defaults = GripperProtocol.properties_fields(self)
            for k, v in fields.items():
                if k in ("id", "ui_type"):
                    continue
                if k not in defaults or type(v) is not type(defaults[k]):
                    self._note(f"set_properties: ignored {shown(k)} = {shown(v)}: not a known field of this type")
                    continue
                self.PROPERTIES[k] = v[:MAX_ARGS_CHARS] if isinstance(v, str) else v

    def _cmd_configure(self, args: dict[str, Any], now: float) -> str | None:
        self.params.update(args)
        return None

    def _state_json(self) -> str:
        return self._custom_state


from .gripper_electric import ElectricGripperProtocol  # noqa: E402  (re-exported)
from .gripper_suction import SuctionGripperProtocol  # noqa: E402


def make_gripper_protocol(kind: str) -> GripperProtocol:
    """Protocol object for a ``robot_model.GripperKind``: "electric", "suction" or "none"."""
    kinds: dict[str, type[GripperProtocol]] = {
        "electric": ElectricGripperProtocol,
        "suction": SuctionGripperProtocol,
        "none": NoGripperProtocol,
    }
    if kind not in kinds:
        raise ValueError(f"unknown gripper kind {kind!r}; expected one of {sorted(kinds)}")
    return kinds[kind]()
