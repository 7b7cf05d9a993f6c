"""Keyframe programs: relative poses, nearest landmark, re-expression, validation."""

from __future__ import annotations

import math

import pytest

from iropro_baxter.core.actions.program import BASE, GripperStep, PoseKeyframe, Program, ProgramError
from iropro_baxter.core.geometry import quat_from_euler, top_down
from iropro_baxter.core.poses import absolute_pose, make_pose_keyframe, nearest_landmark, rereference
from iropro_baxter.core.world import Landmark

LMS = {
    "posA": Landmark("posA", "position", (0.656, -0.33, -0.22)),
    "obj1": Landmark("obj1", "base", (0.7, 0.1, -0.2), quat_from_euler(0, 0, 0.5)),
}


def close_pose(a, b) -> None:  # type: ignore[no-untyped-def]
    assert a[0] == pytest.approx(b[0], abs=1e-9)
    assert sum(x * y for x, y in zip(a[1], b[1])) == pytest.approx(1.0, abs=1e-9) or sum(
        x * y for x, y in zip(a[1], b[1])
    ) == pytest.approx(-1.0, abs=1e-9)


def test_pose_is_stored_relative_to_the_nearest_landmark_and_maps_back() -> None:
    T = ((0.7, 0.1, -0.15), top_down(0.2))
    k = make_pose_keyframe(T, {"right_s0": 0.1}, LMS)
    assert k.reference == "obj1" and k.seed == {"right_s0": 0.1}
    assert k.pose[0][2] == pytest.approx(0.05)
    close_pose(absolute_pose(k, LMS), T)
    # the same keyframe follows its landmark when it moves and turns
    moved = {"obj1": Landmark("obj1", "base", (0.5, -0.2, -0.2), quat_from_euler(0, 0, 0.5 + math.pi / 2))}
    p = absolute_pose(k, moved)
    assert p[0][2] == pytest.approx(-0.15) and math.dist(p[0][:2], (0.5, -0.2)) < 1e-9


def test_far_from_everything_falls_back_to_base_and_cutoff_is_respected() -> None:
    T = ((0.3, 0.6, 0.4), top_down())
    assert nearest_landmark(T[0], LMS) is None
    k = make_pose_keyframe(T, {}, LMS)
    assert k.reference == BASE and k.pose[0] == pytest.approx(T[0])
    assert nearest_landmark((0.656, -0.33, 0.17), LMS) == "posA"  # 0.39 m
    assert nearest_landmark((0.656, -0.33, 0.19), LMS) is None  # 0.41 m
    assert make_pose_keyframe(((0.7, 0.1, -0.15), top_down()), {}, LMS, reference="posA").reference == "posA"


def test_rereference_keeps_the_physical_pose() -> None:
    T = ((0.7, 0.1, -0.15), top_down(0.2))
    k = make_pose_keyframe(T, {}, LMS)
    for ref in ("posA", BASE, "obj1"):
        k = rereference(k, ref, LMS)
        assert k.reference == ref
        close_pose(absolute_pose(k, LMS), T)


def test_missing_landmark_and_invalid_steps_are_named() -> None:
    k = PoseKeyframe("posZ", ((0, 0, 0), (0, 0, 0, 1)))
    with pytest.raises(ProgramError, match="'posZ' is not in the scene"):
        absolute_pose(k, LMS)
    with pytest.raises(ProgramError, match="'middle' is not an arm"):
        Program("middle").validate()
    bad = Program("left", (GripperStep(True), PoseKeyframe("posA", ((0, 0, 0), (0, 0, 0, 2)))))
    with pytest.raises(ProgramError, match="keyframe 2: .* not a unit quaternion"):
        bad.validate()
    assert Program("left", (k, GripperStep(False))).references() == ["posZ"]
    assert Program("left", (k,)).rename_references({"posZ": "to"}).references() == ["to"]
