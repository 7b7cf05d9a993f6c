"""Keyframe frames follow object heights: grasp at the top face, place anchored on the held height."""

from __future__ import annotations

import pytest

from iropro_baxter.core.actions.program import GripperStep, Program
from iropro_baxter.core.geometry import top_down
from iropro_baxter.core.poses import carry_anchor, make_pose_keyframe, target_pose
from iropro_baxter.core.world import Landmark

Q = top_down(0.0)
DEMO = {
    "base1": Landmark("base1", "base", (0.6, -0.3, -0.20), dims=(0.04, 0.11, 0.04)),
    "posB": Landmark("posB", "position", (0.76, -0.01, -0.22)),
}


def demo_program() -> Program:
    p = Program("right").append(GripperStep(False))
    p = p.append(make_pose_keyframe(((0.6, -0.3, -0.18), Q), {}, DEMO))  # on base1's top
    p = p.append(GripperStep(True))
    p = p.append(make_pose_keyframe(((0.76, -0.01, -0.175), Q), {}, DEMO))  # base bottom 5 mm up
    return p.append(GripperStep(False)).rename_references({"base1": "obj", "posB": "to"})


def test_grasp_is_relative_to_the_top_and_place_excludes_the_held_height() -> None:
    p = demo_program()
    assert p.steps[1].pose[0][2] == pytest.approx(0.0) and p.steps[3].pose[0][2] == pytest.approx(0.005)
    assert carry_anchor(p.steps, 3) == "obj" and carry_anchor(p.steps, 1) is None
    same = {"obj": DEMO["base1"], "to": DEMO["posB"]}
    assert target_pose(p.steps, 1, same)[0][2] == pytest.approx(-0.18)  # replays the demonstration
    assert target_pose(p.steps, 3, same)[0][2] == pytest.approx(-0.175)


def test_a_taller_cube_is_gripped_at_its_top_and_stacked_on_an_object_top() -> None:
    p = demo_program()
    cube = Landmark("cube1", "cube", (0.7, -0.2, -0.195), dims=(0.066, 0.066, 0.05))
    base = Landmark("base2", "base", (0.65, 0.0, -0.20), dims=(0.04, 0.11, 0.04))
    lms = {"obj": cube, "to": base}
    assert target_pose(p.steps, 1, lms)[0][2] == pytest.approx(-0.17)  # cube top
    # released with the cube's bottom 5 mm above base2's top (-0.18)
    assert target_pose(p.steps, 3, lms)[0][2] == pytest.approx(-0.18 + 0.05 + 0.005)
