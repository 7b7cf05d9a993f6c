"""Bounds of one planning request: its timeout and the size of the problem it may carry.

Why bounds: the planner serves other clients (the GUI, the executor node, jsk clients) from a
few worker processes. An unbounded request, e.g. a timeout of 1e9 s or a problem with thousands
of objects, would hold a worker for days, and a NaN or negative timeout used to reach the
worker and come back as a misleading "the planner was hung". Every request is checked here, before
any process is involved, and a refusal names the field and the accepted range.

The limits (also in the README's "Task planning" section):

* ``timeout``: a finite number of seconds, 0 < timeout ≤ :data:`MAX_TIMEOUT_S` (60 s). A plan
  that needs longer is not one a user waits for at the robot; mode ``ff`` is faster.
* PDDL text (:meth:`~.planner.Planner.plan_text`): at most :data:`MAX_PDDL_BYTES` per text.
* objects in a problem: at most :data:`MAX_OBJECTS` (a tabletop has tens; grounding grows
  with the cube of the object count).
"""

from __future__ import annotations

import math
from numbers import Real

from ..errors import IroproInputError

MAX_TIMEOUT_S = 60.0
MAX_PDDL_BYTES = 1_000_000
MAX_OBJECTS = 100


class PlanRequestError(IroproInputError, ValueError):
    """A planning request outside the bounds above; the message names the field and the range."""


def check_timeout(timeout: object, field: str = "timeout") -> float:
    """``timeout`` as float seconds, or :class:`PlanRequestError` saying what is accepted."""
    accepted = f"give a number of seconds, 0 < {field} <= {MAX_TIMEOUT_S:g}"
    if isinstance(timeout, bool) or not isinstance(timeout, Real):
        raise PlanRequestError(f"{field}: {timeout!r} is not a number of seconds; {accepted}")
    t = float(timeout)
    if math.isnan(t):
        raise PlanRequestError(f"{field}: nan is not a number of seconds; {accepted}")
    if t <= 0:
        raise PlanRequestError(f"{field}: {t:g} s must be more than 0; {accepted}")
    if t > MAX_TIMEOUT_S:
        raise PlanRequestError(
            f"{field}: {t:g} s is above the maximum of {MAX_TIMEOUT_S:g} s; {accepted} "
            "(for a large problem try mode 'ff')"
        )
    return t


def check_text(text: object, field: str) -> str:
    """A PDDL text within :data:`MAX_PDDL_BYTES` (UTF-8), else :class:`PlanRequestError`."""
    if not isinstance(text, str):
        raise PlanRequestError(f"{field}: expected PDDL text, got {type(text).__name__}")
    n = len(text.encode("utf-8", errors="replace"))
    if n > MAX_PDDL_BYTES:
        raise PlanRequestError(
            f"{field}: {n} bytes is above the limit of {MAX_PDDL_BYTES} bytes; send a smaller domain or problem"
        )
    return text


def check_objects(count: int, field: str = "problem objects") -> None:
    """At most :data:`MAX_OBJECTS` objects, else :class:`PlanRequestError`."""
    if count > MAX_OBJECTS:
        raise PlanRequestError(
            f"{field}: {count} objects is above the limit of {MAX_OBJECTS}; plan with fewer objects (split the task)"
        )


__all__ = [
    "MAX_TIMEOUT_S",
    "MAX_PDDL_BYTES",
    "MAX_OBJECTS",
    "PlanRequestError",
    "check_timeout",
    "check_text",
    "check_objects",
]
