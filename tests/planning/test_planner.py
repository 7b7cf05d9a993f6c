"""Planning outcomes on the paper's tasks and the Hanoi family, validation of every plan."""

from __future__ import annotations

import json
import time

import pytest
from paper_tasks import POS4, L, hanoi, move, paper_tasks, scene, towers

from iropro_baxter.core.domain import Domain, Problem
from iropro_baxter.core.pddl.plans import PlanStep
from iropro_baxter.core.planning import FixKind, Outcome, Planner, validate_plan
from iropro_baxter.core.planning.backends import phases_for

TASKS = paper_tasks()


@pytest.mark.parametrize("name", sorted(TASKS))
def test_paper_tasks_optimal_by_default(planner: Planner, name: str) -> None:
    d, p, opt = TASKS[name]
    r = planner.plan(d, p)  # auto
    assert r.outcome is Outcome.PLAN, r.message
    assert len(r.steps) == opt and r.check is not None and r.check.ok
    ff = planner.plan(d, p, "ff")
    assert ff.outcome is Outcome.PLAN and len(ff.steps) >= opt and ff.check.ok


def test_swap_is_three_moves(planner: Planner) -> None:
    d, p, _ = TASKS["swap2"]
    steps = [str(s) for s in planner.plan(d, p, "optimal").steps]
    assert steps in (
        ["(move obj1 pA pC)", "(move obj2 pB pA)", "(move obj1 pC pB)"],
        ["(move obj2 pB pC)", "(move obj1 pA pB)", "(move obj2 pC pA)"],
    )


@pytest.mark.parametrize("n", [3, 4, 5, 6])
def test_hanoi(planner: Planner, n: int) -> None:
    d, p = hanoi(n)
    assert len(planner.plan(d, p, "optimal").steps) == 2**n - 1
    r = planner.plan(d, p, "ff")
    assert r.outcome is Outcome.PLAN and r.check.ok and len(r.steps) >= 2**n - 1


def test_goal_already_true(planner: Planner) -> None:
    d, p, _ = TASKS["trivial1"]
    r = planner.plan(d, Problem("done", p.init, frozenset({L("on", "c1", "pA")})))
    assert r.outcome is Outcome.GOAL_TRUE and r.steps == [] and r.ok


def test_goal_true_reported_by_planner_text(planner: Planner) -> None:
    d, p, _ = TASKS["trivial1"]
    from iropro_baxter.core.pddl import to_pddl

    t = to_pddl(d, Problem("done", p.init, frozenset({L("on", "c1", "pA")})))
    assert planner.plan_text(t.domain_text, t.problem_text).outcome is Outcome.GOAL_TRUE


def test_unsolvable_and_contradictory(planner: Planner) -> None:
    d, p, _ = TASKS["trivial1"]
    r = planner.plan(Domain("nomove", actions=(move(obj="base"),)), p)
    assert r.outcome is Outcome.UNSOLVABLE and r.diagnosis is not None
    r = planner.plan(d, Problem("c", p.init, frozenset({L("on", "c1", "pB"), L("on", "c1", "pB", positive=False)})))
    assert r.outcome is Outcome.UNSOLVABLE and "goal_contradiction" in r.diagnosis.codes()


def test_timeout_is_honoured(planner: Planner) -> None:
    d, p = towers(14)
    t0 = time.monotonic()
    r = planner.plan(d, p, "optimal", timeout=0.5)
    assert r.outcome is Outcome.TIMEOUT
    assert time.monotonic() - t0 < 3.0
    assert planner.plan(*TASKS["swap2"][:2]).outcome is Outcome.PLAN  # worker still usable


def test_pddl_error_carries_planner_message(planner: Planner) -> None:
    r = planner.plan_text(
        "(define (domain d) (:predicates (p)) (:action a :parameters () :precondition (q) :effect (p)))",
        "(define (problem x) (:domain d) (:init) (:goal (p)))",
    )
    assert r.outcome is Outcome.PDDL_ERROR
    assert "planner:" in r.message and "q" in r.message


def test_validation_catches_bad_plans() -> None:
    d, p, _ = TASKS["swap2"]
    bad = validate_plan(d, p, [PlanStep("move", ("obj1", "pA", "pB"))])  # pB is occupied
    assert not bad.ok and bad.failed_step == 0 and "pB is clear" in bad.problems[0]
    short = validate_plan(d, p, [PlanStep("move", ("obj1", "pA", "pC"))])
    assert not short.ok and "not reached" in short.problems[0]
    selfmove = validate_plan(d, p, [PlanStep("move", ("obj1", "pA", "obj1"))])
    assert not selfmove.ok and "different" in selfmove.problems[0]


def test_physical_check_flags_missing_clear(planner: Planner) -> None:
    """A taught move without (clear ?to) lets the planner stack two cubes on one position."""
    d = Domain("sloppy", actions=(move(clear_to=False),))
    init = scene(POS4[:2], {"pA": [("c1", "cube")], "pB": [("c2", "cube")]})
    r = planner.plan(d, Problem("two", init, frozenset({L("on", "c1", "pB")})))
    assert r.outcome is Outcome.INVALID_PLAN
    fixes = [f for x in r.diagnosis.findings for f in x.fixes]
    assert any(
        f.kind is FixKind.ADD_PRECONDITION and f.literal == L("clear", "?to") and f.action == "move" for f in fixes
    )
    assert '"literal": "(clear ?to)"' in json.dumps(r.diagnosis.to_dict())  # diagnosis_json keeps the PDDL text


def test_an_action_taught_off_position_used_on_a_position_names_the_second_demonstration(planner) -> None:
    """Taught on an object that stood on nothing, an action has no ``on ?obj ?from``: applied to
    an object on a position it leaves that fact, the object is "on 2 things at once" and the plan
    is refused. The diagnosis says what to teach (an outside tester's house from ``xy:``)."""
    from iropro_baxter.core.actions.schema import ActionSchema, Parameter
    from iropro_baxter.core.world import Atom

    put = ActionSchema(
        "put",
        (Parameter("obj", "object"), Parameter("to", "element")),
        frozenset({L("clear", "?obj"), L("clear", "?to")}),
        frozenset({Atom("on", ("?obj", "?to"))}),
        frozenset({Atom("clear", ("?to",))}),
    )
    d = Domain("loose", actions=(put,))
    init = scene(POS4[:2], {"pA": [("c1", "cube")], "pB": []})
    r = planner.plan(d, Problem("off", init, frozenset({L("on", "c1", "pB")})))
    assert r.outcome is Outcome.INVALID_PLAN
    assert "things at once" in r.message
    fixes = [f for x in r.diagnosis.findings for f in x.fixes]
    assert any(f.kind is FixKind.TEACH_ACTION and f.action == "put" and "stands on a position" in f.text for f in fixes)


def test_modes() -> None:
    assert [p["search"] for p in phases_for("auto")] == ["auto"]  # the worker picks the searches by size
    assert [p["search"] for p in phases_for("ff")] == ["ff"]
    with pytest.raises(ValueError):
        phases_for("lama")
