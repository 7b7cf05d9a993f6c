"""Greedy plans lose their detours (issue 18: robot time is plan length), never their validity."""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st
from paper_tasks import MOVE, POS4, A, L, paper_tasks, scene

from iropro_baxter.core.actions.schema import ActionSchema, Parameter
from iropro_baxter.core.domain import Domain, Problem
from iropro_baxter.core.pddl.plans import PlanStep
from iropro_baxter.core.planning import Planner
from iropro_baxter.core.planning.shorten import shorten
from iropro_baxter.core.planning.validate import ground_step, validate_plan


def _steps(*texts: str) -> list[PlanStep]:
    return [PlanStep(t.split()[0], tuple(t.split()[1:])) for t in texts]


def _cubes(*names: str) -> list[tuple[str, str]]:
    return [(n, "cube") for n in names]


def test_an_object_moved_on_twice_is_moved_once() -> None:
    p = Problem("detour", scene(POS4, {"pA": _cubes("c1")}), frozenset({L("on", "c1", "pC")}))
    out = shorten(MOVE, p, _steps("move c1 pA pB", "move c1 pB pC"))
    assert out == _steps("move c1 pA pC")


def test_a_move_there_and_back_is_dropped_with_what_it_enabled() -> None:
    p = Problem("back", scene(POS4, {"pA": _cubes("c1"), "pB": _cubes("c2")}), frozenset({L("on", "c2", "pC")}))
    plan = _steps("move c1 pA pD", "move c2 pB pC", "move c1 pD pA")
    assert validate_plan(MOVE, p, plan).ok
    assert shorten(MOVE, p, plan) == _steps("move c2 pB pC")


def test_a_merge_the_domain_forbids_is_not_made() -> None:
    """Only neighbouring positions (a static fact, like the reach facts of a plan for the robot)."""
    hop = ActionSchema(
        "hop",
        (Parameter("obj", "object"), Parameter("from", "position"), Parameter("to", "position")),
        frozenset({L("on", "?obj", "?from"), L("clear", "?obj"), L("clear", "?to"), L("next", "?from", "?to")}),
        frozenset({A("on", "?obj", "?to"), A("clear", "?from")}),
        frozenset({A("on", "?obj", "?from"), A("clear", "?to")}),
    )
    d = Domain("hops", actions=(hop,))
    near = {A("next", "pA", "pB"), A("next", "pB", "pC")}
    p = Problem("hops", scene(POS4, {"pA": _cubes("c1")}, near), frozenset({L("on", "c1", "pC")}))
    plan = _steps("hop c1 pA pB", "hop c1 pB pC")
    assert shorten(d, p, plan) == plan


def test_an_invalid_plan_comes_back_unchanged() -> None:
    p = Problem("bad", scene(POS4, {"pA": _cubes("c1")}), frozenset({L("on", "c1", "pC")}))
    plan = _steps("move c1 pB pC")
    assert shorten(MOVE, p, plan) == plan


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10**6), walk=st.integers(1, 14), n=st.integers(2, 6))
def test_a_random_walk_shortened_still_reaches_its_goal(seed: int, walk: int, n: int) -> None:
    """Any valid plan (here: random moves) comes out valid, no longer, and reaching the goal
    (a random part of where the walk ended)."""
    rng = random.Random(seed)
    names = [f"c{i}" for i in range(1, n + 1)]
    stacks: dict[str, list[tuple[str, str]]] = {}
    for c in names:
        stacks.setdefault(rng.choice(POS4), []).append((c, "cube"))
    init = scene(POS4, stacks)
    state, plan = init, []
    objs = names + POS4
    for _ in range(walk):
        moves = [
            PlanStep("move", (o, f, t))
            for o in names
            for f in objs
            for t in objs
            if len({o, f, t}) == 3 and state.holds(L("on", o, f)) and state.holds(L("clear", o))
            if state.holds(L("clear", t))
        ]
        step = rng.choice(moves)
        state = ground_step(MOVE, Problem("w", init, frozenset()), step).apply(state)
        plan.append(step)
    ons = sorted((a for a in state.atoms if a.predicate == "on"), key=str)
    goal = frozenset(L(*((a.predicate,) + a.args)) for a in rng.sample(ons, rng.randint(1, len(ons))))
    p = Problem("walk", init, goal)
    out = shorten(MOVE, p, plan)
    assert len(out) <= len(plan)
    assert validate_plan(MOVE, p, out).ok


def test_the_planner_takes_ff_detours_out_and_leaves_optimal_plans_alone(planner: Planner) -> None:
    d, p, _ = paper_tasks()["rebuild3"]
    ff = planner.plan(d, p, "ff")
    assert ff.found_steps == 7 and len(ff.steps) == 6 and ff.check is not None and ff.check.ok
    assert "7 steps with the detours taken out" in ff.message
    opt = planner.plan(d, p, "optimal")
    assert len(opt.steps) == opt.found_steps == 5
