"""Per-arm controller implementing the Baxter SDK ``JointCommand`` modes (pure Python, no pybullet).

Why no pybullet: the mode/timeout/speed-ratio semantics are the part of the emulator that client
code depends on most (``move_to_joint_positions``, the JTAS, velocity wobblers), so they must be
testable without a physics engine. The world feeds measured angles in and receives set-points
(position/velocity, or torques) that it hands to pybullet's motors.

Semantics (``baxter_sdk_contract.md`` §1.2):

* POSITION (1): each joint's set-point moves toward its target at <= speed_ratio * URDF velocity;
  the last target is held forever.
* RAW_POSITION (4): set-points follow targets directly, limited only by the URDF velocity.
* VELOCITY (2) / TORQUE (3): must be re-sent within ``command_timeout`` (default 0.2 s) of sim
  time, else the arm falls back to POSITION holding its current angles. TORQUE is added on top of
  gravity compensation (the world computes that).
* Commands name any subset of the 7 joints in any order; unnamed joints keep their target.
* While disabled all commands are refused and the arm holds where it was disabled.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from typing import Callable, Mapping, Sequence

import numpy as np

from iropro_baxter.core import baxter as rm


class Mode(IntEnum):
    """JointCommand mode constants (same numbers as ``baxter_core_msgs/JointCommand``)."""

    POSITION = 1
    VELOCITY = 2
    TORQUE = 3
    RAW_POSITION = 4


@dataclass(frozen=True)
class ArmOutput:
    """What the world must apply this tick: motor set-points, or torques when ``torque_mode``.

    Plain float sequences, not numpy: for 7 values the per-tick numpy overhead is larger than
    the arithmetic (this runs twice per 10 ms tick).
    """

    torque_mode: bool
    positions: Sequence[float]  # set-point angles (rad)
    velocities: Sequence[float]  # feed-forward set-point velocity (rad/s)
    torques: Sequence[float]  # extra Nm on top of gravity compensation (torque mode only)


DEFAULT_SPEED_RATIO: float = 0.3
DEFAULT_COMMAND_TIMEOUT: float = 0.2
_ZEROS: tuple[float, ...] = (0.0,) * 7


def _clip(values: Sequence[float], lower: Sequence[float], upper: Sequence[float]) -> list[float]:
    """Element-wise clip (same result as ``np.clip`` for finite values)."""
    return [lo if v < lo else (hi if v > hi else v) for v, lo, hi in zip(values, lower, upper)]


class ArmController:
    """State machine for one arm. ``clock`` returns sim time (s), used for command timeouts."""

    def __init__(self, side: str, clock: Callable[[], float], q0: Sequence[float] | None = None) -> None:
        self.side = side
        self.joint_names: list[str] = rm.arm_joint_names(side)
        self._index = {n: i for i, n in enumerate(self.joint_names)}
        lim = np.array([rm.joint_limits(n) for n in self.joint_names])
        self.lower, self.upper, self.vmax, self.effort = lim[:, 0], lim[:, 1], lim[:, 2], lim[:, 3]
        self._lo, self._hi = [float(v) for v in self.lower], [float(v) for v in self.upper]
        self._vmax = [float(v) for v in self.vmax]
        self._neg_vmax = [-v for v in self._vmax]
        self._effort, self._neg_effort = [float(v) for v in self.effort], [-float(v) for v in self.effort]
        self._clock = clock
        q = [float(v) for v in (rm.NEUTRAL if q0 is None else q0)]
        self._q = list(q)  # last measured angles
        self._target = list(q)
        self._setpoint = list(q)
        self._vel_cmd = [0.0] * 7
        self._tau_cmd = [0.0] * 7
        self._mode = Mode.POSITION
        self._last_cmd = 0.0
        self.speed_ratio = DEFAULT_SPEED_RATIO
        self.command_timeout = DEFAULT_COMMAND_TIMEOUT
        self.enabled = True
        self.timeouts = 0  # how many times a VELOCITY/TORQUE stream expired (diagnostics)

    # ----------------------------------------------------------------- commands
    @property
    def mode(self) -> Mode:
        """Current control mode (falls back to POSITION after a stream timeout)."""
        return self._mode

    @property
    def target(self) -> np.ndarray:
        """Current position target (rad), s0..w2."""
        return np.array(self._target)

    def _vector(self, cmd: Mapping[str, float], base: list[float]) -> list[float]:
        out = list(base)
        for name, value in cmd.items():
            if name not in self._index:
                raise KeyError(f"{name!r} is not a {self.side} arm joint; use one of {self.joint_names}")
            out[self._index[name]] = float(value)
        return out

    def _enter(self, mode: Mode) -> None:
        if mode == self._mode:
            return
        if self._mode == Mode.TORQUE or mode in (Mode.VELOCITY, Mode.TORQUE):
            self._setpoint = list(self._q)  # restart from where the arm really is
        if mode in (Mode.POSITION, Mode.RAW_POSITION) and self._mode in (Mode.VELOCITY, Mode.TORQUE):
            self._target = list(self._setpoint)
        self._vel_cmd = [0.0] * 7
        self._tau_cmd = [0.0] * 7
        self._mode = mode

    def set_positions(self, cmd: Mapping[str, float], raw: bool = False) -> bool:
        """POSITION (or RAW_POSITION if ``raw``) targets by joint name; clipped to limits.

        Returns False (and changes nothing) while disabled, as the robot ignores commands then.
        """
        if not self.enabled:
            return False
        self._enter(Mode.RAW_POSITION if raw else Mode.POSITION)
        self._target = _clip(self._vector(cmd, self._target), self._lo, self._hi)
        self._last_cmd = self._clock()
        return True

    def set_velocities(self, cmd: Mapping[str, float]) -> bool:
        """VELOCITY mode (rad/s, clipped to URDF limits); must be re-sent within the timeout."""
        if not self.enabled:
            return False
        self._enter(Mode.VELOCITY)
        self._vel_cmd = _clip(self._vector(cmd, self._vel_cmd), self._neg_vmax, self._vmax)
        self._last_cmd = self._clock()
        return True

    def set_torques(self, cmd: Mapping[str, float]) -> bool:
        """TORQUE mode (Nm added to gravity compensation); must be re-sent within the timeout."""
        if not self.enabled:
            return False
        self._enter(Mode.TORQUE)
        self._tau_cmd = _clip(self._vector(cmd, self._tau_cmd), self._neg_effort, self._effort)
        self._last_cmd = self._clock()
        return True

    def set_command(self, mode: int, names: list[str], values: list[float]) -> bool:
        """One ``JointCommand`` message (mode, names, command) as the bridge receives it."""
        if len(names) != len(values):
            raise ValueError(f"JointCommand names ({len(names)}) and command ({len(values)}) lengths differ")
        cmd = dict(zip(names, values))
        m = Mode(mode)  # ValueError for unknown modes, as the robot rejects them
        if m in (Mode.POSITION, Mode.RAW_POSITION):
            return self.set_positions(cmd, raw=m == Mode.RAW_POSITION)
        return self.set_velocities(cmd) if m == Mode.VELOCITY else self.set_torques(cmd)

    def set_speed_ratio(self, ratio: float) -> None:
        """POSITION-mode speed as a fraction of URDF max velocity, clipped to [0, 1]; persists."""
        self.speed_ratio = float(np.clip(ratio, 0.0, 1.0))

    def set_command_timeout(self, seconds: float) -> None:
        """Timeout (s) for VELOCITY/TORQUE streams (``joint_command_timeout`` topic)."""
        self.command_timeout = max(0.0, float(seconds))

    def hold(self, q: Sequence[float] | None = None) -> None:
        """Switch to POSITION mode holding ``q`` (default: the last measured angles)."""
        q = list(self._q) if q is None else [float(v) for v in q]
        self._q = list(q)
        self._mode = Mode.POSITION
        self._target = _clip(q, self._lo, self._hi)
        self._setpoint = list(q)
        self._vel_cmd = [0.0] * 7
        self._tau_cmd = [0.0] * 7

    def set_enabled(self, enabled: bool) -> None:
        """Disabling freezes the arm where it is; commands are refused until re-enabled."""
        if self.enabled and not enabled:
            self.hold()
        self.enabled = bool(enabled)

    # ----------------------------------------------------------------- control tick
    def update(self, q: Sequence[float], dt: float) -> ArmOutput:
        """Advance one control tick given measured angles ``q``; returns the motor set-points."""
        self._q = [float(v) for v in q]
        mode = self._mode
        if mode in (Mode.VELOCITY, Mode.TORQUE) and self._clock() - self._last_cmd > self.command_timeout:
            self.timeouts += 1
            self.hold()
            mode = self._mode
        if mode == Mode.TORQUE:
            return ArmOutput(True, tuple(self._q), _ZEROS, tuple(self._tau_cmd))
        sp = self._setpoint
        if mode == Mode.VELOCITY:
            new = _clip([s + v * dt for s, v in zip(sp, self._vel_cmd)], self._lo, self._hi)
        elif sp == self._target:
            return ArmOutput(False, tuple(sp), _ZEROS, _ZEROS)  # holding: nothing to integrate
        else:
            ratio = self.speed_ratio if mode == Mode.POSITION else 1.0
            new = []
            for s, t, vm in zip(sp, self._target, self._vmax):
                lim = vm * ratio * dt
                d = t - s
                new.append(s + (lim if d > lim else (-lim if d < -lim else d)))
        vel = tuple((n - s) / dt for n, s in zip(new, sp)) if dt > 0 else _ZEROS
        self._setpoint = new
        return ArmOutput(False, tuple(new), vel, _ZEROS)
