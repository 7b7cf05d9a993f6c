"""The planning scene built from a detection: typed and measured boxes, marks, words, attach."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iropro_baxter.core.geometry import compose, quat_from_euler
from iropro_baxter.core.planning_scene import (
    TABLE,
    Box,
    PlanningScene,
    PlanningSceneError,
    from_perceived,
    grasp_transform,
    table_box,
)
from iropro_baxter.core.world import Atom, Landmark, Perceived, State


def _perceived() -> Perceived:
    """cube1 on posM under cube2, an unknown box on posB, a ROOF turned 90° on posC."""
    yaw90 = quat_from_euler(0.0, 0.0, math.pi / 2)
    lms = {
        "posM": Landmark("posM", "position", (0.656, -0.02, -0.22), dims=(0.05, 0.05, 0.005)),
        "posB": Landmark("posB", "position", (0.76, -0.01, -0.22), dims=(0.05, 0.05, 0.005)),
        "posC": Landmark("posC", "position", (0.656, 0.25, -0.22), dims=(0.05, 0.05, 0.005)),
        "cube1": Landmark("cube1", "cube", (0.656, -0.02, -0.195), dims=(0.064, 0.069, 0.048)),
        "cube2": Landmark("cube2", "cube", (0.657, -0.02, -0.145), dims=(0.06, 0.06, 0.05)),
        "obj3": Landmark("obj3", "unknown", (0.76, -0.01, -0.17), dims=(0.03, 0.2, 0.1)),
        "roof1": Landmark("roof1", "roof", (0.656, 0.25, -0.195), yaw90, dims=(0.068, 0.041, 0.049)),
    }
    objects = {n: lm.type for n, lm in lms.items()}
    atoms = frozenset(
        {
            Atom("on", ("cube1", "posM")),
            Atom("on", ("cube2", "cube1")),
            Atom("on", ("obj3", "posB")),
            Atom("on", ("roof1", "posC")),
        }
    )
    return Perceived(State(objects, atoms), lms)


def test_typed_objects_get_their_template_box_turned_to_the_measured_footprint() -> None:
    sc = from_perceived(_perceived())
    assert sc.objects["cube1"].dims == (0.066, 0.066, 0.05)
    # the ROOF was measured long along x: the template (0.04 x 0.067) is laid the same way
    assert sc.objects["roof1"].dims == (0.067, 0.04, 0.05)
    assert sc.objects["roof1"].orientation == pytest.approx(quat_from_euler(0.0, 0.0, math.pi / 2))
    assert sc.objects["cube2"].center == (0.657, -0.02, -0.145)


def test_an_unknown_object_blocks_as_its_measured_box_and_positions_are_only_marks() -> None:
    sc = from_perceived(_perceived())
    assert sc.objects["obj3"].dims == (0.03, 0.2, 0.1)
    assert set(sc.positions) == {"posM", "posB", "posC"}
    names = [b.name for b in sc.obstacles()]
    assert names[0] == TABLE and "posM" not in names and set(names[1:]) == {"cube1", "cube2", "obj3", "roof1"}


def test_an_unknown_object_without_a_measured_box_is_an_error_naming_it() -> None:
    p = _perceived()
    lms = dict(p.landmarks)
    lms["obj3"] = Landmark("obj3", "unknown", (0.76, -0.01, -0.17))
    with pytest.raises(PlanningSceneError, match=r"landmarks\['obj3'\]\.dims"):
        from_perceived(Perceived(p.state, lms))


def test_the_table_is_a_box_from_its_top_to_the_floor() -> None:
    t = table_box()
    assert t.top_z == pytest.approx(-0.22)
    assert t.dims[:2] == (0.7, 1.5) and t.center[:2] == (0.75, 0.0)
    assert float(t.corners()[:, 2].min()) == pytest.approx(-0.93)


def test_obstacles_are_described_with_their_support() -> None:
    sc = from_perceived(_perceived())
    assert sc.describe("cube1") == "cube1 on posM"
    assert sc.describe("cube2") == "cube2 on cube1 on posM"
    assert sc.describe(TABLE) == "the table"
    free = PlanningScene(objects={"c": Box("c", "cube", (0.5, 0.1, -0.195), dims=(0.066, 0.066, 0.05))})
    assert free.describe("c") == "c at (0.50, 0.10)"


def test_attach_moves_the_object_with_the_gripper_and_detach_puts_it_back() -> None:
    sc = from_perceived(_perceived())
    ee = ((0.657, -0.02, -0.14), quat_from_euler(math.pi, 0.0, 0.0))
    T = grasp_transform(ee, (sc.objects["cube2"].center, sc.objects["cube2"].orientation))
    held = sc.attach("cube2", "left", T)
    assert "cube2" not in held.objects and held.attached["cube2"].arm == "left"
    assert held.describe("cube2") == "cube2 (held in the left gripper)"
    assert [a.box.name for a in held.held_by("left")] == ["cube2"] and not held.held_by("right")
    assert np.allclose(held.attached_pose("cube2", ee)[0], sc.objects["cube2"].center)
    ee2 = ((0.76, -0.01, 0.0), ee[1])
    where = held.attached_pose("cube2", ee2)
    assert np.allclose(where[0], compose(ee2, T)[0]) and where[0][2] == pytest.approx(-0.005)
    back = held.detach("cube2", where, support="obj3")
    assert back.objects["cube2"].center == pytest.approx(where[0]) and back.describe("cube2") == "cube2 on obj3 on posB"
    assert sc.objects["cube2"].center == (0.657, -0.02, -0.145)  # scenes are values: the first is unchanged


def test_allow_resolves_positions_to_the_table_and_rejects_unknown_names() -> None:
    sc = from_perceived(_perceived())
    assert sc.resolve_allow({"posB", "cube1"}) == frozenset({TABLE, "cube1"})
    with pytest.raises(PlanningSceneError, match="'cueb1' is not in the planning scene"):
        sc.resolve_allow({"cueb1"})


def test_bad_joints_and_arms_are_errors_naming_the_field() -> None:
    sc = PlanningScene()
    with pytest.raises(PlanningSceneError, match="joint e1 = 3.0000 rad is outside its limits"):
        sc.with_joints("left", [0, 0, 0, 3.0, 0, 0, 0])
    with pytest.raises(PlanningSceneError, match="'middle' is not an arm"):
        sc.with_joints("middle", [0] * 7)
    with pytest.raises(PlanningSceneError, match="attach: 'cube9' is not an object"):
        sc.attach("cube9", "left", ((0, 0, 0), (0, 0, 0, 1)))
    assert sc.with_joints("right", [0.1] * 7).joints["right"] == (0.1,) * 7
