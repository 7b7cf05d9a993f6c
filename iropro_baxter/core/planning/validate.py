"""Check a plan before it reaches the robot: STRIPS semantics, then physics.

Why both: a planner can return a plan that PDDL validators accept but a robot cannot execute
(an object put on itself, then "teleported" with its pile, planners.md §5), and a domain taught
by demonstration can lack a precondition (``clear ?to``) so that two objects end up on one
position. The STRIPS check uses :meth:`GroundAction.apply`, the same semantics execution and the
step-by-step simulation use.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..actions.schema import GroundAction
from ..domain import Domain, Problem
from ..pddl.plans import PlanStep
from ..pddl.writer import distinct_pairs
from ..world import State, WorldError


@dataclass(frozen=True)
class PlanCheck:
    """``ok`` when every step applies, the goal holds at the end and no state is degenerate."""

    ok: bool
    problems: tuple[str, ...] = ()
    failed_step: int | None = None  # 0-based index of the first bad step
    states: tuple[State, ...] = field(default_factory=tuple)  # initial state, then after each step


def physical_problems(state: State) -> list[str]:
    """Degenerate ``on`` configurations: self-support, two supports, two objects on one
    support, cycles. Plain-English sentences; empty when the state is physically possible."""
    ons = sorted(a for a in state.atoms if a.predicate == "on" and len(a.args) == 2)
    out: list[str] = []
    below: dict[str, list[str]] = {}
    above: dict[str, list[str]] = {}
    for a in ons:
        x, y = a.args
        if x == y:
            out.append(f"{x} is on itself")
        below.setdefault(x, []).append(y)
        above.setdefault(y, []).append(x)
    out += [f"{x} is on {len(ys)} things at once ({', '.join(ys)})" for x, ys in below.items() if len(ys) > 1]
    out += [f"{len(xs)} objects are on {y} ({', '.join(xs)}); only one fits" for y, xs in above.items() if len(xs) > 1]
    for start in below:
        seen, cur = [start], start
        while len(below.get(cur, [])) == 1:
            cur = below[cur][0]
            if cur == start and len(seen) > 1:
                out.append("objects stand on each other in a circle: " + " on ".join(seen + [start]))
                break
            if cur in seen:
                break
            seen.append(cur)
    return sorted(set(out))


def ground_step(domain: Domain, problem: Problem, step: PlanStep) -> GroundAction:
    """Bind a plan step to its schema, checking arity, argument types and distinctness."""
    schema = domain.action(step.action)
    if len(step.args) != len(schema.parameters):
        raise WorldError(f"{schema.name} takes {len(schema.parameters)} arguments, the plan gives {len(step.args)}")
    objs = problem.init.objects
    for p, arg in zip(schema.parameters, step.args):
        if arg not in objs:
            raise WorldError(f"{schema.name}: {arg!r} is not an object of the problem")
        if not domain.types.is_a(objs[arg], p.type):
            raise WorldError(f"{schema.name}: ?{p.name} must be a {p.type.upper()}, but {arg} is a {objs[arg].upper()}")
    binding = {p.name: a for p, a in zip(schema.parameters, step.args)}
    for a, b in distinct_pairs(schema, domain.types):
        if binding[a] == binding[b]:
            raise WorldError(f"{schema.name}: ?{a} and ?{b} are both {binding[a]}; they must be different")
    return schema.ground(binding)


def validate_plan(domain: Domain, problem: Problem, steps: list[PlanStep], physical: bool = True) -> PlanCheck:
    """Simulate ``steps`` from the initial state; report the first failure in plain English."""
    state = problem.init
    states = [state]
    for i, step in enumerate(steps):
        try:
            g = ground_step(domain, problem, step)
        except WorldError as e:
            return PlanCheck(False, (f"step {i + 1} {step}: {e}",), i, tuple(states))
        unmet = g.unmet(state)
        if unmet:
            why = "; ".join(l.english() for l in unmet)
            return PlanCheck(False, (f"step {i + 1} {step}: not possible because {why} is not true",), i, tuple(states))
        state = g.apply(state)
        states.append(state)
        if physical:
            bad = [p for p in physical_problems(state) if p not in physical_problems(states[-2])]
            if bad:
                return PlanCheck(False, tuple(f"step {i + 1} {step}: {b}" for b in bad), i, tuple(states))
    missing = [g for g in sorted(problem.goals) if not state.holds(g)]
    if missing:
        return PlanCheck(
            False,
            tuple(f"after the plan, the goal '{g.english()}' is not reached" for g in missing),
            None,
            tuple(states),
        )
    return PlanCheck(True, (), None, tuple(states))
