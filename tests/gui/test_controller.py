"""Every GUI flow through the controller, headless: users, teaching by demonstration, conditions
with iRoPro's validation texts, undo, problems, solving, diagnosis fixes, simulation, execution."""

from __future__ import annotations

import threading
import time

from iropro_baxter.core.actions.edits import EditError
from iropro_baxter.core.errors import Cancelled
from iropro_baxter.core.geometry import top_down
from iropro_baxter.core.planning import FixKind
from iropro_baxter.core.world import Atom, Literal, parse_literal
from iropro_gui.jobs import JobRunner, JobState
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS

Q = top_down()


def teach_move(ctl, src: str = "posA", dst: str = "posB", name: str = "") -> None:  # type: ignore[no-untyped-def]
    """The user's demonstration through the editor: gizmo moves are controller.teleop calls."""
    ed = ctl.actions_ed
    assert ed.start_demo(name or ed.new_name(), "right"), ctl.message("demo")
    assert ed.gripper(False)
    x, y = DEFAULT_POSITIONS[src]
    assert ed.teleop((x, y, -0.10), Q) and ed.teleop((x, y, -0.18), Q)
    assert ed.save_pose()
    assert ed.gripper(True) and "holding" in ctl.message("demo")
    ed.teleop((x, y, -0.05), Q)
    x, y = DEFAULT_POSITIONS[dst]
    ed.teleop((x, y, -0.175), Q)
    assert ed.save_pose("nearest landmark")
    ed.gripper(False)
    ed.teleop((x, y, 0.0), Q)
    assert ed.finish_demo(), ctl.message("demo")


def test_users_create_select_delete(ctl) -> None:  # type: ignore[no-untyped-def]
    seen: list[str] = []
    ctl.on_change(seen.append)
    assert ctl.create_domain("alice") and ctl.domain == "alice" and "domains" in seen
    assert not ctl.create_domain("alice") and "already exists" in ctl.message("domains")
    assert ctl.create_domain("") and ctl.domain == "user1"
    assert ctl.select_domain("alice") and ctl.domain == "alice"
    assert not ctl.select_domain("nobody") and "no user" in ctl.message("domains")
    assert ctl.delete_question("alice") == "Are you sure you want to delete the selected user 'alice'?"
    assert ctl.delete_domain("alice") and ctl.domains() == ["user1"] and ctl.domain == "user1"


def test_teach_by_demonstration_infers_conditions(ctl, world) -> None:  # type: ignore[no-untyped-def]
    ed = ctl.actions_ed
    assert not ed.start_demo("x", "right") and "Choose or create a user" in ctl.message("demo")
    ctl.create_domain("house")
    assert ctl.action_rows() == [] and ed.new_name() == "action1"
    ed.start_demo("action1", "right")
    assert ed.reference_choices()[:2] == ["nearest landmark", "base"] and "base1" in ed.reference_choices()
    ed.gripper(False)
    ed.save_pose("base")
    ed.gripper(True)
    assert ed.demo_steps()[1].endswith("relative to base")
    assert ed.move_step_up(1) and ed.demo_steps()[0].startswith("move to")
    assert ed.delete_step(0) and ed.delete_step(0) and len(ed.demo_steps()) == 1
    assert not ed.move_step_up(0)
    ed.cancel_demo()
    assert not ed.demonstrating and "cancelled" in ctl.message("demo")
    teach_move(ctl)
    assert ctl.action_rows() == [("action1", "action1(BASE, POSITION, POSITION)")]
    assert ed.name == "action1" and "Robot learned the action action1(BASE, POSITION, POSITION)" in ctl.message("demo")
    assert {l.english() for l in ed.conditions("precondition")} == {"obj is on from", "obj is clear", "to is clear"}
    assert {l.english() for l in ed.conditions("effect")} >= {"obj is on to", "obj is not on from", "from is clear"}
    assert Atom("on", ("base1", "posB")) in world.detect().state.atoms
    assert not ed.start_demo("action1", "left") and "already exists" in ctl.message("demo")
    ctl.detect()
    assert ed.binding_choices("obj") == ["base1"] and "posM" in ed.binding_choices("to")
    assert ed.replay({"obj": "base1", "from": "posB", "to": "posM"}), ctl.message("demo")
    assert Atom("on", ("base1", "posM")) in world.detect().state.atoms


def test_conditions_validation_messages_and_undo(ctl) -> None:  # type: ignore[no-untyped-def]
    ctl.create_domain("house")
    teach_move(ctl)
    ed = ctl.actions_ed
    n_pre = len(ed.conditions("precondition"))
    cases = [
        (("from", False, "on", "obj"), "A position can't be on something else"),
        (("obj", False, "on", "obj"), "An element can't be set on himself"),
        (("obj", False, "on", ""), "Complete your new predicate before adding it"),
        (("obj", False, "clear", ""), "This precondition exists already"),
        (("obj", False, "on", "to"), "One object can't be on two positions"),
        (("from", False, "clear", ""), "It is not possible to be clear and to have something on it"),
    ]
    for row, text in cases:
        assert not ed.add_condition("precondition", *row)
        assert text in ctl.message("conditions"), (row, ctl.message("conditions"))
    assert len(ed.conditions("precondition")) == n_pre  # nothing was changed
    assert ed.add_condition("precondition", "obj", True, "thin") and "obj is not thin" in ctl.message("conditions")
    assert len(ed.conditions("precondition")) == n_pre + 1
    i = [l.english() for l in ed.conditions("precondition")].index("obj is not thin")
    assert ed.remove_condition("precondition", i) and len(ed.conditions("precondition")) == n_pre
    assert ed.undo() and "obj is not thin" in {l.english() for l in ed.conditions("precondition")}
    assert ed.undo() and len(ed.conditions("precondition")) == n_pre
    assert not ed.undo() and ctl.message("editor") == "Nothing to undo"
    assert ed.change_type("obj", "object") and ctl.action_rows()[0][1] == "action1(OBJECT, POSITION, POSITION)"
    assert not ed.change_type("obj", "position") and "obj can't be a position" in ctl.message("editor")
    assert ed.rename("move") and ctl.action_rows()[0][0] == "move"
    assert ed.undo() and ed.name == "action1" and ed.undo()
    assert ctl.action_rows()[0][1] == "action1(BASE, POSITION, POSITION)"


def test_copy_and_delete_actions(ctl) -> None:  # type: ignore[no-untyped-def]
    ctl.create_domain("house")
    teach_move(ctl)
    assert ctl.copy_action("action1") and [n for n, _ in ctl.action_rows()] == ["action1", "action1-copy"]
    assert not ctl.actions_ed.rename("action1-copy") and "already exists" in ctl.message("editor")
    assert ctl.delete_action_question("action1") == "Are you sure you want to delete Action 'action1'?"
    assert ctl.delete_action("action1") and ctl.actions_ed.name is None
    assert [n for n, _ in ctl.action_rows()] == ["action1-copy"]


def test_problem_solve_simulate_execute(ctl, world) -> None:  # type: ignore[no-untyped-def]
    ctl.create_domain("house")
    teach_move(ctl)  # base1 now on posB
    pe = ctl.problems_ed
    pe.new()
    assert pe.draft.name == "problem1" and pe.names() == []
    assert not pe.solve() and "Add a goal first" in ctl.message("plan")
    assert pe.detect() and pe.draft.objects["base1"] == "base"
    assert "base1 is on posB" in {f"{a.args[0]} is on {a.args[1]}" for a in pe.facts() if a.predicate == "on"}
    assert not pe.add_fact("cube1", True, "thin") and "untick 'not'" in ctl.message("initial")
    assert pe.add_fact("cube1", False, "flat") and not pe.add_fact("cube1", False, "flat")
    assert "This initial_state exists already" in ctl.message("initial")
    assert not pe.add_goal("posA", False, "on", "base1") and "A position can't be on" in ctl.message("goals")
    assert pe.add_goal("base1", False, "on", "posM") and pe.names() == ["problem1"]  # stored once it has a goal
    assert not pe.add_goal("base1", False, "on", "posM") and "This goal_state exists already" in ctl.message("goals")
    assert not pe.set_object_type("base1", "position") and pe.draft.objects["base1"] == "base"
    assert pe.solve("ff"), ctl.message("plan")
    assert pe.plan_lines() == ["Action 1: action1(base1, posB, posM)"]
    assert (
        "Step 1 of 1: action1: move base1 from posB onto posM" in pe.sim_text() and "base1 is on posM" in pe.sim_text()
    )
    job = JobRunner().submit("execute", lambda job: pe.execute(job, confirm=False))
    assert job.wait(30) and job.result is True, (job.error, ctl.message("execution"))
    assert "the goal holds" in ctl.message("execution")
    # the steps done in the plan's words, not as PDDL ("(action1 base1 posB posM)")
    assert "steps done: 1 (action1: move base1 from posB onto posM)" in ctl.message("execution")
    assert "(action1 " not in ctl.message("execution")
    assert Atom("on", ("base1", "posM")) in world.detect().state.atoms
    assert pe.undo() and pe.undo() and len(pe.draft.goals) == 0 and pe.draft.atoms


def test_confirm_each_step_and_stop(ctl, world) -> None:  # type: ignore[no-untyped-def]
    ctl.create_domain("house")
    teach_move(ctl)
    pe = ctl.problems_ed
    pe.new()
    pe.detect()
    pe.add_goal("base1", False, "on", "posM")
    assert pe.solve("optimal")
    runner = JobRunner()
    job = runner.submit("execute", lambda job: pe.execute(job, confirm=True))
    t0 = time.monotonic()
    while not pe.pause.choices and time.monotonic() - t0 < 10:
        time.sleep(0.02)
    assert pe.pause.choices == ("Run this step", "Abort") and "step 1 of 1" in pe.pause.question
    pe.answer("Run this step")
    assert job.wait(30) and job.result is True
    assert pe.open("problem1") and pe.result is None  # reopened: no plan; new goal, solve, STOP at the question
    assert not pe.add_goal("base1", False, "on", "posA") and "One object can't be on two" in ctl.message("goals")
    assert not pe.remove_goal(0) and "at least one goal" in ctl.message("goals")
    pe.new()
    assert pe.draft.name == "problem2" and pe.detect() and pe.add_goal("base1", False, "on", "posA")
    assert pe.goals() == [parse_literal("(on base1 posA)")] and pe.solve("ff")
    job = runner.submit("execute", lambda job: pe.execute(job, confirm=True))
    while not pe.pause.choices:
        time.sleep(0.02)
    threading.Timer(0.05, ctl.stop).start()
    assert job.wait(10) and job.result is False and "not confirmed" in ctl.message("execution")
    assert Atom("on", ("base1", "posM")) in world.detect().state.atoms  # the robot did not move
    runner.shutdown()


def test_failing_problem_shows_diagnosis_and_one_click_fix(ctl) -> None:  # type: ignore[no-untyped-def]
    ctl.create_domain("house")
    teach_move(ctl)
    pe = ctl.problems_ed
    pe.new()
    pe.detect()
    pe.add_goal("cube1", False, "on", "posM")  # the action only moves BASEs
    assert pe.no_plan_text().startswith("No plan yet: add goals")
    assert not pe.solve("ff")
    assert pe.no_plan_text() == "No plan: the Debug tab says why and offers fixes"
    assert "Baxter couldn't find a way to achieve the goal" in ctl.message("plan")
    # Execute with no plan: refused in words that fit (not "press Detect world objects ...")
    from iropro_gui.app import next_step

    job = JobRunner().submit("Executing the plan", lambda job: pe.execute(job, confirm=False))
    assert job.wait(10) and job.result is False
    assert job.error == "There is no plan to execute: no plan reaches this goal; open the Debug tab to see why"
    assert "Detect world objects" not in next_step(job.title, job.error)
    diag = pe.diagnosis()
    fixes = [(i, j, fx) for i, f in enumerate(diag.findings) for j, fx in enumerate(f.fixes)]
    i, j, fx = next(x for x in fixes if x[2].kind == "change_parameter_type")
    assert "from BASE to OBJECT" in fx.text
    assert pe.apply_fix(i, j) and "Press Solve again" in ctl.message("debug")
    pe.undo_fix()
    assert pe.apply_fix(i, j, solving=True) and ctl.message("debug").endswith(
        "Solved again with it."
    )  # the Debug panel
    assert ctl.action_rows()[0][1] == "action1(OBJECT, POSITION, POSITION)"
    assert pe.solve("ff") and pe.plan_lines() == ["Action 1: action1(cube1, posC, posM)"]
    pe.sim_move(+1)
    assert pe.sim_index == 0 and "Goals at the end" in pe.sim_text()


# ------------------------------------------------------------ errors: the user's, or a bug
def test_job_bug_shows_internal_error_and_logs_the_traceback(caplog) -> None:  # type: ignore[no-untyped-def]
    def buggy(job):  # type: ignore[no-untyped-def]
        return int("three")  # a ValueError no user caused: a bug

    runner = JobRunner()
    job = runner.submit("Solving", buggy)
    assert job.wait(5) and job.state is JobState.FAILED
    assert (
        job.error == "internal error: ValueError: invalid literal for int() with base 10: 'three' (details in the log)"
    )
    logged = [r for r in caplog.records if r.name == "iropro_gui" and r.exc_info]
    assert logged and "Solving" in logged[0].getMessage() and logged[0].exc_info[0] is ValueError
    runner.shutdown()


def test_job_user_error_shows_its_message(caplog) -> None:  # type: ignore[no-untyped-def]
    def refused(job):  # type: ignore[no-untyped-def]
        raise EditError("This precondition exists already: obj is clear")

    runner = JobRunner()
    job = runner.submit("Adding", refused)
    stop = runner.submit("Stopping", lambda job: (_ for _ in ()).throw(Cancelled("Stopping: stopped by the user")))
    assert (
        job.wait(5) and job.state is JobState.FAILED and job.error == "This precondition exists already: obj is clear"
    )
    assert stop.wait(5) and stop.state is JobState.CANCELLED and stop.error == "Stopping: stopped by the user"
    assert not [r for r in caplog.records if r.name == "iropro_gui"]  # nothing for the developer: not a bug
    runner.shutdown()


def test_guard_shows_user_errors_in_place_and_bugs_as_internal_errors(ctl, monkeypatch, caplog) -> None:  # type: ignore[no-untyped-def]
    assert not ctl.create_domain("not") and "reserved PDDL word" in ctl.message("domains")  # NameError_
    assert not caplog.records

    def broken(name: str) -> None:
        raise KeyError(name)  # a bug in the library, not a refused name

    monkeypatch.setattr(ctl.library, "create_domain", broken)
    assert ctl.create_domain("alice") is False
    assert ctl.message("domains") == "internal error: KeyError: 'alice' (details in the log)"
    logged = [r for r in caplog.records if r.name == "iropro_gui"]
    assert len(logged) == 1 and logged[0].exc_info[0] is KeyError and "'domains'" in logged[0].getMessage()


def test_literal_fixes_apply_as_literals(ctl) -> None:  # type: ignore[no-untyped-def]
    """A blocked static precondition offers 'add the fact' and 'remove the precondition', both
    carrying the condition as a Literal; one click applies each without re-reading text."""
    ctl.create_domain("house")
    teach_move(ctl)
    ed, pe = ctl.actions_ed, ctl.problems_ed
    assert ed.add_condition("precondition", "obj", False, "thin"), ctl.message("conditions")
    pe.new()
    assert pe.detect() and pe.add_goal("base1", False, "on", "posM")
    assert not pe.solve("ff")
    fixes = {fx.kind: (i, j, fx) for i, f in enumerate(pe.diagnosis().findings) for j, fx in enumerate(f.fixes)}
    i, j, fact = fixes[FixKind.ADD_FACT]
    assert fact.literal == Literal(Atom("thin", ("base1",)))
    assert pe.apply_fix(i, j) and Atom("thin", ("base1",)) in pe.draft.atoms
    i, j, pre = fixes[FixKind.REMOVE_PRECONDITION]
    assert pre.literal == Literal(Atom("thin", ("?obj",))) and pre.action == "action1"
    assert pe.apply_fix(i, j) and "Press Solve again" in ctl.message("debug")
    assert "obj is thin" not in [l.english() for l in ed.conditions("precondition")]
