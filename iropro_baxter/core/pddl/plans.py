"""Plans as planners print them → steps with our names, and back to FF's format.

Why: Fast Downward writes ``(move c1 pa pb)`` lines and a trailing ``; cost = N`` line; FF prints
``step 0: MOVE C1 PA PB``. Both lose the user's capitalisation, so names are mapped back
case-insensitively; an unknown name is an error, never passed on to the robot.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Mapping

from ..errors import IroproInputError


@dataclass(frozen=True)
class PlanStep:
    action: str
    args: tuple[str, ...]

    def __str__(self) -> str:
        return f"({' '.join((self.action,) + self.args)})"


class PlanParseError(IroproInputError, ValueError):
    """The planner's plan text names something we do not know or is malformed."""


#: What every refusal of planner output adds: nothing reaches the robot, and what to try.
_NOT_RUN = "the plan is not executed; solve again or choose another planner mode (e.g. 'ff')"


_FF_LINE = re.compile(r"^\s*(?:step\s+)?\d+\s*:\s*(.+?)\s*$", re.IGNORECASE)


def parse_plan(
    text: str, actions: Mapping[str, str] | None = None, objects: Mapping[str, str] | None = None
) -> list[PlanStep]:
    """Steps from FD ``sas_plan`` text or FF ``step N:`` output.

    ``actions`` / ``objects`` map lower-case names to ours; when given, unknown names raise."""
    steps: list[PlanStep] = []
    ff = re.search(r"^\s*step\s+\d+\s*:", text, re.IGNORECASE | re.MULTILINE) is not None
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith(";"):
            continue
        if ff:
            m = _FF_LINE.match(raw)
            if not m:
                continue
            tokens = m.group(1).replace("(", " ").replace(")", " ").split()
        else:
            if not (line.startswith("(") and line.endswith(")")):
                raise PlanParseError(
                    f"planner output: unexpected line {line!r} (a step is '(action arg ...)'); " + _NOT_RUN
                )
            tokens = line[1:-1].split()
        if not tokens:
            raise PlanParseError(f"planner output: empty step in line {raw!r}; " + _NOT_RUN)
        steps.append(
            PlanStep(_map(tokens[0], actions, "action"), tuple(_map(t, objects, "object") for t in tokens[1:]))
        )
    return steps


def _map(name: str, table: Mapping[str, str] | None, what: str) -> str:
    if table is None:
        return name
    try:
        return table[name.lower()]
    except KeyError:
        raise PlanParseError(f"planner output: the planner returned an unknown {what} {name!r}; " + _NOT_RUN) from None


def format_ff(steps: list[PlanStep]) -> str:
    """FF's own output format (upper case), for consumers that expect ``rosrun ff ff``."""
    if not steps:
        return "ff: found legal plan as follows\n\nstep\n"
    lines = [
        f"{'step' if i == 0 else '    '} {i:4d}: {' '.join((s.action,) + s.args).upper()}" for i, s in enumerate(steps)
    ]
    return "ff: found legal plan as follows\n\n" + "\n".join(lines) + "\n\ntime spent: 0.00 seconds total\n"


def format_sas(steps: list[PlanStep]) -> str:
    """Fast Downward's plan-file format."""
    return (
        "".join(f"({' '.join((s.action,) + s.args).lower()})\n" for s in steps) + f"; cost = {len(steps)} (unit cost)\n"
    )
