"""Motion errors: raised before the arm moves, in words a user can act on.

Why one class per failure: the executor maps them to the GUI's step failure (Retry / Replan /
Skip / Abort) and the diagnosis names the obstacle, so the obstacle and the arm travel with the
exception, not only in its text.

They are :class:`~iropro_baxter.core.errors.IroproRobotError` (the robot cannot do what it was
told; the message is for the user) and keep RuntimeError as their built-in base.
"""

from __future__ import annotations

from ..core.errors import IroproRobotError


class MotionError(IroproRobotError, RuntimeError):
    """No collision-free motion: nothing was sent to the arm."""

    def __init__(self, message: str, *, arm: str = "", obstacle: str = "", link: str = "") -> None:
        super().__init__(message)
        self.arm = arm
        #: scene name of what is in the way ('cube2', 'table', or a robot link such as 'torso')
        self.obstacle = obstacle
        #: the robot link (or held object) that would touch it
        self.link = link


class StartInCollision(MotionError):
    """The arm's current configuration already touches an obstacle that the query does not allow."""


class GoalInCollision(MotionError):
    """The goal configuration touches an obstacle that the query does not allow."""


class PathBlocked(MotionError):
    """Start and goal are free but no free motion between them was found within the budget."""


class LineBlocked(MotionError):
    """A straight Cartesian segment (approach, retreat, demonstrated line) hits an obstacle."""


class LineNotStraight(MotionError):
    """The joint path through a line's IK waypoints takes the endpoint off the line."""
