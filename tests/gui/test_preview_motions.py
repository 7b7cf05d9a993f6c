"""The plan preview's planned motions: a pick-and-place step planned through the real motion
service (baxter_sim's IK on a kinematic arm), sampled for the ghost robot, the ghost CUBE riding
in the claw from the grasp to where the place sets it down; and nothing moved."""

from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parents[1] / "execution"))
sys.path.insert(0, str(Path(__file__).parents[1] / "motion"))

from motionkit import ik_solver  # noqa: E402
from test_planned_motion import PICK_PLACE, POSITIONS, _perceived, _rig  # noqa: E402

from iropro_baxter.core.pddl.plans import PlanStep  # noqa: E402
from iropro_baxter.core.plan_preview import effect_frames  # noqa: E402
from iropro_baxter.core.scene_model import scene_objects  # noqa: E402
from iropro_baxter.core.tabletop import TABLE  # noqa: E402
from iropro_baxter.core.world import Atom, State  # noqa: E402
from iropro_baxter.execution.program_executor import ProgramExecutor  # noqa: E402
from iropro_gui.preview_motions import NoMotions, plan_motions  # noqa: E402

ACTION = SimpleNamespace(
    program=PICK_PLACE, schema=SimpleNamespace(parameters=(SimpleNamespace(name="obj"), SimpleNamespace(name="to")))
)


@pytest.fixture(scope="module")
def solver():  # type: ignore[no-untyped-def]
    s = ik_solver()
    yield s
    s.close()


def _frames(perceived):  # type: ignore[no-untyped-def]
    objs = scene_objects(perceived.landmarks)
    s0 = perceived.state
    s1 = State(
        dict(s0.objects),
        frozenset(a for a in s0.atoms if a != Atom("on", ("cube1", "posA"))) | {Atom("on", ("cube1", "posC"))},
    )
    return effect_frames(objs, [s0, s1], ["move(cube1, posC)"], TABLE.top_z)


def test_the_preview_samples_the_planned_pick_and_place_and_moves_nothing(solver) -> None:  # type: ignore[no-untyped-def]
    perceived = _perceived({"cube1": ("CUBE", POSITIONS["posA"], 0)})
    arm, service, io = _rig(solver, perceived)
    ex = ProgramExecutor(io, motion=service)
    steps = [PlanStep("move", ("cube1", "posC"))]
    samples = plan_motions(ex, {"move": ACTION}, steps, _frames(perceived), perceived.landmarks)
    assert arm.followed == [] and arm.events == []  # planned only
    (s1,) = samples
    assert len(s1) > 10 and all(s.arm == "left" for s in s1)
    carried = [s for s in s1 if "cube1" in s.objects]
    assert carried, "the CUBE never rode in the claw"
    first, last = carried[0].objects["cube1"][0], carried[-1].objects["cube1"][0]
    assert np.allclose(first[:2], POSITIONS["posA"], atol=0.01)  # picked up where it stands
    assert np.allclose(last[:2], POSITIONS["posC"], atol=0.01)  # and set down on posC
    assert s1[-1].objects == {}  # let go at the end
    # the ghost's joints are those the executor will stream: the first sample is where the arm is
    assert s1[0].joints == pytest.approx(arm.joint_angles("left"))


def test_without_a_motion_planner_the_preview_says_why(solver) -> None:  # type: ignore[no-untyped-def]
    perceived = _perceived({"cube1": ("CUBE", POSITIONS["posA"], 0)})
    arm, _, _ = _rig(solver, perceived)
    with pytest.raises(NoMotions, match="no motion planner"):
        plan_motions(ProgramExecutor(arm), {"move": ACTION}, [], _frames(perceived), perceived.landmarks)
    _, service, io = _rig(solver, perceived)
    with pytest.raises(NoMotions, match="step 1: the action 'other' has no taught program"):
        plan_motions(
            ProgramExecutor(io, motion=service),
            {"move": ACTION},
            [PlanStep("other", ("cube1", "posC"))],
            _frames(perceived),
            perceived.landmarks,
        )
