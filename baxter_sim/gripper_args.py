"""Checks of the fields of a received ``EndEffectorCommand``, before any of it is used.

Why a module of its own: every gripper kind parses the same ``args`` JSON and reads numbers out
of it, and each unchecked spot was a way to kill the simulator with one message (a 400-digit
integer: OverflowError in ``float``; 2,000 nested ``[``: RecursionError in ``json.loads``). A
real robot ignores such a command and says why; these helpers give the reason as text.
"""

from __future__ import annotations

import json
import math
from typing import Any

#: Longest ``args`` text handled (the SDK's are a few dozen characters).
MAX_ARGS_CHARS = 4096
#: Deepest JSON nesting of ``args`` handled (the SDK's are flat objects).
MAX_ARGS_DEPTH = 8
#: Longest excerpt of a received value quoted in a log message.
MAX_SHOWN_CHARS = 80


def finite_number(value: Any) -> float | None:
    """``value`` as a float if it is a JSON number that is finite as a float, else None.

    Why not ``math.isfinite(value)``: it raises OverflowError for an integer beyond float range
    (JSON integers are unbounded), and so does ``float(value)``.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        x = float(value)
    except OverflowError:
        return None
    return x if math.isfinite(x) else None


def shown(value: Any, limit: int = MAX_SHOWN_CHARS) -> str:
    """``repr(value)`` cut to ``limit`` characters, for one readable log line."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**30:
        return f"a {len(str(abs(value)))}-digit integer"
    try:
        text = repr(value)
    except (ValueError, RecursionError):  # an int past sys.get_int_max_str_digits, a deep list
        return f"a {type(value).__name__}"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def json_depth(text: str) -> int:
    """Deepest ``[``/``{`` nesting of JSON ``text`` (brackets inside strings do not count)."""
    depth = deepest = 0
    in_string = escaped = False
    for ch in text:
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in "]}":
            depth -= 1
    return deepest


def parse_args(text: str) -> tuple[dict[str, Any] | None, str | None]:
    """``(args, None)`` for a valid ``args`` text, else ``(None, why it is refused)``."""
    if len(text) > MAX_ARGS_CHARS:
        return None, f"args are {len(text)} characters long; send at most {MAX_ARGS_CHARS}"
    if not text.strip():
        return {}, None
    depth = json_depth(text)
    if depth > MAX_ARGS_DEPTH:
        return None, f"args are nested {depth} levels deep; send a flat JSON object (at most {MAX_ARGS_DEPTH} levels)"
    try:
        args = json.loads(text)
    except (ValueError, RecursionError) as exc:
        return None, f"args are not JSON ({shown(str(exc))}): {shown(text)}"
    if not isinstance(args, dict):
        return None, f"args must be a JSON object, got {shown(text)}"
    return args, None
