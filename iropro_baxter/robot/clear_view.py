"""Keep the arms out of the Kinect's view before a detection.

Why: the camera sees the robot's own arm as well as the objects. An arm left above the table
after a demonstration or a plan step shows up as a tall column of "objects". iRoPro's programs
began with "sense steps" that moved both arms to fixed poses before detecting; we do the same,
only when an arm is actually over the table, and safely: a planned, collision-checked joint
motion to the arm's neutral pose (which lies outside the table crop) through the motion port.
When the arm cannot start from where it is (its gripper still touches what it just let go), it
first leaves that contact along a checked straight line: up 10 cm, else back along a tilted tool
or back a little and up (as a retreat leaves a grasp point), then goes.
"""

from __future__ import annotations

from typing import Callable, Optional

from ..core.baxter import ARM_SUFFIXES, NEUTRAL, SIDES
from ..core.errors import IroproError
from ..core.moves import leave_contact, resume_arm, retreat_paths, teleop_to
from ..core.ports import MotionPort, RobotIO
from ..core.world import Perceived

#: Region above the table in which an arm endpoint hides objects from the camera (base frame, m).
TABLE_REGION = ((0.25, 1.2), (-0.7, 0.7), (-0.4, 0.35))
LIFT = 0.10
#: rad: how close to neutral the arm must come (it only has to be out of the camera's view).
NEAR_NEUTRAL = 0.02


def arm_over_table(position: tuple[float, float, float]) -> bool:
    return all(lo <= c <= hi for c, (lo, hi) in zip(position, TABLE_REGION))


def _neutral(arm: str) -> dict[str, float]:
    return {f"{arm}_{j}": v for j, v in zip(ARM_SUFFIXES, NEUTRAL)}


def clear_view(io: RobotIO, arms: tuple[str, ...] = SIDES, motion: Optional[MotionPort] = None) -> list[str]:
    """Move every arm that is over the table to neutral; returns the arms moved. With ``motion``
    the move is planned and checked first (a blocked one raises its error naming the obstacle,
    before moving); without (kinematic fakes) it is a lift and a joint move, unchecked."""
    moved = []
    for arm in arms:
        pos, quat = io.endpoint_pose(arm)
        if not arm_over_table((pos[0], pos[1], pos[2])):
            continue
        resume_arm(io, arm)  # a detection the user asked for after a STOP may move the arm again
        if motion is None:
            try:
                teleop_to(io, arm, (pos[0], pos[1], pos[2] + LIFT), quat, linear_steps=3)
            except Exception:
                pass  # no straight way up (e.g. at the top of the workspace): go to neutral directly
            io.move_joints(arm, _neutral(arm), 15.0, NEAR_NEUTRAL)
        else:
            _planned_to_neutral(io, motion, arm, (pos[0], pos[1], pos[2] + LIFT), quat)
        moved.append(arm)
    return moved


def _planned_to_neutral(
    io: RobotIO, motion: MotionPort, arm: str, up: tuple[float, float, float], quat: tuple[float, ...]
) -> None:
    label = "the neutral pose (out of the camera's view)"
    try:
        plan = motion.transit(arm, io.joint_angles(arm), _neutral(arm), motion.scene(), label=label)
    except IroproError as blocked:
        # leave a contact first: straight up, else as a retreat leaves a grasp point (back along a
        # tilted tool, back a little and up); the transit's error when there is no way out
        here = io.endpoint_pose(arm)
        if not leave_contact(io, motion, arm, [[(up, quat)], *retreat_paths(here, LIFT, holding=False)]):
            raise blocked
        plan = motion.transit(arm, io.joint_angles(arm), _neutral(arm), motion.scene(), label=label)
    io.follow_trajectory(arm, plan, 15.0, NEAR_NEUTRAL)


class ClearViewWorld:
    """A world source that clears the camera's view before each detection (through ``motion``
    when given: see :func:`clear_view`)."""

    def __init__(self, io: RobotIO, detect: Callable[[], Perceived], motion: Optional[MotionPort] = None) -> None:
        self.io, self._detect, self.motion = io, detect, motion

    def detect(self) -> Perceived:
        clear_view(self.io, motion=self.motion)
        return self._detect()

    __call__ = detect
