"""Suction gripper protocol: sucking, vacuum threshold, grip attempt time-out, blow-off."""

from __future__ import annotations

import json
import math
from typing import Any

from .gripper_args import finite_number, shown
from .gripper_protocol import (  # shared constants and types
    _FIRMWARE,
    _SUCTION_RANGES,
    ActuatorRequest,
    Feedback,
    GripperProtocol,
    SuctionRequest,
)


class SuctionGripperProtocol(GripperProtocol):
    """Rethink vacuum (suction cup) gripper (``ui_type`` 1, id 65537).

    ``go`` sucks for up to ``grip_attempt_seconds``: the grasp succeeds (``gripping=1``,
    ``"vacuum": true``) once the vacuum sensor passes ``vacuum_sensor_threshold``, otherwise
    sucking stops with ``missed=1``. ``release`` (and ``stop``) stop sucking and, only after a
    successful grasp, blow for ``blow_off_seconds``. ``calibrated`` is always 1 because the
    SDK's ``command_position`` refuses uncalibrated grippers, suction ones included.
    ``position`` reads 0 while sucking or holding and 100 otherwise; ``force`` is the vacuum
    in % while holding.
    """

    UI_TYPE = 1
    DEFAULT_ID = 65537
    PROPERTIES = {
        **_FIRMWARE,
        "product": "Vacuum Gripper",
        "serial_number": "3712199346",
        "controls_grip": True,
        "senses_grip": True,
    }

    def __init__(self, hardware_id: int | None = None) -> None:
        super().__init__(hardware_id)
        self.params = {"vacuum_sensor_threshold": 18.0, "blow_off_seconds": 0.4}
        self.position = 100.0
        self.vacuum_sensor = 0
        self.vacuum = False
        self._phase = "idle"  # idle | sucking | holding | blowing
        self._phase_end = math.inf

    @property
    def sucking(self) -> bool:
        return self._phase in ("sucking", "holding")

    @property
    def blowing(self) -> bool:
        return self._phase == "blowing"

    def _set_phase(self, phase: str, end: float = math.inf) -> None:
        self._phase, self._phase_end = phase, end
        self.position = 0.0 if self.sucking else 100.0
        if not self.sucking:
            self.gripping, self.force = 0, 0.0

    def _cmd_configure(self, args: dict[str, Any], now: float) -> str | None:
        return self._configure(args, _SUCTION_RANGES)

    def _cmd_go(self, args: dict[str, Any], now: float) -> str | None:
        value = args.get("grip_attempt_seconds", 5.0)
        seconds = finite_number(value)
        if seconds is None or seconds < 0:
            return f"refused: 'grip_attempt_seconds' must be a finite number >= 0, got {shown(value)}"
        self.missed = 0
        if self._phase != "holding":
            self._set_phase("sucking", now + seconds)
        return None

    def _cmd_release(self, args: dict[str, Any], now: float) -> str | None:
        held = self._phase == "holding"
        blow = self.params["blow_off_seconds"]
        self.missed = 0
        self._set_phase("blowing", now + blow) if held and blow > 0 else self._set_phase("idle")
        return None

    _cmd_stop = _cmd_release

    def _cmd_calibrate(self, args: dict[str, Any], now: float) -> str | None:
        return "suction grippers need no calibration (calibrated stays 1)"

    _cmd_clear_calibration = _cmd_calibrate

    def _cmd_reboot(self, args: dict[str, Any], now: float) -> str | None:
        self._set_phase("idle")
        self.missed = 0
        return super()._cmd_reboot(args, now)

    def _advance(self, now: float) -> None:
        if now < self._phase_end:
            return
        if self._phase == "sucking":  # attempt timed out without a seal
            self._set_phase("idle")
            self.missed = 1
        elif self._phase == "blowing":
            self._set_phase("idle")

    def _update(self, now: float, feedback: Feedback) -> ActuatorRequest:
        if hasattr(feedback, "vacuum_sensor"):
            self.vacuum_sensor = min(max(int(feedback.vacuum_sensor), 0), 255)
            percent = self.vacuum_sensor * 100.0 / 255.0
            self.vacuum = percent > self.params["vacuum_sensor_threshold"]
            if self.sucking:
                # Holding follows the seal: a lost seal clears gripping but keeps sucking.
                if self.vacuum:
                    self._phase, self._phase_end = "holding", math.inf
                self.gripping = int(self.vacuum and self._phase == "holding")
                self.force = percent if self.gripping else 0.0
        return SuctionRequest(on=self.sucking, blow=self.blowing)

    def _state_json(self) -> str:
        return json.dumps(
            {
                "vacuum sensor": self.vacuum_sensor,
                "vacuum": self.vacuum,
                "blowing": self.blowing,
                "sucking": self.sucking,
            }
        )
