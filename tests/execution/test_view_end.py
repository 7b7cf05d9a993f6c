"""A program ends out of the camera's way when it can (iropro_baxter/execution/view_end.py).

The rules with fakes (which grasp point, which seeds, the budget, the fallbacks), then the real
thing: the left claw placing a CUBE on posA reaches across the table with its elbow between the
Kinect and what stands on it; the view-aware executor (the simulator's IK, the pybullet checker, OMPL, the
occlusion rule at the real Kinect mount) ends the same place with the elbow rolled up and out,
hiding nothing, at the same gripper poses, within the time budget."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Iterator, Mapping, Optional, Sequence

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "motion"))

from motionkit import ik_solver  # noqa: E402

from iropro_baxter.core import baxter as rm  # noqa: E402
from iropro_baxter.core.actions.program import JointKeyframe, Program  # noqa: E402
from iropro_baxter.core.geometry import top_down  # noqa: E402
from iropro_baxter.core.perception.occlusion import ArmView  # noqa: E402
from iropro_baxter.core.perception.robot_body import RobotBody  # noqa: E402
from iropro_baxter.core.ports import ArmTrajectory  # noqa: E402
from iropro_baxter.core.trajectory import time_parameterize  # noqa: E402
from iropro_baxter.core.world import Landmark  # noqa: E402
from iropro_baxter.execution import view_end as ve  # noqa: E402
from iropro_baxter.execution.program_executor import ProgramExecutor  # noqa: E402
from iropro_baxter.execution.program_motions import Move, Op, PlanningFailed, Target  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
# the same rig: a kinematic arm, the simulator's IK and the real checks; the same pick and place
from test_planned_motion import PICK_PLACE, POSITIONS, _perceived, _rig  # noqa: E402

Q = top_down(0.0)
NAMES = tuple(rm.arm_joint_names("left"))
LM = [Landmark("posM", "position", (0.656, 0.05, -0.22), dims=(0.05, 0.05, 0.005))]


def _q(e0: float) -> dict[str, float]:
    return {**dict(zip(NAMES, rm.NEUTRAL)), "left_e0": e0}


def _move(a: Mapping[str, float], b: Mapping[str, float], label: str = "") -> Move:
    traj = time_parameterize([[a[n] for n in NAMES], [b[n] for n in NAMES]], 0.6)
    return Move(1, label, ArmTrajectory("left", NAMES, traj, label))


def _target(e0: float) -> Target:
    return Target(((0.6, 0.0, 0.0), Q), _q(e0), (((0.6, 0.0, 0.1), Q), _q(e0)))


def _hides_below(limit: float):  # type: ignore[no-untyped-def]
    """The fake rule: the arm hides the landmarks while its e0 is above ``limit``."""
    return lambda arm, joints, lms: joints[f"{arm}_e0"] > limit


def test_the_program_ends_at_its_last_grasp_point_only_when_nothing_but_gripper_steps_follow() -> None:
    targets = {1: _target(0.0), 3: _target(0.0)}
    assert ve.last_grasp_point(PICK_PLACE, targets) == 3
    tail = Program("left", (*PICK_PLACE.steps, JointKeyframe(dict(_q(0.0)))))
    assert ve.last_grasp_point(tail, targets) is None  # it ends at a joint keyframe
    no_release = {1: _target(0.0), 3: Target(((0.6, 0.0, 0.0), Q), _q(0.0), None)}
    assert ve.last_grasp_point(PICK_PLACE, no_release) is None


def test_the_seeds_roll_the_upper_arm_outwards_first_within_its_limits() -> None:
    left = ve.elbow_seeds("left", _q(0.2))
    assert [round(s["left_e0"] - 0.2, 3) for s in left[:4]] == [-0.5, 0.5, -1.0, 1.0]
    assert all(set(s) == set(NAMES) and s["left_s0"] == _q(0.2)["left_s0"] for s in left)
    right = ve.elbow_seeds("right", {"right_e0": 0.0, "right_s0": 0.0})
    assert right[0]["right_e0"] == 0.5  # the right arm's outward roll is +e0
    lo, hi = rm.joint_limits("left_e0")[:2]
    near_limit = ve.elbow_seeds("left", _q(lo + 0.6))
    assert all(lo <= s["left_e0"] <= hi for s in near_limit) and len(near_limit) < len(left)


def test_an_end_that_hides_nothing_is_kept_without_solving_anything() -> None:
    ops: list[Op] = [_move(_q(0.0), _q(-1.0))]
    asked: list[int] = []
    out = ve.clear_of_view(
        PICK_PLACE, {3: _target(-1.0)}, ops, LM, _hides_below(-0.5), lambda i, s: asked.append(i), lambda t: []
    )
    assert out[1] is ops and out[2] is False and asked == []


def test_the_first_clear_plan_within_the_budget_wins_and_a_failed_one_is_skipped() -> None:
    start, end = _q(-0.5), _q(0.3)
    ops: list[Op] = [_move(start, end)]
    hides = _hides_below(-0.4)
    planned: list[float] = []

    def resolve(i: int, seed: Mapping[str, float]) -> Optional[Target]:
        return _target(seed["left_e0"] / 2)  # the IK converges to half the roll, as measured

    def plan(targets: Mapping[int, Target]) -> list[Op]:
        e0 = targets[3].above[1]["left_e0"]  # type: ignore[index]
        planned.append(e0)
        if len(planned) == 1:
            raise PlanningFailed(4, "blocked by c9", "keyframe 4")
        return [_move(start, targets[3].above[1])]  # type: ignore[index]

    targets, new_ops, changed = ve.clear_of_view(PICK_PLACE, {3: _target(0.3)}, ops, LM, hides, resolve, plan)
    assert changed and planned == pytest.approx([(0.3 - 1.5) / 2, (0.3 - 2.0) / 2])
    assert not hides("left", ve.end_joints(new_ops), LM)  # type: ignore[arg-type]
    assert targets[3].above[1]["left_e0"] == pytest.approx(planned[1])  # type: ignore[index]
    assert ve.motion_time(new_ops) <= ve.motion_time(ops) + ve.VIEW_BUDGET


def test_a_clear_end_that_costs_more_than_the_budget_or_none_at_all_keeps_the_plan() -> None:
    start, end = _q(0.0), _q(0.3)
    ops: list[Op] = [_move(start, end)]

    def slow(targets: Mapping[int, Target]) -> list[Op]:
        far = {**start, "left_s0": 1.5}  # a detour of seconds
        return [_move(start, far), _move(far, targets[3].above[1])]  # type: ignore[index]

    resolve = lambda i, seed: _target(seed["left_e0"] / 2)  # noqa: E731
    plans: list[int] = []
    counted = lambda t: (plans.append(1), slow(t))[1]  # noqa: E731
    out = ve.clear_of_view(PICK_PLACE, {3: _target(0.3)}, ops, LM, _hides_below(-0.4), resolve, counted)
    assert out[1] is ops and not out[2] and len(plans) == ve.MAX_PLANS
    never = ve.clear_of_view(PICK_PLACE, {3: _target(0.3)}, ops, LM, lambda a, j, l: True, resolve, slow)
    assert never[1] is ops and not never[2]


# ------------------------------------------------------------------ the real motion layer


@pytest.fixture(scope="module")
def solver() -> Iterator:  # type: ignore[type-arg]
    s = ik_solver()
    yield s
    s.close()


@pytest.fixture(scope="module")
def view() -> ArmView:
    from baxter_sim.camera import optical_pose

    return ArmView(RobotBody.from_urdf(rm.build_urdf()), optical_pose()[0])


def test_the_claw_places_on_posa_with_its_elbow_out_of_the_kinects_view(solver, view: ArmView) -> None:  # type: ignore[no-untyped-def]
    assert "posA" in POSITIONS
    perceived = _perceived(
        {
            "c1": ("CUBE", POSITIONS["posC"], 0),
            "c3": ("CUBE", POSITIONS["posC"], 1),
            "c2": ("CUBE", POSITIONS["posM"], 0),
        }
    )
    lms = list(perceived.landmarks.values())

    def hides(arm: str, joints: Mapping[str, float], landmarks: Sequence[Landmark]) -> bool:
        return bool(view.occlusions(joints, landmarks, arms=(arm,)))

    ends, times, places = [], [], []
    for rule in (None, hides):
        arm, service, io = _rig(solver, perceived)
        ex = ProgramExecutor(io, motion=service, hides=rule)
        ex.run(PICK_PLACE, perceived.landmarks, {"obj": "c3", "to": "posA"})
        assert all(m.checked for m in arm.followed)
        ends.append(arm.joint_angles("left"))
        times.append(sum(m.duration for m in arm.followed))
        place = next(m for m in arm.followed if m.label == "posA")  # the line down onto posA
        places.append(service.endpoint("left", place.final()))
        assert ex.ended_clear == (0 if rule is None else 1)
    assert view.occlusions(ends[0], lms, arms=("left",)) != []  # its elbow over the table hides some
    assert view.occlusions(ends[1], lms, arms=("left",)) == []
    assert abs(ends[1]["left_e0"] - ends[0]["left_e0"]) > 0.3  # the upper arm rolled
    assert np.allclose(places[0][0], places[1][0], atol=0.003)  # the CUBE goes down at the same place
    assert times[1] <= times[0] + ve.VIEW_BUDGET
