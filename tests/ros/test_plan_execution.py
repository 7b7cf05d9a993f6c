"""Closed-loop plan execution in the simulator: plan a 2-step problem, execute it with re-detection
and effect checks, and a missed grasp that pauses on the decision callback.

World source: the TESTS-ONLY ground-truth world (tests/data/grasp_scene.yaml: cube1 on posA,
roof1 on posC, base1 on posM, posB free), so a failure here is execution's, not perception's.
The move action is constructed (the keyframes a suction demonstration records: grasp at the
object's top face, release 5 mm above the destination with the held height anchored), which
keeps the test to the executor; tests/ros/test_teach_in_sim.py covers teaching it.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from iropro_baxter import compose
from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program
from iropro_baxter.core.domain import Domain, Problem
from iropro_baxter.core.geometry import top_down
from iropro_baxter.core.pddl.plans import PlanStep
from iropro_baxter.core.planning.planner import Planner
from iropro_baxter.core.planning.validate import validate_plan
from iropro_baxter.core.world import Atom, Literal, Perceived
from iropro_baxter.execution.plan_executor import Decision, Failure, PlanExecutor
from iropro_baxter.execution.program_executor import ProgramExecutor
from iropro_baxter.robot.io import RosRobotIO
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS, GroundTruthWorld
from iropro_testbed.sim_tools import ground_truth

pytestmark = pytest.mark.ros

Q = top_down(0.0)
PROGRAM = Program(
    "right",
    (
        GripperStep(False),
        PoseKeyframe("obj", ((0.0, 0.0, 0.0), Q)),
        GripperStep(True),
        PoseKeyframe("to", ((0.0, 0.0, 0.005), Q)),
        GripperStep(False),
    ),
)


def _domain() -> Domain:
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent.parent / "execution"))
    from exec_fakes import MOVE  # the move schema inferred from a demonstration (obj: OBJECT)

    return Domain("house", actions=(MOVE,))


def _positions_only(domain: Domain) -> Domain:
    """The move action with ``to`` a POSITION (no stacking), for plans over table positions."""
    from iropro_baxter.core.actions.schema import Parameter

    mv = domain.actions[0]
    params = tuple(Parameter(p.name, "position") if p.name == "to" else p for p in mv.parameters)
    return dataclasses.replace(domain, actions=(dataclasses.replace(mv, parameters=params),))


def _executor(detect, decide, progress=None, domain=None):  # type: ignore[no-untyped-def]
    io, motion = compose.motion_service(RosRobotIO())  # every motion planned and collision-checked
    programs = ProgramExecutor(io, motion=motion)
    planner = Planner()
    ex = PlanExecutor(
        domain or _domain(),
        {"move": PROGRAM},
        detect,
        programs.run,
        plan=lambda d, p: planner.plan(d, p, "auto", 10.0),
        decide=decide,
        progress=progress,
        stop_robot=programs.stop,
    )
    return ex, planner


def test_two_step_plan_executed_closed_loop_reaches_the_goal(fresh_sim) -> None:
    world = GroundTruthWorld()
    start = world.detect()
    goal = frozenset({Literal(Atom("on", ("base1", "posB"))), Literal(Atom("on", ("cube1", "posM")))})
    problem = Problem("two", start.state, goal)
    seen: list[tuple[int, int, str]] = []
    decisions: list[Failure] = []
    ex, planner = _executor(
        world.detect, lambda f: decisions.append(f) or Decision.ABORT, lambda i, n, m: seen.append((i, n, m))
    )
    try:
        res = planner.plan(ex.domain, problem, "auto", 10.0)
        assert res.ok and len(res.steps) == 2, res.message
        report = ex.execute(problem, res.steps)
    finally:
        planner.close()
    assert report.success, report.english()
    assert not decisions and report.done == [str(s) for s in res.steps]
    assert any(n == 2 and "checking the effects" in m for _, n, m in seen)
    gt = ground_truth()["objects"]
    assert math.dist(gt["base1"]["position"][:2], DEFAULT_POSITIONS["posB"]) < 0.02
    assert math.dist(gt["cube1"]["position"][:2], DEFAULT_POSITIONS["posM"]) < 0.02
    assert Atom("on", ("cube1", "posM")) in report.final.state.atoms


def test_object_moved_since_detection_makes_the_grasp_miss_and_pauses_with_the_reason(fresh_sim) -> None:
    world = GroundTruthWorld()

    def stale_detect() -> Perceived:
        """Perception that still sees cube1 where it was: it has been taken away 12 cm (+x)."""
        p = world.detect()
        lm = p.landmarks["cube1"]
        x, y, z = lm.position
        return dataclasses.replace(
            p, landmarks={**p.landmarks, "cube1": dataclasses.replace(lm, position=(x + 0.12, y, z))}
        )

    decisions: list[Failure] = []
    ex, planner = _executor(stale_detect, lambda f: decisions.append(f) or Decision.ABORT)
    problem = Problem("one", world.detect().state, frozenset({Literal(Atom("on", ("cube1", "posB")))}))
    try:
        from iropro_baxter.core.pddl.plans import PlanStep

        report = ex.execute(problem, [PlanStep("move", ("cube1", "posA", "posB"))])
    finally:
        planner.close()
    assert len(decisions) == 1, report.english()
    f = decisions[0]
    assert f.step == 1 and f.kind == "execution" and "gripper missed" in f.reason, f.reason
    assert report.aborted and not report.success and report.unmet_goals == ["cube1 is on posB"]
    assert ground_truth()["grasped"]["right"] is None


def test_object_moved_by_hand_mid_plan_is_detected_and_replanned_to_success(fresh_sim) -> None:
    """A 3-step plan; after step 1 a person moves cube1 onto posM by hand. Step 2's precondition
    (cube1 on posA) is then false: the executor pauses, the user chooses replan, and the new plan
    from the perceived state reaches the goal."""
    from iropro_testbed.sim_tools import place_object

    world = GroundTruthWorld()
    start = world.detect()
    goal = frozenset({Literal(Atom("on", ("cube1", "posM"))), Literal(Atom("on", ("base1", "posA")))})
    problem = Problem("three", start.state, goal)
    decisions: list[Failure] = []
    moved: list[bool] = []

    def progress(i: int, n: int, message: str) -> None:
        if i == 2 and not moved:  # step 1 is done, step 2 not started: the person intervenes
            moved.append(True)
            place_object("cube1", *DEFAULT_POSITIONS["posM"])

    ex, planner = _executor(
        world.detect, lambda f: decisions.append(f) or Decision.REPLAN, progress, _positions_only(_domain())
    )
    # the swap through posB with base1 moved first (one of the two optimal plans: which one the
    # planner returns is its tie-break, and only this one needs cube1 on posA at step 2)
    steps = [
        PlanStep("move", ("base1", "posM", "posB")),
        PlanStep("move", ("cube1", "posA", "posM")),
        PlanStep("move", ("base1", "posB", "posA")),
    ]
    assert validate_plan(ex.domain, problem, steps).ok
    try:
        report = ex.execute(problem, steps)
    finally:
        planner.close()
    assert moved and decisions and decisions[0].step == 2, report.english()
    assert report.replans >= 1 and report.success, report.english()
    gt = ground_truth()["objects"]
    assert math.dist(gt["cube1"]["position"][:2], DEFAULT_POSITIONS["posM"]) < 0.02
    assert math.dist(gt["base1"]["position"][:2], DEFAULT_POSITIONS["posA"]) < 0.02
