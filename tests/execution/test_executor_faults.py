"""Faults seen by the plan executor, with the symbolic fake world: a robot that is lost mid-step
ends the execution at once (no pause, no detection that would wait for a dead camera), and an
error raised by a halted arm while a cancel is pending counts as the cancel."""

from __future__ import annotations

from test_plan_executor import PLAN, setup

from iropro_baxter.execution.plan_executor import Decision, robot_lost
from iropro_baxter.execution.program_executor import ExecutionError
from iropro_baxter.robot.wait import RobotLost, ServiceLost


def _lost_in_move(_: dict[str, str]) -> None:
    """What ProgramExecutor raises when Limb's wait gives up: RobotLost as the context of an ExecutionError."""
    try:
        raise RobotLost("/robot/joint_states", 3.2)
    except RobotLost as e:
        raise ExecutionError(2, f"the arm did not arrive: {e}", "move to obj") from None


def test_robot_lost_is_found_through_the_error_chain() -> None:
    try:
        _lost_in_move({})
    except ExecutionError as e:
        assert robot_lost(e) and "no /robot/joint_states for 3.2 s" in str(e)
    assert robot_lost(ServiceLost("the IK service stopped answering"))
    assert not robot_lost(ExecutionError(3, "the gripper missed"))


def test_lost_robot_ends_the_execution_without_pausing_or_detecting() -> None:
    world, ex, problem, calls = setup(decisions=[Decision.RETRY] * 3)
    world.before_run = _lost_in_move
    detections = world.detections
    r = ex.execute(problem, PLAN)
    assert r.robot_lost and r.aborted and not r.success and not calls["decide"], r.english()
    assert [f.kind for f in r.failures] == ["robot"] and len(world.runs) == 1
    assert world.detections == detections + 1  # only the detection before the step
    assert "robot lost: no /robot/joint_states for 3.2 s" in r.message and "robot is back" in r.message
    assert r.final is None and "c1 is on posB" in r.unmet_goals


def test_error_of_a_halted_arm_while_cancelling_counts_as_cancel() -> None:
    world, ex, problem, calls = setup()

    def halted(_: dict[str, str]) -> None:
        ex.cancel()  # the stop button, from another thread in real life
        raise ExecutionError(2, "the arm did not arrive: the right arm was halted during its move")

    world.before_run = halted
    r = ex.execute(problem, PLAN)
    assert r.cancelled and not r.aborted and not calls["decide"] and calls["stop"] == [1], r.english()
    assert "arms hold" in r.message and len(world.runs) == 1
