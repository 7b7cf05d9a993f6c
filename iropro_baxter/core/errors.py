"""One error family for the whole project: every error we raise on purpose is an :class:`IroproError`.

Why a common root: the GUI, the ROS nodes and the command line must tell an error *written for
the user* (a bad name, an unreachable pose, a lost robot: the message says what is wrong and
what to do) from a programming bug (a ``KeyError`` deep in the code). The first is shown as it
is; the second is shown as "internal error" and its traceback goes to the log
(:func:`internal_error_text`). Before this module every layer kept a list of exception types to
treat as user errors, which had to include bare ``ValueError`` and ``RuntimeError`` and so
showed bugs as user messages.

The subclasses say which part of the work failed, so callers can react per kind (e.g. a
perception error pauses an execution, a cancel ends it quietly). Concrete classes keep the
built-in base they had (``class WorldError(IroproInputError, ValueError)``), so existing
``except ValueError`` handlers still catch them.
"""

from __future__ import annotations


class IroproError(Exception):
    """Root of the project's errors; ``str(e)`` is a message for the user (what and how to fix)."""


class IroproInputError(IroproError):
    """Something the user typed, clicked or wrote in a file is invalid: a name, an edit, a
    literal, a PDDL text, a library document, a scenario, an operation done out of order."""


class IroproPlanningError(IroproError):
    """Planning could not run (the planner worker did not start); "no plan exists" is not an
    error but a :class:`~iropro_baxter.core.planning.planner.PlanResult` outcome."""


class IroproPerceptionError(IroproError):
    """The scene could not be detected (no camera data, the perception service is down, a
    point cloud that cannot be segmented)."""


class IroproRobotError(IroproError):
    """The robot did not do what it was told: a move timed out, no IK solution, the gripper
    failed, the robot stopped answering."""


class IroproExecutionError(IroproError):
    """A taught program or a plan step could not be executed (the message names the keyframe
    or the step and the cause)."""


class Cancelled(IroproError):
    """The user stopped the work (the GUI's STOP, an actionlib preempt); the arms hold.

    The one class for a stop in every layer: a GUI job, a program and a plan execution all
    raise this class or a subclass (the program executor's carries the keyframe)."""


def internal_error_text(e: BaseException) -> str:
    """What a user sees for an error that is *not* an :class:`IroproError` (a bug): its type and
    message, and where to look. The caller logs the traceback."""
    return f"internal error: {type(e).__name__}: {e} (details in the log)"


def user_message(e: BaseException) -> str:
    """The text to show for ``e``: its own message for an :class:`IroproError`, else the
    internal-error text of :func:`internal_error_text`."""
    if isinstance(e, IroproError):
        return str(e) or type(e).__name__
    return internal_error_text(e)


__all__ = [
    "IroproError",
    "IroproInputError",
    "IroproPlanningError",
    "IroproPerceptionError",
    "IroproRobotError",
    "IroproExecutionError",
    "Cancelled",
    "internal_error_text",
    "user_message",
]
