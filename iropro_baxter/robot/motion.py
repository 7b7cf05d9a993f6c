"""Cartesian moves of the endpoint built from the IK service and joint-space moves.

Why straight-line waypoints: a single joint-space move between two poses near the table sweeps
the gripper through objects; a descent or a lift must follow a straight line.
"""

from __future__ import annotations

from typing import Sequence

from ..core.errors import IroproRobotError
from ..core.geometry import Quat, Vec3
from .ik import IK
from .limb import Limb


class NoIKSolution(IroproRobotError, RuntimeError):
    """The pose cannot be reached; the message names it."""


def solve_or_raise(
    ik: IK, limb: Limb, position: Sequence[float], orientation: Sequence[float], seed: dict[str, float] | None = None
) -> dict[str, float]:
    sol = ik.solve(limb.side, position, orientation, seed=seed or limb.joint_angles())
    if sol is None:
        raise NoIKSolution(
            f"no IK solution for the {limb.side} arm at position "
            f"{tuple(round(float(c), 3) for c in position)}, orientation {tuple(orientation)}"
        )
    return sol


def move_to_pose(
    limb: Limb,
    ik: IK,
    position: Sequence[float],
    orientation: Sequence[float],
    timeout: float = 15.0,
    threshold: float = 0.005,
) -> dict[str, float]:
    """Joint-space move to the IK solution of a pose (seeded with the current angles)."""
    sol = solve_or_raise(ik, limb, position, orientation)
    limb.move_to_joint_positions(sol, timeout=timeout, threshold=threshold)
    return sol


def linear_move(
    limb: Limb,
    ik: IK,
    start: Vec3,
    end: Vec3,
    orientation: Quat,
    steps: int = 8,
    timeout: float = 15.0,
    threshold: float = 0.01,
) -> None:
    """Move the endpoint along the straight segment start → end at fixed orientation."""
    seed = limb.joint_angles()
    for k in range(1, steps + 1):
        t = k / steps
        p = tuple(s + (e - s) * t for s, e in zip(start, end))
        seed = solve_or_raise(ik, limb, p, orientation, seed)
        limb.move_to_joint_positions(seed, timeout=timeout, threshold=threshold if k < steps else 0.004)
