"""Faults: the simulator killed mid-execution, a hung planner, a camera that sends nothing.

Each fault test runs the product as real processes; the simulator ones on their own private
master through tests/ros/faultkit.py (a fault must not hit the session's shared simulator). The
missed grasp is in tests/ros/test_gripper_miss.py (it uses the shared simulator).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from iropro_baxter.core.domain import Problem
from iropro_baxter.core.planning.planner import Outcome, Planner
from iropro_testbed.rosproc import PrivateMaster

HERE = Path(__file__).resolve().parent


def _driver(master: PrivateMaster, *args: str, timeout: float) -> dict:
    out = subprocess.run(
        [sys.executable, str(HERE / "faultkit.py"), *args],
        env=master.env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    lines = [l for l in out.stdout.splitlines() if l.startswith("RESULT ")]
    assert lines, (out.stdout + out.stderr)[-4000:]
    return json.loads(lines[-1][7:])


def test_hung_planner_gives_a_timeout_outcome_and_a_fresh_planner_works() -> None:
    import sys as _sys

    _sys.path.insert(0, str(HERE.parent / "execution"))
    from exec_fakes import DOMAIN, FakeWorld, goal

    problem = Problem("p", FakeWorld({"c1": "posA"}).detect().state, goal(("on", "c1", "posB")))
    planner = Planner()
    try:
        assert planner.plan(DOMAIN, problem, "ff", 10.0).ok
        worker = planner.worker.clients[0]._proc
        assert worker is not None
        os.kill(worker.pid, signal.SIGSTOP)  # the worker hangs: it never answers
        res = planner.plan(DOMAIN, problem, "ff", 1.0)
        assert res.outcome is Outcome.TIMEOUT and not res.ok, res.message
        assert "did not answer" in res.message and "hung" in res.message and "killed" in res.message
        assert worker.poll() is not None  # the hung process is gone, not left stopped
        again = planner.plan(DOMAIN, problem, "ff", 10.0)
        assert again.ok and [str(s) for s in again.steps] == ["(move c1 posA posB)"]
        assert planner.worker.starts == 2
    finally:
        planner.close()


@pytest.mark.ros
def test_no_point_cloud_is_a_perception_timeout_error(tmp_path: Path) -> None:
    with PrivateMaster(tmp_path / "ros") as master:
        res = _driver(master, "no_cloud", str(tmp_path), timeout=120)
    assert "no point cloud newer than the request within 1.0 s (none yet)" in res["error"], res
    assert "is the camera publishing" in res["error"]


@pytest.mark.ros
def test_kill_9_of_the_simulator_mid_execution_reports_robot_lost_and_recovers(tmp_path: Path) -> None:
    """The executor node runs a plan on a sim-time simulator; the simulator is SIGKILLed while the
    arm moves (so /clock freezes too). The goal must end, not hang, saying the robot was lost;
    after a restart of the simulator the same executor runs the plan to success."""
    from actionlib_msgs.msg import GoalStatus

    with PrivateMaster(tmp_path / "ros") as master:
        res = _driver(master, "kill_sim", str(tmp_path), timeout=400)
    log = res.pop("executor_log", "")
    print("kill -9 figures:", json.dumps(res))
    assert "error" not in res, res
    assert any("baxter_sim" in c for c in res["killed"]), res["killed"]
    first = res["first"]
    assert first["finished"] and first["state"] == GoalStatus.ABORTED, (first, log)
    assert "robot lost: no /robot/joint_states for" in first["message"], (first, log)
    assert len(first["failures"]) == 1  # on_failure=retry was not applied to a lost robot
    second = res["second"]
    assert second["finished"] and second["state"] == GoalStatus.SUCCEEDED and second["success"], (second, log)
    assert second["done"] == ["(move cube1 posA posB)"]


# ----------------------------------------------------------------- a gripper that misses
def _miss_setup(decide):  # type: ignore[no-untyped-def]
    """PlanExecutor on the shared simulator whose first grasp misses: just before the suction cup
    closes, cube1 is moved away by hand to posD (the sim's place_object test service)."""
    from faultkit import move_action

    from iropro_baxter.core.domain import Domain
    from iropro_baxter.execution.plan_executor import PlanExecutor
    from iropro_baxter.execution.program_executor import ProgramExecutor
    from iropro_baxter.robot.io import RosRobotIO
    from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS, GroundTruthWorld
    from iropro_testbed.sim_tools import place_object

    positions = {**DEFAULT_POSITIONS, "posD": (0.5, -0.24)}
    world = GroundTruthWorld(positions)
    programs = ProgramExecutor(RosRobotIO())
    moved: list[int] = []

    def before_step(k: int, what: str) -> None:
        if "close" in what and not moved:  # the arm is at the grasp pose, the cup not yet closed
            moved.append(k)
            place_object("cube1", *positions["posD"])

    action = move_action()
    planner = Planner()
    ex = PlanExecutor(
        Domain("house", actions=(action.schema,)),
        {"move": action.program},
        world.detect,
        lambda prog, lms, b: programs.run(prog, lms, b, on_step=before_step),
        plan=lambda d, p: planner.plan(d, p, "auto", 10.0),
        decide=decide,
        stop_robot=programs.stop,
    )
    return ex, planner, world, positions, moved


@pytest.mark.ros
def test_missed_grasp_pauses_and_replan_from_where_the_object_is_succeeds(fresh_sim) -> None:
    import math

    from iropro_baxter.core.pddl.plans import PlanStep
    from iropro_baxter.core.world import Atom, Literal
    from iropro_baxter.execution.plan_executor import Decision, Failure
    from iropro_testbed.sim_tools import ground_truth

    asked: list[Failure] = []
    ex, planner, world, positions, moved = _miss_setup(lambda f: asked.append(f) or Decision.REPLAN)
    problem = Problem("miss", world.detect().state, frozenset({Literal(Atom("on", ("cube1", "posB")))}))
    try:
        report = ex.execute(problem, [PlanStep("move", ("cube1", "posA", "posB"))])
    finally:
        planner.close()
    assert moved and len(asked) == 1, report.english()
    f = asked[0]
    assert f.step == 1 and f.kind == "execution" and "gripper missed" in f.reason, f.reason
    assert Atom("on", ("cube1", "posD")) in f.perceived.state.atoms  # the pause shows where it is now
    assert report.replans == 1 and report.success, report.english()
    assert report.done == ["(move cube1 posD posB)"]
    gt = ground_truth()["objects"]["cube1"]["position"]
    assert math.dist(gt[:2], positions["posB"]) < 0.02


@pytest.mark.ros
@pytest.mark.slow
def test_missed_grasp_retry_after_the_object_is_put_back_succeeds(fresh_sim) -> None:
    from iropro_baxter.core.pddl.plans import PlanStep
    from iropro_baxter.core.world import Atom, Literal
    from iropro_baxter.execution.plan_executor import Decision, Failure
    from iropro_testbed.sim_tools import place_object

    asked: list[Failure] = []

    def put_back_and_retry(f: Failure) -> Decision:
        asked.append(f)
        place_object("cube1", *positions["posA"])  # the user puts the object back, then presses Retry
        return Decision.RETRY

    ex, planner, world, positions, moved = _miss_setup(put_back_and_retry)
    problem = Problem("miss", world.detect().state, frozenset({Literal(Atom("on", ("cube1", "posB")))}))
    try:
        report = ex.execute(problem, [PlanStep("move", ("cube1", "posA", "posB"))])
    finally:
        planner.close()
    assert len(asked) == 1 and "gripper missed" in asked[0].reason, report.english()
    assert report.decisions == [(1, Decision.RETRY)] and report.success and report.replans == 0, report.english()
