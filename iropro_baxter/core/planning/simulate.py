"""Step-by-step plan simulation in English, and the effect check execution will use.

Why: when a user says "this plan is wrong", the GUI shows the plan replayed on the perceived
state: each step's preconditions (which hold, which do not), what changes, and the state after.
:func:`check_effects` is the pure comparison the closed-loop executor runs after each step
(expected state from the plan vs the re-detected state), kept here so it has no ROS dependency.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..domain import Domain, Problem
from ..pddl.plans import PlanStep
from ..world import Literal, State, WorldError
from .validate import ground_step, physical_problems


def describe_state(state: State, skip: tuple[str, ...] = ("stackable", "flat", "thin")) -> list[str]:
    """The state as sentences (static object properties left out by default)."""
    return [Literal(a).english() for a in sorted(state.atoms) if a.predicate not in skip]


@dataclass(frozen=True)
class SimStep:
    index: int  # 1-based
    step: PlanStep
    possible: bool
    preconditions: tuple[tuple[str, bool], ...]  # (English, holds)
    added: tuple[str, ...]
    removed: tuple[str, ...]
    state_after: State | None
    problems: tuple[str, ...] = ()

    def english(self) -> str:
        head = f"Step {self.index}: {self.step}" + ("" if self.possible else "  (NOT POSSIBLE)")
        pre = [f"  {'ok ' if ok else 'NO '} {t}" for t, ok in self.preconditions]
        eff = [f"  then: {t}" for t in self.added] + [f"  no longer: {t}" for t in self.removed]
        return "\n".join([head] + pre + eff + [f"  problem: {p}" for p in self.problems])


@dataclass(frozen=True)
class Simulation:
    steps: tuple[SimStep, ...]
    goals: tuple[tuple[str, bool], ...]  # goal sentences and whether they hold at the end
    final: State

    @property
    def ok(self) -> bool:
        return all(s.possible and not s.problems for s in self.steps) and all(ok for _, ok in self.goals)

    def english(self) -> str:
        goal = [f"Goal: {'ok ' if ok else 'NO '} {t}" for t, ok in self.goals]
        return "\n".join([s.english() for s in self.steps] + goal)


def simulate(domain: Domain, problem: Problem, steps: list[PlanStep], start: State | None = None) -> Simulation:
    """Replay ``steps`` from ``start`` (default: the problem's initial state, e.g. the perceived
    state). Unlike validation it does not stop at the first impossible step: it applies the
    step anyway so the user sees what the plan assumed."""
    state = start if start is not None else problem.init
    out: list[SimStep] = []
    prob = Problem(problem.name, state, problem.goals)
    for i, s in enumerate(steps, 1):
        try:
            g = ground_step(domain, prob, s)
        except WorldError as e:
            out.append(SimStep(i, s, False, (), (), (), None, (str(e),)))
            continue
        pre = tuple((l.english(), state.holds(l)) for l in sorted(g.preconditions))
        nxt = g.apply(state)
        before_bad = set(physical_problems(state))
        out.append(
            SimStep(
                i,
                s,
                all(ok for _, ok in pre),
                pre,
                tuple(Literal(a).english() for a in sorted(nxt.atoms - state.atoms)),
                tuple(Literal(a).english() for a in sorted(state.atoms - nxt.atoms)),
                nxt,
                tuple(p for p in physical_problems(nxt) if p not in before_bad),
            )
        )
        state = nxt
    goals = tuple((g.english(), state.holds(g)) for g in sorted(problem.goals))
    return Simulation(tuple(out), goals, state)


@dataclass(frozen=True)
class EffectCheck:
    """Expected vs perceived after a step. ``ok`` when every expected literal is perceived."""

    ok: bool
    missing: tuple[Literal, ...] = ()  # expected to hold, perceived false
    unexpected: tuple[Literal, ...] = ()  # perceived, not expected
    text: str = ""


def check_effects(
    expected: State,
    perceived: State,
    relevant: frozenset[Literal] | None = None,
    ignore: tuple[str, ...] = ("stackable", "flat", "thin"),
) -> EffectCheck:
    """Compare the state a plan step should produce with the re-detected one.

    ``relevant``: only these literals must match (e.g. the step's effects); default: every
    perceivable atom of both states. Static properties (``ignore``) are not perceived."""
    exp = {a for a in expected.atoms if a.predicate not in ignore}
    got = {a for a in perceived.atoms if a.predicate not in ignore}
    if relevant is not None:
        missing = tuple(sorted(l for l in relevant if not perceived.holds(l) and l.atom.predicate not in ignore))
        unexpected: tuple[Literal, ...] = ()
    else:
        missing = tuple(sorted(Literal(a) for a in exp - got))
        unexpected = tuple(sorted(Literal(a) for a in got - exp))
    parts = [f"expected '{l.english()}' but it is not so" for l in missing]
    parts += [f"'{l.english()}' was not expected" for l in unexpected]
    return EffectCheck(
        not missing and not unexpected, missing, unexpected, "; ".join(parts) if parts else "the world matches the plan"
    )
