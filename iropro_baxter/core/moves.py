"""Motion helpers over the :class:`~iropro_baxter.core.ports.RobotIO` port.

Why here and not in teaching or execution: the recorder's teleoperation, the program executor,
the GUI's gizmo and the camera's clear-view moves all need them, and teaching and execution must
not import each other. Everything goes through the port, so these run unchanged on a robot, in
the emulator and on a test fake.

The optional abilities of a robot (:class:`~iropro_baxter.core.ports.Haltable`,
:class:`~iropro_baxter.core.ports.Settling`, :class:`~iropro_baxter.core.ports.GripperKind`) are
used only when the IO has them: a kinematic fake never swings, never needs a halt, and does not
say which gripper it carries.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

from .actions.program import ProgramError
from .ports import RobotIO


def halt_arm(io: RobotIO, arm: str) -> bool:
    """Hold ``arm`` now, also mid-move (a STOP from another thread); False when the IO cannot."""
    halt = getattr(io, "halt", None)
    if halt is None:
        return False
    halt(arm)
    return True


def resume_arm(io: RobotIO, arm: str) -> None:
    """Lift a STOP's halt on ``arm`` (an IO without ``halt``/``resume`` never halts). Called where
    a motion starts on purpose: a program run, the user's next gizmo move or detection."""
    resume = getattr(io, "resume", None)
    if resume is not None:
        resume(arm)


def settle_arm(io: RobotIO, arm: str) -> bool:
    """Wait until ``arm`` has stopped swinging (before a grasp or a release); an IO that cannot
    tell (a fake) is always still."""
    settle = getattr(io, "settle", None)
    return True if settle is None else bool(settle(arm))


def gripper_kind(io: RobotIO, arm: str) -> Optional[str]:
    """``'electric'``, ``'suction'`` or None when the IO does not say."""
    kind = getattr(io, "gripper_type", None)
    return None if kind is None else kind(arm)


def teleop_to(
    io: RobotIO,
    arm: str,
    position: Sequence[float],
    orientation: Sequence[float],
    linear_steps: int = 0,
    timeout: float = 15.0,
) -> None:
    """Simulator teleoperation: drive the endpoint to a pose (straight line with ``linear_steps`` > 0).

    This is how a scripted "user" (and the GUI's gizmo) moves the simulated arm; the recorder
    then reads the pose back from the state topics exactly as it would on a robot moved by hand.
    Raises :class:`~iropro_baxter.core.actions.program.ProgramError` naming the fix for a bad or
    unreachable target.
    """
    target = tuple(position) + tuple(orientation)
    if (
        len(tuple(position)) != 3
        or len(tuple(orientation)) != 4
        or not all(isinstance(c, (int, float)) and math.isfinite(c) for c in target)
    ):
        raise ProgramError(
            f"teleoperation: the target pose must be 3 + 4 finite numbers, got {target}; "
            "drag the gizmo back over the table"
        )
    start = io.endpoint_pose(arm)[0]
    n = max(1, linear_steps)
    seed = io.joint_angles(arm)
    for k in range(1, n + 1):
        t = k / n if linear_steps else 1.0
        p = tuple(s + (e - s) * t for s, e in zip(start, position))
        sol = io.solve_ik(arm, (p, tuple(orientation)), seed)  # type: ignore[arg-type]
        if sol is None:
            raise ProgramError(
                f"teleoperation: no IK solution for the {arm} arm at "
                f"{tuple(round(c, 3) for c in p)}; the pose is out of reach: move the target "
                "closer to the robot or use the other arm"
            )
        io.move_joints(arm, sol, timeout, 0.004 if k == n else 0.01)
        seed = sol


__all__ = ["halt_arm", "resume_arm", "settle_arm", "gripper_kind", "teleop_to"]
