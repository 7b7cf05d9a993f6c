"""Closed-loop plan execution with fakes: success, missed grasp, hand-moved object, retry, skip, cancel."""

from __future__ import annotations

from exec_fakes import DOMAIN, PROGRAM, FakeWorld, bfs_plan, cancelled, goal, missed_grasp

from iropro_baxter.core.domain import Problem
from iropro_baxter.core.pddl.plans import PlanStep
from iropro_baxter.core.world import Atom
from iropro_baxter.execution.plan_executor import Decision, Failure, PlanExecutor, with_statics

GOAL = goal(("on", "c1", "posB"), ("on", "c2", "posA"))  # swap-like: c1 A→B... c2 C→A


def setup(**kw):  # type: ignore[no-untyped-def]
    world = FakeWorld({"c1": "posA", "c2": "posC"})
    calls: dict[str, list] = {"decide": [], "progress": [], "stop": []}

    def decide(f: Failure) -> Decision:
        calls["decide"].append(f)
        return kw.get("decisions", [Decision.ABORT]).pop(0)

    ex = PlanExecutor(
        DOMAIN,
        {"move": PROGRAM},
        world.detect,
        world.run,
        plan=bfs_plan,
        decide=decide,
        progress=lambda i, n, m: calls["progress"].append((i, n, m)),
        stop_robot=lambda: calls["stop"].append(1),
        confirm=kw.get("confirm"),
    )
    problem = Problem("p", world.detect().state, GOAL)
    return world, ex, problem, calls


PLAN = [PlanStep("move", ("c1", "posA", "posB")), PlanStep("move", ("c2", "posC", "posA"))]


def test_two_steps_closed_loop_reach_the_goal_with_progress() -> None:
    world, ex, problem, calls = setup()
    r = ex.execute(problem, PLAN)
    assert r.success and r.goal_holds and r.done == ["(move c1 posA posB)", "(move c2 posC posA)"]
    assert not r.failures and not calls["decide"]
    # setup, before step 1, after step 1 (also before step 2: nothing moved), after step 2 (the final scene)
    assert world.detections == 1 + 3
    assert (1, 2, "step 1 of 2: (move c1 posA posB)") in calls["progress"]
    assert any(i == 2 and "checking the effects" in m for i, _, m in calls["progress"])
    assert Atom("on", ("c2", "posA")) in r.final.state.atoms


def test_the_detection_a_plan_was_made_from_is_the_first_step_s_detection() -> None:
    world, ex, problem, calls = setup()
    seen = world.detect()  # what a script plans from, executing at once
    r = ex.execute(problem, PLAN, seen)
    assert r.success and r.done == ["(move c1 posA posB)", "(move c2 posC posA)"]
    # setup, the script's detection; after step 1 (also before step 2), after step 2: none before step 1
    assert world.detections == 2 + 2


def test_a_step_whose_arm_needs_the_other_out_of_the_way_detects_afresh() -> None:
    """The world source is told each step's arm; when it answers that it will move the other arm
    out of the way, the step does not reuse the previous step's detection."""
    world, ex, problem, calls = setup()
    told: list[str] = []
    ex.will_move = lambda arm: told.append(arm) or len(told) == 2  # type: ignore[func-returns-value]
    r = ex.execute(problem, PLAN)
    assert r.success and told == [PROGRAM.arm, PROGRAM.arm]
    # setup; step 1: before, after; step 2: before (afresh), after
    assert world.detections == 1 + 4


def test_missed_grasp_pauses_with_a_clear_reason_and_abort_stops() -> None:
    world, ex, problem, calls = setup()
    world.before_run = missed_grasp
    r = ex.execute(problem, PLAN)
    f = calls["decide"][0]
    assert f.step == 1 and f.kind == "execution" and "gripper missed" in f.reason
    assert r.aborted and not r.success and not r.done and len(world.runs) == 1
    assert "gripper missed" in r.message and "c1 is on posB" in r.unmet_goals
    assert "problem: step 1 (move c1 posA posB)" in r.english()


def test_no_effect_is_noticed_and_retry_succeeds() -> None:
    world, ex, problem, calls = setup(decisions=[Decision.RETRY])
    world.no_effect = 1
    r = ex.execute(problem, PLAN)
    f = calls["decide"][0]
    assert f.kind == "effects" and "expected 'c1 is on posB' but it is not so" in f.reason
    assert r.success and len(world.runs) == 3 and r.decisions == [(1, Decision.RETRY)]
    # setup; step 1: before, after (no effect); the pause, so the retry detects afresh: before,
    # after (= before step 2); after step 2 (the final scene)
    assert world.detections == 1 + 5


def test_after_a_pause_the_scene_is_detected_afresh() -> None:
    """The user decides on a failure (maybe after putting an object back by hand): the retry
    binds to a detection made after the decision, not to the one before it."""
    world, ex, problem, calls = setup()
    world.before_run = missed_grasp

    def decide(f: Failure) -> Decision:
        world.before_run = None
        world.support["c1"] = "posC"  # moved by hand while paused; c2 is in the way there, so move it
        world.support["c2"] = "posA"
        return Decision.RETRY

    ex.decide = decide
    r = ex.execute(problem, PLAN[:1])
    # the retry saw c1 on posC (the detection after the failure, before the pause, had it on
    # posA): it cannot start, and it did not run the program on the stale binding
    assert len(world.runs) == 1 and r.aborted, r.english()
    assert [f.kind for f in r.failures] == ["execution", "precondition", "precondition"], r.english()
    assert "c1 is not on posA" in r.failures[1].reason, r.english()


def test_object_moved_by_hand_mid_plan_is_replanned_to_success() -> None:
    world, ex, problem, calls = setup(decisions=[Decision.REPLAN])

    def hand(b: dict[str, str]) -> None:  # after step 1, someone puts c2 on posB... before step 2 starts
        if len(world.runs) == 1:
            world.support["c3"] = "c2"  # a new cube on c2: c2 is no longer clear
            world.types["c3"] = "cube"

    world.before_run = hand
    r = ex.execute(problem, PLAN)
    f = calls["decide"][0]
    assert f.kind == "precondition" and "c2 is not clear" in f.reason
    assert r.replans == 1 and r.success, r.english()
    assert r.done[0] == "(move c1 posA posB)" and len(r.done) == 3 and r.done[1].startswith("(move c3 c2")  # unstack


def test_skip_then_goal_not_reached_is_reported() -> None:
    world, ex, problem, calls = setup(decisions=[Decision.SKIP])
    world.before_run = lambda b: missed_grasp(b) if b["obj"] == "c1" else None
    r = ex.execute(problem, [PLAN[0], PlanStep("move", ("c2", "posC", "posB"))])
    assert r.skipped == ["(move c1 posA posB)"] and r.done == ["(move c2 posC posB)"]
    assert not r.goal_holds and r.unmet_goals == ["c1 is on posB", "c2 is on posA"] and not r.success


def test_retry_is_bounded() -> None:
    world, ex, problem, calls = setup(decisions=[Decision.RETRY] * 5)
    world.before_run = missed_grasp
    r = ex.execute(problem, PLAN)
    assert r.aborted and "failed 3 times" in r.message and len(world.runs) == 3


def test_cancel_stops_the_robot_and_no_further_step_starts() -> None:
    world, ex, problem, calls = setup()

    def user_stops(b: dict[str, str]) -> None:
        ex.cancel()
        cancelled(b)

    world.before_run = user_stops
    r = ex.execute(problem, PLAN)
    assert r.cancelled and not r.success and calls["stop"] == [1] and len(world.runs) == 1
    assert "arms hold" in r.message


def test_confirmation_policy_asks_before_each_step_and_refusal_stops() -> None:
    asked: list[tuple[int, int, str]] = []

    def confirm(i: int, n: int, s: str) -> bool:
        asked.append((i, n, s))
        return i == 1

    world, ex, problem, calls = setup(confirm=confirm)
    r = ex.execute(problem, PLAN)
    assert asked == [(1, 2, "(move c1 posA posB)"), (2, 2, "(move c2 posC posA)")]
    assert r.aborted and r.done == ["(move c1 posA posB)"] and len(world.runs) == 1 and "not confirmed" in r.message


def test_goal_already_true_after_replan_and_statics_are_kept() -> None:
    world, ex, problem, calls = setup(decisions=[Decision.REPLAN])
    world.before_run = missed_grasp
    world.support.update({"c1": "posB", "c2": "posA"})  # someone did the job by hand
    r = ex.execute(problem, [PlanStep("move", ("c1", "posA", "posB"))])
    assert calls["decide"][0].kind == "precondition" and r.success and r.replans == 1 and not world.runs
    s = with_statics(world.detect().state, problem.init.with_atoms({Atom("stackable", ("c1", "c2"))}))
    assert Atom("stackable", ("c1", "c2")) in s.atoms
