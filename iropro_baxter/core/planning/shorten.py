"""Shorten a satisficing plan after the search: drop steps the goal does not need.

Why: every step is about ten seconds of robot time, while this check costs milliseconds. Greedy
searches (FF's enforced hill-climbing and its greedy fallback) return plans with detours: an
object moved to a position and later moved on, or moved away and back. Two cheap passes remove
most of them without any further search, and the result is still a plan of the same domain
(every remaining step applicable where it stands, the goal reached), so the reach-aware
preconditions and the physical checks still hold:

1. **Action elimination** (greedy, as in Nakhost & Müller 2010): try dropping step *i*
   together with every later step that is no longer applicable without it; keep the drop if
   the goal still holds at the end.
2. **Detour merge**: when step *j* is the next step of the same action on the same object (the
   first argument) as step *i*, try one step in place of both, binding *i*'s start and *j*'s
   destination (``move c1 pA pB`` ... ``move c1 pB pC`` → ``move c1 pA pC``); it is kept when
   the types allow it and every step of the new plan is applicable where it stands (so nothing
   in between needed the object at pB) and the goal still holds.

Both are deterministic (a fixed scan order, no randomness, no clock): the same plan in gives
the same plan out. An optimal plan cannot get shorter; the planner only runs this on plans that
did not come from optimal search.
"""

from __future__ import annotations

from ..actions.schema import GroundAction
from ..domain import Domain, Problem
from ..pddl.plans import PlanStep
from ..world import State, WorldError
from .validate import ground_step, validate_plan

#: Plans longer than this are returned as they are (the passes are quadratic in the length).
MAX_STEPS = 200


def _run(ground: list[GroundAction], init: State) -> tuple[list[int], State]:
    """Apply the steps in order, skipping any that is not applicable: (kept indices, end state)."""
    kept, state = [], init
    for k, g in enumerate(ground):
        if g.applicable(state):
            kept.append(k)
            state = g.apply(state)
    return kept, state


def _reaches(problem: Problem, state: State) -> bool:
    return all(state.holds(g) for g in problem.goals)


def _eliminate(problem: Problem, ground: list[GroundAction], steps: list[PlanStep]) -> bool:
    """One left-to-right pass of action elimination over ``ground``/``steps`` (in place).
    ``state`` is the state before step ``i``: a drop keeps the steps before ``i``, so it stays."""
    changed, i, state = False, 0, problem.init
    while i < len(ground):
        kept, end = _run(ground[i + 1 :], state)
        if _reaches(problem, end):
            keep = list(range(i)) + [i + 1 + k for k in kept]
            ground[:] = [ground[k] for k in keep]
            steps[:] = [steps[k] for k in keep]
            changed = True
        else:
            state = ground[i].apply(state)
            i += 1
    return changed


def _merge(domain: Domain, problem: Problem, ground: list[GroundAction], steps: list[PlanStep]) -> bool:
    """Replace the first mergeable pair of same-object steps by one step (in place)."""
    for i, si in enumerate(steps):
        for j in range(i + 1, len(steps)):
            sj = steps[j]
            if sj.action != si.action or not si.args or sj.args[:1] != si.args[:1]:
                continue
            merged = PlanStep(si.action, (si.args[0],) + _blend(si.args[1:], sj.args[1:]))
            if merged in (si, sj):
                continue
            try:
                g = ground_step(domain, problem, merged)
            except WorldError:
                continue
            cand_g = ground[:i] + ground[i + 1 : j] + [g] + ground[j + 1 :]
            cand_s = steps[:i] + steps[i + 1 : j] + [merged] + steps[j + 1 :]
            kept, end = _run(cand_g, problem.init)
            if len(kept) == len(cand_g) and _reaches(problem, end):
                ground[:], steps[:] = cand_g, cand_s
                return True
            break  # the object's next step of this action was the candidate; later ones need it
    return False


def _blend(first: tuple[str, ...], last: tuple[str, ...]) -> tuple[str, ...]:
    """The merged step's other arguments: where ``first`` and ``last`` differ at a slot the
    first step's *from* value is kept if it is the slot ``last`` left from, else ``last``'s.
    For the usual ``(object, from, to)`` this is ``(from of first, to of last)``."""
    if len(first) != len(last):
        return last
    out = list(last)
    for k in range(len(first) - 1):
        # a "from" slot (k) followed by a "to" slot (k+1): keep where the object started
        if last[k] == first[k + 1] and first[k] != last[k]:
            out[k] = first[k]
    return tuple(out)


def shorten(domain: Domain, problem: Problem, steps: list[PlanStep]) -> list[PlanStep]:
    """A plan no longer than ``steps`` that still reaches the goal (``steps`` itself if it is
    not a valid plan, longer than :data:`MAX_STEPS`, or nothing can be dropped)."""
    if not steps or len(steps) > MAX_STEPS or not validate_plan(domain, problem, steps).ok:
        return list(steps)
    out = list(steps)
    ground = [ground_step(domain, problem, s) for s in out]
    while True:
        a = _eliminate(problem, ground, out)
        b = _merge(domain, problem, ground, out)
        if not (a or b):
            break
    if len(out) == len(steps):
        return out  # nothing dropped: the plan as it came, already validated above
    return out if validate_plan(domain, problem, out).ok else list(steps)
