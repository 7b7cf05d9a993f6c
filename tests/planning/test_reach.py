"""Reach-aware planning with a fake reach function: what is checked, what the task gets, what the
plan and the diagnosis say (core/planning/reach.py, reach_task.py, diagnosis.py)."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Callable, Optional

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from reachkit import bound, domain, move_program, move_schema, problem, scene  # noqa: E402

from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program  # noqa: E402
from iropro_baxter.core.geometry import top_down  # noqa: E402
from iropro_baxter.core.pddl.writer import to_pddl  # noqa: E402
from iropro_baxter.core.planning import FindingCode, FixKind, Outcome, diagnose, validate_plan  # noqa: E402
from iropro_baxter.core.planning.reach import ReachChecker, is_reach  # noqa: E402
from iropro_baxter.core.planning.reach_task import (  # noqa: E402
    ReachAwarePlanner,
    RememberingWorld,
    plan_reachable,
    predicate_name,
    with_reach,
)
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS  # noqa: E402

SUCTION = move_schema("move-suction", "base")
PROGRAM = move_program("right", 0.0, 0.01)
PROGRAMS = {"move-suction": PROGRAM}
DOMAIN = domain(SUCTION)
POS_C = "posC is out of reach of the right arm: move-suction cannot put anything there"


def unreachable_near(*names: str, calls: Optional[list] = None) -> Callable:  # type: ignore[type-arg]
    """A fake IK: no solution within 4 cm (in x, y) of the named default positions."""
    bad = [DEFAULT_POSITIONS[n] for n in names]

    def reach(arm, pose, seed):  # type: ignore[no-untyped-def]
        if calls is not None:
            calls.append((arm, pose[0]))
        x, y, _ = pose[0]
        return None if any(math.hypot(x - bx, y - by) < 0.04 for bx, by in bad) else {f"{arm}_s0": 0.0}

    return reach


def facts_of(checker: ReachChecker, p, programs=PROGRAMS, dom=DOMAIN):  # type: ignore[no-untyped-def]
    return {(f.action, f.parameter): f for f in checker.facts(dom, p.state, programs, p.landmarks)}


# ------------------------------------------------------------------ the check


def test_facts_rule_out_the_position_the_arm_cannot_reach_for_every_parameter_it_matters_to() -> None:
    p = scene({"base1": ("base", "posM"), "base2": ("base", "posB")})
    facts = facts_of(ReachChecker(unreachable_near("posC")), p)
    to = facts[("move-suction", "to")]
    assert [n for n, _ in to.unreachable] == ["posC"] and to.arm == "right" and to.role == "put"
    assert set(to.reachable) == {"posA", "posB", "posM"}
    assert "keyframe 4: no IK solution at (0.656, 0.250," in to.unreachable[0][1]
    assert set(facts) == {("move-suction", "to")}  # both BASEs are in reach where they are
    # with an action of the other arm, a BASE may be put on posC by it: taking one from there is checked
    both = {**PROGRAMS, "move-claw": move_program("left", 0.0, 0.01)}
    dom2 = domain(SUCTION, move_schema("move-claw", "base"))
    facts = facts_of(ReachChecker(unreachable_near("posC")), p, both, dom2)
    frm = facts[("move-suction", "from")]
    assert [n for n, _ in frm.unreachable] == ["posC"] and frm.role == "take" and frm.arm == "right"
    assert "picking it up from there" in frm.unreachable[0][1]


def test_an_object_out_of_reach_where_it_is_now_is_ruled_out_for_picking() -> None:
    p = scene({"base1": ("base", "posC"), "base2": ("base", "posB")})
    obj = facts_of(ReachChecker(unreachable_near("posC")), p)[("move-suction", "obj")]
    assert [n for n, _ in obj.unreachable] == ["base1"] and obj.reachable == ("base2",) and obj.role == "pick"


def test_with_two_arms_an_object_out_of_reach_where_it_is_stays_usable_if_it_can_be_brought_in_reach() -> None:
    # study task 8: the suction first brings a CUBE from posA (out of the claw's reach) onto a BASE,
    # then the claw puts a ROOF on it; ruling the CUBE out where it stands made the task unsolvable
    p = scene({"base1": ("base", "posC"), "base2": ("base", "posB")})
    both = {**PROGRAMS, "move-claw": move_program("left", 0.0, 0.01)}
    dom2 = domain(SUCTION, move_schema("move-claw", "base"))
    facts = facts_of(ReachChecker(unreachable_near("posC")), p, both, dom2)
    assert ("move-suction", "obj") not in facts  # base1 may be brought off posC by the claw
    everywhere = facts_of(ReachChecker(unreachable_near("posA", "posB", "posC", "posM")), p, both, dom2)
    assert {n for n, _ in everywhere[("move-suction", "obj")].unreachable} == {"base1", "base2"}


def test_the_approach_point_counts_and_a_collision_with_the_landmark_itself_does_not() -> None:
    p = scene({"base1": ("base", "posM")})

    def low_only(arm, pose, seed):  # type: ignore[no-untyped-def]
        return None if pose[0][2] > -0.16 else {"j": pose[0][2]}  # 1 cm or more above the place: no solution

    to = facts_of(ReachChecker(low_only), p)[("move-suction", "to")]
    assert {n for n, _ in to.unreachable} == {"posA", "posB", "posC", "posM"}
    assert "no IK solution for the approach point" in to.unreachable[0][1]

    hits = {"posB": "table", "posA": "posA"}  # posA: the place's own landmark, which the release touches

    def collides(arm, joints):  # type: ignore[no-untyped-def]
        return next((h for n, h in hits.items() if abs(joints["y"] - DEFAULT_POSITIONS[n][1]) < 0.01), None)

    def ik(arm, pose, seed):  # type: ignore[no-untyped-def]
        return {"y": pose[0][1]}

    to = facts_of(ReachChecker(ik, collides=collides), p)[("move-suction", "to")]
    assert [n for n, _ in to.unreachable] == ["posB"] and "the arm would hit table" in to.unreachable[0][1]


def test_answers_are_cached_per_landmark_pose_and_program() -> None:
    calls: list = []  # type: ignore[type-arg]
    checker = ReachChecker(unreachable_near("posC", calls=calls))
    p = scene({"base1": ("base", "posM"), "base2": ("base", "posB")})
    first = facts_of(checker, p)
    n = len(calls)
    assert n > 0 and facts_of(checker, p) == first and len(calls) == n  # the same scene: no IK at all
    moved = scene({"base1": ("base", "posA"), "base2": ("base", "posB")})  # base1 moved: only it again
    facts_of(checker, moved)
    assert 0 < len(calls) - n <= 6 and all(abs(y - DEFAULT_POSITIONS["posA"][1]) < 0.01 for _, (_, y, _) in calls[n:])
    retaught = {"move-suction": move_program("right", 0.0, 0.02)}
    m = len(calls)
    facts_of(checker, p, retaught)
    assert len(calls) > m  # another program: checked again


def test_every_held_height_is_checked_for_a_place_pose() -> None:
    # the place pose adds the bound object's height: posB is in reach for a 4 cm BASE, not a 5 cm CUBE
    p = scene({"base1": ("base", "posM"), "cube1": ("cube", "posA")})

    def ik(arm, pose, seed):  # type: ignore[no-untyped-def]
        x, y, z = pose[0]
        near_b = math.hypot(x - DEFAULT_POSITIONS["posB"][0], y - DEFAULT_POSITIONS["posB"][1]) < 0.04
        return None if near_b and -0.18 < z < -0.16 else {"j": z}

    program = move_program("right", 0.0, 0.01)
    facts = facts_of(ReachChecker(ik), p, {"move-any": program}, domain(move_schema("move-any", "object")))
    to = facts[("move-any", "to")]
    assert [n for n, _ in to.unreachable] == ["posB"]  # the CUBE's release at -0.1625 +/- : not with it


# ------------------------------------------------------------------ the generated task


def test_the_static_fact_is_in_the_generated_task_only_and_names_are_pddl_safe() -> None:
    p = scene({"base1": ("base", "posM"), "base2": ("base", "posB")})
    prob = problem(p, ["on base1 posA"])
    facts = ReachChecker(unreachable_near("posC")).facts(DOMAIN, p.state, PROGRAMS, p.landmarks)
    d2, p2 = with_reach(DOMAIN, prob, facts)
    assert DOMAIN.actions[0] == SUCTION and "reachable-move-suction-to" not in DOMAIN.predicates  # untouched
    sig = d2.predicates["reachable-move-suction-to"]
    assert is_reach(sig) and sig.unreachable == ("posC",) and sig.arg_types == ("position",)
    assert any(lit.atom.predicate == "reachable-move-suction-to" for lit in d2.actions[0].preconditions)
    reach_atoms = {a.args[0] for a in p2.init.atoms if a.predicate == "reachable-move-suction-to"}
    assert reach_atoms == {"posA", "posB", "posM"}
    text = to_pddl(d2, p2)
    assert (
        "(reachable-move-suction-to ?to)" in text.domain_text
        and "(reachable-move-suction-to posa)" in text.problem_text
    )
    assert with_reach(DOMAIN, prob, []) == (DOMAIN, prob)  # nothing ruled out: the same task
    assert predicate_name("a" * 40, "param", set()) == "reachable-1"  # 58 characters: too long for a name
    assert predicate_name("m", "to", {"reachable-m-to", "reachable-1"}) == "reachable-2"


# ------------------------------------------------------------------ planning (Fast Downward)


def test_an_unreachable_binding_is_never_in_the_plan(planner) -> None:  # type: ignore[no-untyped-def]
    p = scene({"base1": ("base", "posM"), "base2": ("base", "posB")})
    prob = problem(p, ["on base1 posB", "on base2 posM"])  # a swap: one free position as a buffer
    plain = planner.plan(DOMAIN, prob, "optimal", 20.0)
    assert plain.outcome is Outcome.PLAN
    buffer = (bound(plain.steps) & {"posA", "posC"}).pop()  # the planner's own choice
    other = ({"posA", "posC"} - {buffer}).pop()
    facts = ReachChecker(unreachable_near(buffer)).facts(DOMAIN, p.state, PROGRAMS, p.landmarks)
    res = plan_reachable(planner, DOMAIN, prob, facts, "optimal", 20.0)
    assert res.outcome is Outcome.PLAN and buffer not in bound(res.steps) and other in bound(res.steps)
    assert len(res.steps) == 3 and validate_plan(DOMAIN, prob, list(res.steps)).ok
    assert res.check is not None and res.check.ok  # the check shown is on the task as taught
    assert not any(a.predicate.startswith("reachable") for s in res.check.states for a in s.atoms)


def test_a_goal_only_reachable_through_an_unreachable_position_is_diagnosed_in_plain_words(planner) -> None:  # type: ignore[no-untyped-def]
    p = scene({"base1": ("base", "posM"), "base2": ("base", "posB")})
    facts = ReachChecker(unreachable_near("posC")).facts(DOMAIN, p.state, PROGRAMS, p.landmarks)
    res = plan_reachable(planner, DOMAIN, problem(p, ["on base1 posC"]), facts, "ff", 20.0)
    assert res.outcome is Outcome.UNSOLVABLE and res.diagnosis is not None
    f = next(f for f in res.diagnosis.findings if f.code is FindingCode.OUT_OF_REACH)
    assert f.text == POS_C
    assert [x.kind for x in f.fixes] == [FixKind.TEACH_ACTION] and "left arm" in f.fixes[0].text
    assert not any(
        "reachable" in f.text or any("reachable" in x.text for x in f.fixes) for f in res.diagnosis.findings
    )  # the user never sees the generated fact


def test_a_swap_whose_only_free_buffer_is_out_of_reach_says_which_position(planner) -> None:  # type: ignore[no-untyped-def]
    # the ROOF on posA cannot be moved by a BASE action: posC is the only free place, out of reach
    p = scene({"base1": ("base", "posM"), "base2": ("base", "posB"), "roof1": ("roof", "posA")})
    prob = problem(p, ["on base1 posB", "on base2 posM"])
    assert planner.plan(DOMAIN, prob, "ff", 20.0).outcome is Outcome.PLAN  # through posC, which fails on the robot
    facts = ReachChecker(unreachable_near("posC")).facts(DOMAIN, p.state, PROGRAMS, p.landmarks)
    res = plan_reachable(planner, DOMAIN, prob, facts, "ff", 20.0)
    assert res.outcome is Outcome.UNSOLVABLE and POS_C in res.diagnosis.english()


def test_an_object_out_of_reach_and_an_action_with_nothing_in_reach_are_worded_too() -> None:
    p = scene({"base1": ("base", "posC"), "base2": ("base", "posB")})
    facts = ReachChecker(unreachable_near("posC")).facts(DOMAIN, p.state, PROGRAMS, p.landmarks)
    d2, p2 = with_reach(DOMAIN, problem(p, ["on base1 posA"]), facts)
    text = diagnose(d2, p2).english()
    assert "base1 is out of reach of the right arm where it is now: move-suction cannot pick it up" in text
    nothing = ReachChecker(lambda arm, pose, seed: None).facts(DOMAIN, p.state, PROGRAMS, p.landmarks)
    d3, p3 = with_reach(DOMAIN, problem(p, ["on base2 posA"]), nothing)
    diag = diagnose(d3, p3)
    assert all(f.code is not FindingCode.ACTION_UNUSABLE for f in diag.findings)
    assert "move-suction can use no BASE as ?obj: every one is out of reach of the right arm" in diag.english()
    assert (
        "posB, posC and posM are out of reach of the right arm: move-suction cannot put anything there"
        in diag.english()
    )  # the rest, once
    assert sum(len(f.fixes) for f in diag.findings if f.code is FindingCode.OUT_OF_REACH) <= 3


# ------------------------------------------------------------------ the planner wrapper


class _Recorder:
    def __init__(self, planner) -> None:  # type: ignore[no-untyped-def]
        self.inner, self.tasks, self.cancelled = planner, [], 0

    def plan(self, domain, problem, mode="auto", timeout=10.0):  # type: ignore[no-untyped-def]
        self.tasks.append((domain, problem))
        return self.inner.plan(domain, problem, mode, timeout)

    def cancel(self) -> None:
        self.cancelled += 1

    def close(self) -> None:
        pass


def test_the_wrapper_plans_at_the_latest_detection_and_without_one_as_before(planner) -> None:  # type: ignore[no-untyped-def]
    p = scene({"base1": ("base", "posM"), "base2": ("base", "posB")})
    world = RememberingWorld(type("W", (), {"detect": staticmethod(lambda: p)})())
    rec = _Recorder(planner)
    wrapped = ReachAwarePlanner(rec, ReachChecker(unreachable_near("posC")), lambda d: PROGRAMS, world.landmarks)
    prob = problem(p, ["on base1 posA"])
    assert wrapped.plan(DOMAIN, prob, "ff", 20.0).ok and rec.tasks[-1][0] is DOMAIN  # nothing perceived yet
    assert world.detect() is p and world.last is p
    assert wrapped.plan(DOMAIN, prob, "ff", 20.0).ok and "reachable-move-suction-to" in rec.tasks[-1][0].predicates
    wrapped.cancel()
    assert rec.cancelled == 1 and wrapped.inner is planner  # other attributes: the wrapped planner's

    def broken(arm, pose, seed):  # type: ignore[no-untyped-def]
        raise TimeoutError("IK service did not answer")

    failing = ReachAwarePlanner(rec, ReachChecker(broken), lambda d: PROGRAMS, world.landmarks)
    res = failing.plan(DOMAIN, prob, "ff", 20.0)
    assert res.ok and "reach not checked: IK service did not answer" in res.message


def test_a_program_without_pose_keyframes_or_with_unknown_landmarks_rules_nothing_out() -> None:
    p = scene({"base1": ("base", "posM")})
    grippers = {"move-suction": Program("right", (GripperStep(False), GripperStep(True)))}
    assert ReachChecker(lambda a, q, s: None).facts(DOMAIN, p.state, grippers, p.landmarks) == []
    base_only = {"move-suction": Program("right", (PoseKeyframe("base", ((0.6, 0.0, 0.0), top_down())),))}
    assert ReachChecker(lambda a, q, s: None).facts(DOMAIN, p.state, base_only, p.landmarks) == []
    assert ReachChecker(lambda a, q, s: None).facts(DOMAIN, p.state, PROGRAMS, {}) == []  # nothing perceived


@pytest.mark.parametrize("name", ["posA", "posM"])
def test_plan_validation_accepts_the_generated_task(name: str) -> None:
    p = scene({"base1": ("base", "posB")})
    prob = problem(p, [f"on base1 {name}"])
    facts = ReachChecker(unreachable_near("posC")).facts(DOMAIN, p.state, PROGRAMS, p.landmarks)
    d2, p2 = with_reach(DOMAIN, prob, facts)
    from iropro_baxter.core.pddl.plans import PlanStep

    assert validate_plan(d2, p2, [PlanStep("move-suction", ("base1", "posB", name))]).ok
    _, to_c = with_reach(DOMAIN, problem(p, ["on base1 posC"]), facts)
    bad = validate_plan(d2, to_c, [PlanStep("move-suction", ("base1", "posB", "posC"))])
    assert not bad.ok and "not possible" in bad.problems[0]  # a plan through posC is refused
