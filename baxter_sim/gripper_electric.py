"""Electric (claw) gripper protocol: calibration, go to position, grip / miss detection."""

from __future__ import annotations

import math
from typing import Any

from .gripper_args import finite_number, shown
from .gripper_protocol import (  # shared constants and types
    _ELECTRIC_RANGES,
    _FIRMWARE,
    CALIBRATION_TIME_S,
    MOVE_TIMEOUT_S,
    REACH_TOLERANCE_PCT,
    STALL_TICKS,
    STATE_TRUE,
    ActuatorRequest,
    Feedback,
    FingerRequest,
    GripperProtocol,
)


class ElectricGripperProtocol(GripperProtocol):
    """Rethink electric parallel gripper (``ui_type`` 2, id 65538).

    ``go`` moves the fingers to ``position`` (0 closed .. 100 open) with ``moving_force``.
    The move ends when the physics reports the fingers at rest: at the target (a *closing*
    move that meets nothing sets ``missed``), or stalled on an object (``gripping``; the
    fingers then squeeze with ``holding_force``). ``stop`` holds the current opening;
    ``release`` opens fully, since letting go is what a client means by it.

    Args:
        hardware_id: id published in state and properties (the SDK echoes it back).
        start_calibrated: the real gripper boots uncalibrated, but the Gazebo emulator always
            reports ``calibrated=1`` and clients written against it never calibrate; True
            (default) serves both kinds of client, False models the real robot.
        initial_position_pct: opening reported before the first physics feedback.
    """

    UI_TYPE = 2
    DEFAULT_ID = 65538
    PROPERTIES = {
        **_FIRMWARE,
        "product": "Electric Parallel Gripper",
        "has_calibration": True,
        "controls_grip": True,
        "senses_grip": True,
        "controls_force": True,
        "senses_force": True,
        "controls_position": True,
        "senses_position": True,
    }

    def __init__(
        self, hardware_id: int | None = None, *, start_calibrated: bool = True, initial_position_pct: float = 100.0
    ) -> None:
        super().__init__(hardware_id)
        self.calibrated = int(start_calibrated)
        self.params = {"velocity": 50.0, "moving_force": 40.0, "holding_force": 30.0, "dead_zone": 5.0}
        self.position = initial_position_pct
        self.target = initial_position_pct
        self._phase = "idle"  # idle | calibrating | moving | holding
        self._phase_end = math.inf
        self._closing = False
        self._stall_ticks = 0

    def _start(self, phase: str, target: float, now: float, duration: float) -> None:
        self._phase, self.target, self._phase_end = phase, target, now + duration
        self._closing = target < self.position - REACH_TOLERANCE_PCT
        self._stall_ticks = 0
        self.moving = 1
        self.gripping = self.missed = 0

    def _cmd_configure(self, args: dict[str, Any], now: float) -> str | None:
        return self._configure(args, _ELECTRIC_RANGES)

    def _cmd_calibrate(self, args: dict[str, Any], now: float) -> str | None:
        # Calibration opens and closes the fingers on the real gripper; here it opens them.
        self.calibrated, self.ready, self.error = 0, 0, 0
        self._start("calibrating", 100.0, now, CALIBRATION_TIME_S)
        return None

    def _cmd_clear_calibration(self, args: dict[str, Any], now: float) -> str | None:
        self._hold()
        self.calibrated, self.ready = 0, 1
        return None

    def _cmd_reset(self, args: dict[str, Any], now: float) -> str | None:
        if self._phase == "calibrating":
            self._hold()  # an interrupted calibration leaves the gripper uncalibrated
        return super()._cmd_reset(args, now)

    def _cmd_reboot(self, args: dict[str, Any], now: float) -> str | None:
        self._hold()
        self.calibrated = 0
        self.gripping = self.missed = 0
        return super()._cmd_reboot(args, now)

    def _cmd_go(self, args: dict[str, Any], now: float) -> str | None:
        if self.calibrated != STATE_TRUE or self._phase == "calibrating":
            return "refused: gripper is not calibrated"
        if self.error:
            return "refused: gripper is in error, send reset"
        value = args.get("position")
        position = finite_number(value)
        if position is None:
            return f"refused: 'position' must be a number (0 closed .. 100 open; clipped), got {shown(value)}"
        self._start("moving", min(max(position, 0.0), 100.0), now, MOVE_TIMEOUT_S)
        return None

    def _cmd_release(self, args: dict[str, Any], now: float) -> str | None:
        return self._cmd_go({"position": 100.0}, now)

    def _cmd_stop(self, args: dict[str, Any], now: float) -> str | None:
        self._hold()
        return None

    def _hold(self) -> None:
        """Stop where the fingers are and keep that opening."""
        if self._phase != "holding":
            self.target = self.position
        self._phase, self._phase_end, self.moving = "idle", math.inf, 0

    def _advance(self, now: float) -> None:
        if now < self._phase_end:
            return
        if self._phase == "calibrating":
            self.calibrated, self.ready = 1, 1
            self._phase, self.moving, self._phase_end = "idle", 0, math.inf
        elif self._phase == "moving":  # never came to rest: give up, keep the fingers where they are
            self._hold()

    def _update(self, now: float, feedback: Feedback) -> ActuatorRequest:
        fb = feedback if hasattr(feedback, "position_pct") else None
        if fb is not None:
            previous = self.position
            self.position, self.force = fb.position_pct, fb.force_pct
            contact = fb.gripping or fb.contact_object is not None
            if self._phase == "moving":
                self._track_move(fb, contact, previous)
            elif self._phase == "holding" and not contact:
                # The object slipped out or was taken away: keep closing toward the target.
                self._phase, self._phase_end, self.gripping = "moving", now + MOVE_TIMEOUT_S, 0
                self.moving, self._stall_ticks = 1, 0
        force = self.params["holding_force"] if self._phase == "holding" else self.params["moving_force"]
        return FingerRequest(self.target, force, self.params["velocity"])

    def _track_move(self, fb: Any, contact: bool, previous: float) -> None:
        reached = abs(fb.position_pct - self.target) <= REACH_TOLERANCE_PCT
        at_rest = not fb.moving and abs(fb.position_pct - previous) < 0.05
        self._stall_ticks = self._stall_ticks + 1 if at_rest and not reached else 0
        if not (fb.gripping and self._closing) and not (at_rest and (reached or self._stall_ticks >= STALL_TICKS)):
            return  # still travelling
        self._phase_end, self.moving = math.inf, 0
        if contact and self._closing:
            self._phase, self.gripping, self.missed = "holding", 1, 0
        else:
            self._phase, self.missed = "idle", int(self._closing)
