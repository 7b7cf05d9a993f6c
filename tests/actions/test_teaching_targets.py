"""Assisted teaching targets (iropro_baxter.teaching.targets): the poses the GUI's "move above it",
"go down to grasp height", "place on it", nudge and turn buttons ask for, and the live words."""

from __future__ import annotations

import math

import pytest

from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program
from iropro_baxter.core.geometry import quat_from_euler, rotate, tool_axis, top_down
from iropro_baxter.core.tabletop import MARK_DIMS, OBJECT_TYPES, TABLE
from iropro_baxter.core.world import Landmark
from iropro_baxter.teaching import targets as T

Z = TABLE.top_z


def obj(name: str, typ: str, x: float, y: float, yaw: float = 0.0) -> Landmark:
    d = OBJECT_TYPES[typ.upper()].dims
    return Landmark(name, typ, (x, y, Z + d[2] / 2), quat_from_euler(0.0, 0.0, yaw), d)


def pos(name: str, x: float, y: float) -> Landmark:
    return Landmark(name, "position", (x, y, Z + MARK_DIMS[2] / 2), dims=MARK_DIMS)


BASE1 = obj("base1", "base", 0.656, -0.33)
POSM = pos("posM", 0.656, -0.02)


def closing_axis(q) -> tuple[float, float, float]:  # type: ignore[no-untyped-def]
    """The claw closes along its y axis (base y at yaw 0, README 'Poses and grasps')."""
    return rotate(q, (0.0, 1.0, 0.0))


def test_above_and_grasp_point_straight_down_over_the_centre_at_the_types_height() -> None:
    q_now = top_down(0.3)
    above = T.above_targets(BASE1, "suction", q_now)
    grasp = T.grasp_targets(BASE1, "suction", q_now)
    top = Z + 0.04
    for poses, z in ((above, top + T.ABOVE), (grasp, top)):
        (x, y, pz), q = poses[0]
        assert (x, y) == (0.656, -0.33) and pz == pytest.approx(z)
        assert tool_axis(q)[2] == pytest.approx(-1.0)
        assert T.heading(q) == pytest.approx(0.3)  # the current heading first: the wrist turns least
    assert len({round(T.heading(q), 3) for _, q in grasp}) == 4  # then the other quarter turns
    roof = obj("roof1", "roof", 0.66, 0.25)
    (_, _, rz), _ = T.grasp_targets(roof, "electric", q_now)[0]
    assert rz == pytest.approx(Z + 0.05 - 0.032)  # on its walls, below the gable
    with pytest.raises(T.TargetError, match="cannot seal on roof1"):
        T.grasp_targets(roof, "suction", q_now)
    with pytest.raises(T.TargetError, match="posM is a position"):
        T.grasp_targets(POSM, "suction", q_now)


def test_the_claw_closes_across_the_narrow_side_whatever_the_objects_yaw() -> None:
    for yaw in (0.0, 0.4, -1.2):
        b = obj("b", "base", 0.6, 0.3, yaw)  # 4 cm along its x, 11 cm along its y
        narrow = (math.cos(yaw), math.sin(yaw))
        for _, q in T.grasp_targets(b, "electric", top_down(0.0)):
            c = closing_axis(q)
            assert abs(c[0] * narrow[0] + c[1] * narrow[1]) == pytest.approx(1.0, abs=1e-6)
    cube = obj("c", "cube", 0.6, 0.3, 0.2)
    assert len(T.grasp_targets(cube, "electric", top_down(0.0))) == 4  # square: any quarter turn


def test_place_puts_the_held_objects_bottom_just_above_the_support() -> None:
    held = T.Held("base1", 0.04, 0.0)
    (x, y, z), q = T.place_targets(POSM, "suction", top_down(1.0), held)[0]
    assert (x, y) == (0.656, -0.02) and T.heading(q) == pytest.approx(1.0)  # the carried object keeps its heading
    assert z - held.grip_z - held.height == pytest.approx(Z + MARK_DIMS[2] + T.PLACE_GAP["suction"])
    claw = T.Held("c1", 0.05, -0.02)  # the fingers 2 cm below its top
    (_, _, zc), _ = T.place_targets(BASE1, "electric", top_down(), claw)[0]
    assert zc == pytest.approx(Z + 0.04 + T.PLACE_GAP["electric"] + 0.05 - 0.02)
    (_, _, za), _ = T.above_targets(POSM, "suction", top_down(), held)[0]
    assert za == pytest.approx(Z + MARK_DIMS[2] + T.ABOVE + 0.04)  # carried, its bottom clears by ABOVE
    with pytest.raises(T.TargetError, match="nothing is held"):
        T.place_targets(POSM, "suction", top_down(), None)
    with pytest.raises(T.TargetError, match="being carried"):
        T.place_targets(BASE1, "suction", top_down(), held)


def test_held_now_reads_the_grasp_keyframe() -> None:
    lms = {"base1": BASE1, "posM": POSM}
    grasp = PoseKeyframe("base1", ((0.0, 0.0, -0.003), top_down()), ref_height=0.04)
    p = Program("right").append(grasp)
    assert T.held_now(p.steps, lms) is None
    p = p.append(GripperStep(True))
    assert T.held_now(p.steps, lms) == T.Held("base1", 0.04, -0.003)
    assert T.held_now(p.append(GripperStep(False)).steps, lms) is None


def test_down_nudge_turn_and_the_words() -> None:
    here = ((0.6, -0.5, 0.1), quat_from_euler(0.4, 0.2, 1.0))
    downs = T.down_targets(here)
    assert all(tool_axis(q)[2] == pytest.approx(-1.0) for _, q in downs)
    assert all(p == here[0] for p, _ in downs[:4]) and T.heading(downs[0][1]) == pytest.approx(T.heading(here[1]))
    # then pulled in towards a point above the table on the arm's side (the start pose is stretched out)
    assert downs[-1][0] == pytest.approx((T.READY[0], -T.READY[1], T.READY[2])) and len(downs) == 20
    ys = [p[1] for p, _ in downs[::4]]
    assert ys == sorted(ys, reverse=True) or ys == sorted(ys)
    assert T.nudged(here, dz=-T.NUDGE)[0] == pytest.approx((0.6, -0.5, 0.09))
    t = T.turned(((0.6, -0.5, 0.1), top_down(0.0)), T.TURN)
    assert t[0] == (0.6, -0.5, 0.1) and T.heading(t[1]) == pytest.approx(math.pi / 2)
    lms = {"base1": BASE1, "posM": POSM}
    assert T.where_in_words((0.66, -0.33, Z + 0.14), lms) == (
        "The gripper is 10.0 cm above base1 (BASE), 0.4 cm off its centre."
    )
    held = T.Held("base1", 0.04, 0.0)
    assert T.where_in_words((0.656, -0.02, Z + 0.065), lms, held).startswith(
        "Holding base1: its bottom is 2.0 cm above posM (position)"
    )
    assert T.surface_below((0.656, -0.33), lms) == (pytest.approx(Z + 0.04), "base1")
    assert T.surface_below((0.9, 0.5), lms) == (Z, None)
    assert T.surface_below((0.656, -0.33), lms, exclude=("base1",)) == (Z, None)
