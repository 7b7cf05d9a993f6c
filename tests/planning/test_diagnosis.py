"""Diagnosis in plain language, fixes as data, plan simulation and the effect check."""

from __future__ import annotations

from paper_tasks import MOVE, POS4, L, move, paper_tasks, scene, unsolvable_house

from iropro_baxter.core.domain import Domain, Problem
from iropro_baxter.core.pddl.plans import PlanStep
from iropro_baxter.core.planning import Outcome, Planner, check_effects, diagnose, simulate


def test_unsolvable_house_names_stackable(planner: Planner) -> None:
    d, p = unsolvable_house()
    r = planner.plan(d, p)
    assert r.outcome is Outcome.UNSOLVABLE
    text = r.diagnosis.english()
    assert "cube1 is on roof1" in text and "stackable" in text
    kinds = {f.kind for x in r.diagnosis.findings for f in x.fixes}
    assert {"add_fact", "remove_precondition"} <= kinds


def test_type_mismatch_suggests_wider_type() -> None:
    d = Domain("narrow", actions=(move(obj="base"),))
    p = Problem("p", scene(POS4, {"pA": [("c1", "cube")]}), frozenset({L("on", "c1", "pB")}))
    diag = diagnose(d, p)
    f = next(x for x in diag.findings if x.code == "type_mismatch")
    assert "?obj" in f.text and "BASE" in f.text and "CUBE" in f.text
    assert f.fixes[0].kind == "change_parameter_type" and f.fixes[0].new_type == "object"
    assert "change ?obj of move from BASE to OBJECT" in f.fixes[0].text
    assert "object_not_admitted" in diag.codes()


def test_no_achiever_and_impossible_goal() -> None:
    p = Problem("p", scene(POS4, {"pA": [("c1", "cube")]}), frozenset({L("flat", "c1")}))
    diag = diagnose(MOVE, p)
    assert "static_false" in diag.codes() or "no_achiever" in diag.codes()
    q = Problem(
        "q",
        scene(POS4, {"pA": [("c1", "cube")], "pB": [("c2", "cube")]}),
        frozenset({L("on", "c1", "pC"), L("on", "c2", "pC")}),
    )
    assert "goal_impossible" in diagnose(MOVE, q).codes()


def test_unusable_action_named() -> None:
    never = move(name="slide")
    never = type(never)(
        never.name, never.parameters, never.preconditions | {L("thin", "?obj")}, never.add_effects, never.del_effects
    )
    p = Problem("p", scene(POS4, {"pA": [("c1", "cube")]}), frozenset({L("on", "c1", "pB")}))
    diag = diagnose(Domain("d", actions=(never,)), p)
    assert any(x.code == "action_unusable" and "obj is thin" in x.text for x in diag.findings)


def test_simulation_step_by_step() -> None:
    d, p, _ = paper_tasks()["swap2"]
    steps = [PlanStep("move", ("obj1", "pA", "pB")), PlanStep("move", ("obj2", "pB", "pC"))]
    sim = simulate(d, p, steps)
    assert not sim.ok and not sim.steps[0].possible
    assert ("pB is clear", False) in sim.steps[0].preconditions
    assert "obj1 is on pB" in sim.steps[0].added
    assert any("2 objects are on pB" in x for x in sim.steps[0].problems)
    assert "Step 1: (move obj1 pA pB)  (NOT POSSIBLE)" in sim.english()
    good = simulate(
        d,
        p,
        [
            PlanStep("move", ("obj1", "pA", "pC")),
            PlanStep("move", ("obj2", "pB", "pA")),
            PlanStep("move", ("obj1", "pC", "pB")),
        ],
    )
    assert good.ok and all(ok for _, ok in good.goals)


def test_check_effects() -> None:
    d, p, _ = paper_tasks()["swap2"]
    g = d.action("move").ground({"obj": "obj1", "from": "pA", "to": "pC"})
    expected = g.apply(p.init)
    assert check_effects(expected, expected).ok
    moved_by_hand = p.init  # nothing happened
    c = check_effects(expected, moved_by_hand)
    assert not c.ok and L("on", "obj1", "pC") in c.missing and "obj1 is on pC" in c.text
    c2 = check_effects(expected, moved_by_hand, relevant=frozenset({L("on", "obj1", "pC")}))
    assert c2.missing == (L("on", "obj1", "pC"),) and c2.unexpected == ()
