"""Reach-aware planning, the symbolic half: static reach facts in the generated planning task.

Why a static fact: a binding the arm cannot execute (see :mod:`.reach`) must never appear in a
plan, and the planner must still find the plans that use only reachable bindings (a swap through
the one free position the arm reaches). A precondition ``(reachable-move-suction-to ?to)``, true
in the initial state for the reachable bindings only and changed by no action, does exactly
that; Fast Downward's translator compiles such static facts away, so the search is not slower.
Only the task sent to the planner has them: the domain in the library (the action as the user
taught it) is unchanged, the plan's steps are the same words, and its check
(:attr:`PlanResult.check`) is redone on the task without them, so nothing the user is shown has a
trace of it. The diagnosis recognises the facts by their :class:`ReachPredicate` signature and
says in plain words which position is out of reach of which arm.

Facts are added only for parameters with at least one unreachable candidate: when everything is
in reach the task is exactly the one without reach checking.
"""

from __future__ import annotations

import logging
from dataclasses import replace
from typing import Any, Callable, Mapping, Optional, Protocol, Sequence

from ..actions.program import Program
from ..domain import Domain, Problem
from ..names import is_valid_name
from ..world import Atom, Landmark, Literal, Perceived, PredicateSig
from .planner import PlanResult
from .reach import ReachChecker, ReachFacts, ReachPredicate
from .validate import validate_plan

log = logging.getLogger(__name__)


def predicate_name(action: str, parameter: str, taken: set[str]) -> str:
    """``reachable-<action>-<parameter>`` (lower case), or ``reachable-<n>`` when that is too long
    for a name (:mod:`iropro_baxter.core.names`) or already a predicate (``taken``, lower case)."""
    name = f"reachable-{action}-{parameter}".lower()
    k = 0
    while not is_valid_name(name) or name in taken:
        k += 1
        name = f"reachable-{k}"
    return name


def with_reach(domain: Domain, problem: Problem, facts: Sequence[ReachFacts]) -> tuple[Domain, Problem]:
    """``domain`` and ``problem`` with one static reach fact per restricted action parameter: a
    predicate, a precondition of the action and the initial atoms of the reachable bindings."""
    if not any(f.unreachable for f in facts):
        return domain, problem
    taken = {p.lower() for p in domain.predicates}
    predicates: dict[str, PredicateSig] = dict(domain.predicates)
    extra: dict[str, set[Literal]] = {}
    atoms = set(problem.init.atoms)
    for f in facts:
        if not f.unreachable:
            continue
        name = predicate_name(f.action, f.parameter, taken)
        taken.add(name)
        predicates[name] = ReachPredicate(
            name, (f.type,), f.action, f.parameter, f.arm, f.role, tuple(n for n, _ in f.unreachable)
        )
        extra.setdefault(f.action.lower(), set()).add(Literal(Atom(name, ("?" + f.parameter,))))
        atoms |= {Atom(name, (o,)) for o in f.reachable}
    actions = tuple(
        replace(a, preconditions=a.preconditions | frozenset(extra.get(a.name.lower(), ()))) for a in domain.actions
    )
    return (
        replace(domain, predicates=predicates, actions=actions),
        Problem(problem.name, problem.init.with_atoms(atoms), problem.goals),
    )


class _Planner(Protocol):
    def plan(self, domain: Domain, problem: Problem, mode: str = "auto", timeout: float = 10.0) -> PlanResult: ...

    def cancel(self) -> None: ...

    def close(self) -> None: ...


def plan_reachable(
    planner: _Planner,
    domain: Domain,
    problem: Problem,
    facts: Sequence[ReachFacts],
    mode: str = "auto",
    timeout: float = 10.0,
) -> PlanResult:
    """Plan ``problem`` with the reach ``facts`` in the task; a plan's check is redone on the
    task without them (the same steps are valid there: it has fewer preconditions)."""
    rdomain, rproblem = with_reach(domain, problem, facts)
    res = planner.plan(rdomain, rproblem, mode, timeout)
    if rdomain is not domain and res.ok and res.check is not None:
        res.check = validate_plan(domain, problem, list(res.steps))
    return res


class RememberingWorld:
    """A world source that keeps its latest detection: the landmarks reach checks are made at."""

    def __init__(self, world: object) -> None:
        self.world = world
        self.last: Optional[Perceived] = None

    def detect(self) -> Perceived:
        p: Perceived = self.world.detect()  # type: ignore[attr-defined]
        self.last = p
        return p

    def landmarks(self) -> Optional[Mapping[str, Landmark]]:
        return None if self.last is None else self.last.landmarks

    def will_move(self, arm: str) -> bool:
        """The wrapped world's ``will_move`` (see :class:`~iropro_baxter.core.ports.WorldSource`);
        False when it has none."""
        inner = getattr(self.world, "will_move", None)
        return bool(inner(arm)) if inner is not None else False


class ReachAwarePlanner:
    """A task planner (the same ``plan``/``cancel``/``close``) that plans with reach facts.

    ``programs(domain)`` gives the taught programs of a domain's actions (action name → program),
    ``landmarks()`` the latest perceived landmarks (None: nothing perceived yet, plan without
    reach facts). When the check itself fails (the IK service is gone), the plan is made without
    reach facts and its message says so: execution still refuses an unreachable step before the
    arm moves. Other attributes are the wrapped planner's.
    """

    def __init__(
        self,
        planner: _Planner,
        checker: ReachChecker,
        programs: Callable[[Domain], Mapping[str, Program]],
        landmarks: Callable[[], Optional[Mapping[str, Landmark]]],
    ) -> None:
        self.planner, self.checker, self.programs, self.landmarks = planner, checker, programs, landmarks

    def facts(self, domain: Domain, problem: Problem) -> list[ReachFacts]:
        """The reach facts of ``domain``'s actions over ``problem``'s objects (may be empty)."""
        lms = self.landmarks()
        if not lms:
            return []
        return self.checker.facts(domain, problem.init, self.programs(domain), lms)

    def plan(self, domain: Domain, problem: Problem, mode: str = "auto", timeout: float = 10.0) -> PlanResult:
        try:
            facts = self.facts(domain, problem)
        except Exception as e:  # the robot's IK is a remote service: plan as before, and say so
            log.warning("reach check failed, planning without it", exc_info=True)
            res = self.planner.plan(domain, problem, mode, timeout)
            res.message = f"{res.message} (reach not checked: {e})"
            return res
        return plan_reachable(self.planner, domain, problem, facts, mode, timeout)

    def cancel(self) -> None:
        self.planner.cancel()

    def close(self) -> None:
        self.planner.close()

    def __getattr__(self, name: str) -> object:
        if name == "planner":  # not set yet (copying, pickling): no recursion
            raise AttributeError(name)
        return getattr(self.planner, name)


def programs_of(library: object) -> Callable[[Domain], Mapping[str, Program]]:
    """``programs`` for :class:`ReachAwarePlanner` from a library (or a callable giving the
    library to use now: SQLite connections are per thread): a domain's taught programs, none for
    a domain the library does not have (e.g. one read from PDDL text)."""
    from ..library.store import LibraryError

    def programs(domain: Domain) -> Mapping[str, Program]:
        lib: Any = library() if callable(library) else library
        try:
            return {a.name: a.program for a in lib.actions(domain.name)}
        except LibraryError:
            if domain.name not in lib.domains():
                return {}
            raise

    return programs


__all__ = ["predicate_name", "with_reach", "plan_reachable", "RememberingWorld", "ReachAwarePlanner", "programs_of"]
