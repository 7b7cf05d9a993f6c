"""User-typed names: the one gate between what a user types and PDDL text or file paths.

A valid name is a PDDL identifier that is also safe as a file name: a letter first, then
letters, digits, ``_`` or ``-``; at most 48 characters; not a PDDL keyword. Names are compared
case-insensitively (planners upper-case them), so ``Move`` and ``move`` are the same name.
"""

from __future__ import annotations

import re

from .errors import IroproInputError

#: Matched with ``fullmatch`` (and anchored with ``\Z``, not ``$``): ``$`` also matches before a
#: final newline, which let ``house\n`` pass beside ``house``.
NAME_RE = re.compile(r"\A[A-Za-z][A-Za-z0-9_-]{0,47}\Z")
#: Words with a meaning in PDDL (and ``object``, PDDL's built-in root type).
RESERVED = frozenset(
    {
        "define",
        "domain",
        "problem",
        "requirements",
        "types",
        "constants",
        "predicates",
        "action",
        "parameters",
        "precondition",
        "effect",
        "objects",
        "init",
        "goal",
        "and",
        "or",
        "not",
        "imply",
        "exists",
        "forall",
        "when",
        "either",
        "object",
        "number",
        "either",
        "increase",
        "decrease",
    }
)


class NameError_(IroproInputError, ValueError):
    """A name is not acceptable; the message names the field and says how to fix it."""


def check_name(value: object, field: str) -> str:
    """Return ``value`` if it is a valid name, else raise :class:`NameError_` naming ``field``."""
    if not isinstance(value, str):
        raise NameError_(f"{field}: expected a name (text), got {type(value).__name__}")
    if not value:
        raise NameError_(f"{field}: the name is empty; type a name that starts with a letter")
    if not NAME_RE.fullmatch(value):
        bad = sorted({c for c in value if not (c.isascii() and (c.isalnum() or c in "_-"))})
        if len(value) > 48:
            why = f"is {len(value)} characters long; use at most 48"
        elif not value[0].isascii() or not value[0].isalpha():
            why = "must start with a letter (a-z)"
        else:
            shown = " ".join(repr(c) for c in bad[:10]) + (" ..." if len(bad) > 10 else "")
            why = f"contains {shown}; use only letters, digits, '_' and '-'"
        raise NameError_(f"{field}: {_shown(value)} {why}")
    if value.lower() in RESERVED:
        raise NameError_(f"{field}: {value!r} is a reserved PDDL word; choose another name (e.g. '{value}1')")
    return value


def _shown(value: str, limit: int = 60) -> str:
    """``repr`` of a rejected name, cut short: a message must stay one readable line."""
    return repr(value) if len(value) <= limit else repr(value[:limit]) + "..."


def is_valid_name(value: object) -> bool:
    try:
        check_name(value, "name")
        return True
    except NameError_:
        return False


def check_type_name(value: object, field: str) -> str:
    """Like :func:`check_name`, but ``object`` is allowed: iRoPro's hierarchy has a type named
    ``object``, which the PDDL writer renames (PDDL's own root type is ``object``)."""
    if value == "object":
        return value
    return check_name(value, field)
