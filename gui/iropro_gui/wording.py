"""How the Problems and Debug tabs put things in words: plan steps as sentences, problems with
their goals, a sensible first goal, the diagnosis fixes once each, and :func:`plain`, the filter
every text the panels show passes through.

Why a module of its own: these are pure functions of the library's objects (no viser, no
controller state), unit-tested headless, and the panels only lay their results out.
"""

from __future__ import annotations

import math
import re
from typing import Any, Iterable, Mapping, Optional, Sequence

from iropro_baxter.core.world import Atom, Literal

POSITION = "position"
_NUMPY = re.compile(r"np\.(?:float|int)\d*\(([^()]*)\)")
_ARRAY = re.compile(r"array\((\[[^()]*\])(?:,\s*dtype=\w+)?\)")
_VARIABLE = re.compile(r"(?<![\w?])\?([A-Za-z_][\w-]*)")
_RADIANS = re.compile(r"(-?\d+(?:\.\d+)?)\s*rad\b")
_LONG_FLOAT = re.compile(r"(-?\d+\.\d{3})\d+")


def plain(text: str) -> str:
    """A text as the user should read it: no numpy reprs (``np.float64(0.64)`` → ``0.64``), no
    PDDL variables (``?obj`` → ``obj``), angles in degrees, at most 3 decimals.

    Why here: messages come from the core, the planner and the robot adapters, written for
    several readers; every text the panels show passes through this one filter."""
    text = _NUMPY.sub(r"\1", text)
    text = _ARRAY.sub(r"\1", text)
    text = _VARIABLE.sub(r"\1", text)
    text = _RADIANS.sub(lambda m: f"{math.degrees(float(m.group(1))):.0f}°", text)
    return _LONG_FLOAT.sub(r"\1", text)


def step_sentence(step: Any, action: Optional[Any]) -> str:
    """One plan step as a sentence, from what its action does: "move base1 from posB onto posM"
    when it takes an object off one thing and puts it on another; else the action with its
    parameters named ("action1 with obj = base1, to = posM")."""
    args = tuple(step.args)
    if action is None:
        return f"{step.action} {' '.join(args)}".strip()
    schema = action.schema
    ground = schema.ground({p.name: a for p, a in zip(schema.parameters, args)})
    put = sorted(a for a in ground.add_effects if a.predicate == "on")
    for a in put:
        obj, dest = a.args
        froms = sorted(
            lit.atom.args[1]
            for lit in ground.preconditions
            if lit.positive and lit.atom.predicate == "on" and lit.atom.args[0] == obj and lit.atom.args[1] != dest
        )
        if froms:
            return f"{step.action}: move {obj} from {froms[0]} onto {dest}"
        return f"{step.action}: put {obj} on {dest}"
    named = ", ".join(f"{p.name} = {a}" for p, a in zip(schema.parameters, args))
    return f"{step.action} with {named}" if named else step.action


def plan_sentences(steps: Sequence[Any], actions: Iterable[Any]) -> list[str]:
    """Every step of a plan as a sentence (see :func:`step_sentence`), in order."""
    by_name = {a.name: a for a in actions}
    return [step_sentence(s, by_name.get(s.action)) for s in steps]


def goals_text(goals: Iterable[Literal], limit: int = 3) -> str:
    """A problem's goals in a line: "base1 is on posM, cube1 is clear (+2 more)"."""
    texts = sorted(g.english() for g in goals)
    if not texts:
        return "no goal yet"
    more = f" (+{len(texts) - limit} more)" if len(texts) > limit else ""
    return ", ".join(texts[:limit]) + more


def default_goal_pair(objects: Mapping[str, str], atoms: Iterable[Atom]) -> tuple[str, str]:
    """The goal form's first row: an object and a position it is not on now (free ones first),
    so the form never starts as "obj1 is on obj1". ('', '') when there is nothing to choose."""
    things = sorted(o for o, t in objects.items() if t != POSITION)
    places = sorted(o for o, t in objects.items() if t == POSITION)
    if not things or (not places and len(things) < 2):
        names = sorted(objects)
        return (names[0], names[1] if len(names) > 1 else "") if names else ("", "")
    atoms = set(atoms)
    obj = things[0]
    occupied = {a.args[1] for a in atoms if a.predicate == "on"}
    on_now = {a.args[1] for a in atoms if a.predicate == "on" and a.args[0] == obj}
    candidates = [p for p in places if p not in on_now]
    free = [p for p in candidates if p not in occupied]
    dest = (free or candidates or [t for t in things if t != obj] or [""])[0]
    return obj, dest


def unique_fixes(findings: Sequence[Any]) -> list[tuple[int, int, str]]:
    """(finding, fix, text) of every diagnosis fix, each text once (two findings often offer the
    same fix; the Debug tab shows it once)."""
    seen: set[str] = set()
    out: list[tuple[int, int, str]] = []
    for i, f in enumerate(findings):
        for j, fx in enumerate(f.fixes):
            if fx.text not in seen:
                seen.add(fx.text)
                out.append((i, j, fx.text))
    return out
