"""Keep the arms out of the Kinect's view before a detection.

Why: the camera sees the robot's own arm as well as the objects. An arm left above the table
after a demonstration or a plan step shows up as a tall column of "objects". iRoPro's programs
began with "sense steps" that moved both arms to fixed poses before detecting; we do the same,
only when an arm is actually over the table, and safely: straight up first, then to the arm's
neutral pose (which lies outside the table crop).
"""

from __future__ import annotations

from typing import Callable

from ..core.baxter import ARM_SUFFIXES, NEUTRAL, SIDES
from ..core.moves import resume_arm, teleop_to
from ..core.ports import RobotIO
from ..core.world import Perceived

#: Region above the table in which an arm endpoint hides objects from the camera (base frame, m).
TABLE_REGION = ((0.25, 1.2), (-0.7, 0.7), (-0.4, 0.35))
LIFT = 0.10


def arm_over_table(position: tuple[float, float, float]) -> bool:
    return all(lo <= c <= hi for c, (lo, hi) in zip(position, TABLE_REGION))


def clear_view(io: RobotIO, arms: tuple[str, ...] = SIDES) -> list[str]:
    """Move every arm that is over the table up and back to neutral; returns the arms moved."""
    moved = []
    for arm in arms:
        pos, quat = io.endpoint_pose(arm)
        if not arm_over_table(tuple(pos)):
            continue
        resume_arm(io, arm)  # a detection the user asked for after a STOP may move the arm again
        try:
            teleop_to(io, arm, (pos[0], pos[1], pos[2] + LIFT), quat, linear_steps=3)
        except Exception:
            pass  # no straight way up (e.g. at the top of the workspace): go to neutral directly
        io.move_joints(arm, {f"{arm}_{j}": v for j, v in zip(ARM_SUFFIXES, NEUTRAL)}, 15.0, 0.02)
        moved.append(arm)
    return moved


class ClearViewWorld:
    """A world source that clears the camera's view before each detection."""

    def __init__(self, io: RobotIO, detect: Callable[[], Perceived]) -> None:
        self.io, self._detect = io, detect

    def detect(self) -> Perceived:
        clear_view(self.io)
        return self._detect()

    __call__ = detect
