"""What the GUI says, headless: job outcomes (done / failed / stopped) with what to do next, texts
without numpy reprs or PDDL variables, problems with their goals, a sensible first goal row, the
plan as sentences, each Debug fix once, and undo of a Debug fix."""

from __future__ import annotations

import time

from test_controller import teach_move

from iropro_baxter.core.world import Atom, Literal
from iropro_gui.app import next_step, status_html
from iropro_gui.jobs import JobRunner, JobState
from iropro_gui.wording import default_goal_pair, goals_text, plain, unique_fixes


def test_plain_removes_numpy_reprs_variables_and_radians() -> None:
    raw = "no IK solution for (np.float64(0.64), np.float64(-0.1234567)) at 1.5708 rad; change ?base1 (what?)"
    assert plain(raw) == "no IK solution for (0.64, -0.123) at 90°; change base1 (what?)"
    assert plain("array([0.1, 0.2])") == "[0.1, 0.2]"


def test_job_outcomes_are_said_as_they_happened() -> None:
    runner = JobRunner()
    refused = runner.submit("Solving", lambda job: False)  # a guard refusal returns False
    assert refused.wait(5) and refused.state is JobState.FAILED and "not done" in refused.error

    def stopped(job):  # type: ignore[no-untyped-def]
        while not job.cancelled:
            time.sleep(0.01)
        return False  # the executor's "not confirmed" after STOP

    stop = runner.submit("Executing the plan", stopped)
    time.sleep(0.1)
    runner.cancel_all()
    assert stop.wait(5) and stop.state is JobState.CANCELLED, stop.state
    ok = runner.submit("Detecting world objects", lambda job: True)
    assert ok.wait(5) and ok.state is JobState.DONE
    runner.shutdown()
    assert "done" in status_html("connected", ok) and "stopped" in status_html("connected", stop)
    failed = status_html("connected", refused)
    assert "Solving failed" in failed and "press Solve problem again" in failed


def test_every_failure_says_what_to_do_next() -> None:
    assert next_step("Detecting world objects", "timed out waiting for /iropro/detect").endswith("detect again.")
    assert "Debug tab" in next_step("Solving", "no plan")
    assert next_step("Solving", "Add a goal first (2. Goal State)") == "Add a goal first (2. Goal State)"
    assert "report it with the log" in next_step("Solving", "internal error: KeyError: 'x' (details in the log)")
    assert "STOP" in next_step("Whatever", "it broke")


def test_a_refusal_in_a_job_is_its_error(ctl) -> None:  # type: ignore[no-untyped-def]
    """The controller's message for the area is what the failed job says (once, in the status)."""
    runner = JobRunner()
    job = runner.submit("Solving", lambda job: ctl.problems_ed.solve())
    assert job.wait(5) and job.state is JobState.FAILED
    assert job.error == "Create or open a problem first (+ new problem)" == ctl.message("plan")
    runner.shutdown()


def test_first_goal_row_is_an_object_and_a_free_position() -> None:
    objects = {"base1": "base", "cube1": "cube", "posA": "position", "posB": "position", "posC": "position"}
    atoms = {Atom("on", ("base1", "posA")), Atom("on", ("cube1", "posC"))}
    assert default_goal_pair(objects, atoms) == ("base1", "posB")
    assert default_goal_pair({"posA": "position"}, set()) == ("posA", "")
    assert default_goal_pair({}, set()) == ("", "")
    full = {"base1": "base", "posA": "position"}
    assert default_goal_pair(full, {Atom("on", ("base1", "posA"))}) == ("base1", "")  # nowhere else to go


def test_goals_text_and_unique_fixes() -> None:
    goals = [Literal(Atom("on", (f"b{i}", "posA"))) for i in range(5)]
    assert goals_text(goals) == "b0 is on posA, b1 is on posA, b2 is on posA (+2 more)"
    assert goals_text([]) == "no goal yet"

    class F:
        def __init__(self, *texts: str) -> None:
            self.fixes = [type("Fix", (), {"text": t})() for t in texts]

    assert unique_fixes([F("a", "b"), F("b", "c")]) == [(0, 0, "a"), (0, 1, "b"), (1, 1, "c")]


def test_problems_with_goals_plan_sentences_and_solve_result_on_the_goal_tab(ctl) -> None:  # type: ignore[no-untyped-def]
    ctl.create_domain("house")
    teach_move(ctl)  # base1 on posB now; cube1 on posC
    pe = ctl.problems_ed
    pe.new()
    assert pe.detect() and pe.default_pair() == ("base1", "posA")  # not "base1 is on base1"
    assert pe.add_goal("base1", False, "on", "posM")
    assert pe.problem_rows() == [("problem1", "base1 is on posM")]
    assert pe.solve("ff") and "Solved: a plan of 1 step" in ctl.message("goals")
    assert pe.plan_sentences() == ["action1: move base1 from posB onto posM"]
    assert pe.sim_text().startswith("Step 1 of 1: action1: move base1 from posB onto posM")


def test_a_debug_fix_can_be_undone(ctl) -> None:  # type: ignore[no-untyped-def]
    ctl.create_domain("house")
    teach_move(ctl)
    pe = ctl.problems_ed
    assert not pe.undo_fix() and "No fix to undo" in ctl.message("debug")
    pe.new()
    pe.detect()
    pe.add_goal("cube1", False, "on", "posM")  # the action moves BASEs only
    assert not pe.solve("ff") and "No plan found" in ctl.message("goals")
    fixes = unique_fixes(pe.diagnosis().findings)
    assert len({t for _, _, t in fixes}) == len(fixes)
    i, j, text = next(f for f in fixes if "from BASE to OBJECT" in f[2])
    assert pe.apply_fix(i, j) and ctl.action_rows()[0][1] == "action1(OBJECT, POSITION, POSITION)"
    assert pe.undo_fix() and ctl.action_rows()[0][1] == "action1(BASE, POSITION, POSITION)"
    assert "Undone: change obj of action1 from BASE to OBJECT" in ctl.message("debug")
    assert not pe.solve("ff")  # unsolvable again, as before the fix


def test_next_on_home_says_what_to_do(gui, ctl) -> None:  # type: ignore[no-untyped-def]
    _, panels = gui
    ctl.create_domain("alice")
    ctl.create_domain("bob")
    panels["home"].work_as("alice")
    assert ctl.domain == "alice" and "Working as 'alice'" in ctl.message("domains")
