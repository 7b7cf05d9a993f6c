"""Goals by arranging the scene (snapping -> facts) and the plan preview's ghost frames (plan ->
where every object is after each step), and what the 3-D view draws of a detection."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iropro_baxter.core.arrange import ArrangeError, drop, goal_atoms, supports_of
from iropro_baxter.core.geometry import compose, top_down
from iropro_baxter.core.plan_preview import PreviewError, between, carry_point, effect_frames, frame_at
from iropro_baxter.core.planning_scene import from_perceived, grasp_transform
from iropro_baxter.core.scene_model import SceneObject, roof_mesh, scene_objects
from iropro_baxter.core.tabletop import DEFAULT_POSITIONS, MARK_DIMS, OBJECT_TYPES, TABLE
from iropro_baxter.core.world import Atom, Landmark, Perceived, State

Z = TABLE.top_z
XY = {p.name: (p.x, p.y) for p in DEFAULT_POSITIONS}


def _obj(name: str, typ: str, at: str | tuple[float, float], bottom: float = Z) -> SceneObject:
    t = OBJECT_TYPES[typ.upper()]
    x, y = XY[at] if isinstance(at, str) else at
    return SceneObject(name, typ, (x, y, bottom + t.dims[2] / 2), (0, 0, 0, 1), t.dims, t.shape)


def _scene(*objs: SceneObject) -> dict[str, SceneObject]:
    marks = {
        n: SceneObject(n, "position", (x, y, Z + MARK_DIMS[2] / 2), (0, 0, 0, 1), MARK_DIMS, "mark")
        for n, (x, y) in XY.items()
    }
    return {**marks, **{o.name: o for o in objs}}


def _state(objects: dict[str, str], *facts: tuple[str, str]) -> State:
    return State(objects, frozenset(Atom("on", f) for f in facts))


# ---------------------------------------------------------------- arranging
def test_a_drop_near_a_position_snaps_onto_it_and_says_the_goal() -> None:
    start = _scene(_obj("base1", "base", "posA"), _obj("cube1", "cube", "posC"))
    now, d = drop(start, "base1", (XY["posB"][0] + 0.03, XY["posB"][1] - 0.02), Z)
    assert d.support == "posB" and d.message == "base1 is on posB" and not d.put_back
    assert now["base1"].center[:2] == XY["posB"] and math.isclose(now["base1"].center[2], Z + 0.02)
    assert goal_atoms(start, now, Z) == [Atom("on", ("base1", "posB"))]


def test_a_drop_on_an_occupied_position_goes_on_top_of_its_stack() -> None:
    start = _scene(_obj("base1", "base", "posA"), _obj("cube1", "cube", "posC"))
    now, d = drop(start, "cube1", XY["posA"], Z)  # nearest is posA (or base1 on it): the stack's top
    assert d.support == "base1"
    assert math.isclose(now["cube1"].center[2], Z + 0.04 + 0.025)
    assert goal_atoms(start, now, Z) == [Atom("on", ("cube1", "base1"))]
    now2, d2 = drop(now, "base1", XY["posM"], Z)  # the base carries the cube along
    assert d2.support == "posM" and now2["cube1"].center[:2] == pytest.approx(XY["posM"])
    assert supports_of(now2, Z)["cube1"] == "base1"
    assert goal_atoms(start, now2, Z) == [Atom("on", ("base1", "posM")), Atom("on", ("cube1", "base1"))]


def test_a_drop_far_from_everything_lands_on_the_table_and_adds_no_goal() -> None:
    start = _scene(_obj("base1", "base", "posA"))
    now, d = drop(start, "base1", (1.0, 0.5), Z)
    assert d.support is None and "on no position" in d.message
    assert now["base1"].center[:2] == (1.0, 0.5) and goal_atoms(start, now, Z) == []


def test_a_support_the_stackable_facts_forbid_puts_the_object_back() -> None:
    start = _scene(_obj("base1", "base", "posA"), _obj("roof1", "roof", "posC"))
    never_on_roof = lambda what, on: on != "roof1"  # noqa: E731
    now, d = drop(start, "base1", XY["posC"], Z, stackable=never_on_roof)
    assert d.put_back and d.support is None and "cannot be stacked on roof1 (ROOF)" in d.message
    assert now == start and goal_atoms(start, now, Z) == []


def test_putting_an_object_back_where_it_was_says_nothing() -> None:
    start = _scene(_obj("base1", "base", "posA"))
    now, d = drop(start, "base1", (XY["posA"][0] + 0.02, XY["posA"][1]), Z)
    assert d.support == "posA" and goal_atoms(start, now, Z) == []


def test_bad_drops_are_named() -> None:
    start = _scene(_obj("base1", "base", "posA"))
    with pytest.raises(ArrangeError, match="'posA' is not an object"):
        drop(start, "posA", (0.7, 0.0), Z)
    with pytest.raises(ArrangeError, match="xy: expected a finite"):
        drop(start, "base1", (float("inf"), 0.0), Z)


# ---------------------------------------------------------------- preview frames
def test_ghost_frames_follow_the_plans_effects_step_by_step() -> None:
    objs = list(_scene(_obj("base1", "base", "posA"), _obj("cube1", "cube", "posC")).values())
    types = {"base1": "base", "cube1": "cube", **{n: "position" for n in XY}}
    s0 = _state(types, ("base1", "posA"), ("cube1", "posC"))
    s1 = _state(types, ("base1", "posB"), ("cube1", "posC"))
    s2 = _state(types, ("base1", "posB"), ("cube1", "base1"))
    frames = effect_frames(objs, [s0, s1, s2], ["move(base1, posA, posB)", "stack(cube1, posC, base1)"], Z)
    assert [f.text for f in frames] == [
        "Before the plan (2 steps)",
        "Step 1 of 2: move(base1, posA, posB)",
        "Step 2 of 2: stack(cube1, posC, base1)",
    ]
    assert [f.moved for f in frames] == [(), ("base1",), ("cube1",)]
    b1 = frames[1].by_name()["base1"]
    assert b1.center[:2] == XY["posB"] and math.isclose(b1.center[2], Z + 0.02)
    c2 = frames[2].by_name()["cube1"]
    assert c2.center[:2] == XY["posB"] and math.isclose(c2.center[2], Z + 0.04 + 0.025)
    assert frames[2].by_name()["base1"] == b1  # not touched by step 2
    assert frame_at(frames, 0) == list(frames[0].objects) and frame_at(frames, 2) == list(frames[2].objects)


def test_what_rests_on_a_moved_object_moves_with_it() -> None:
    objs = list(_scene(_obj("base1", "base", "posA"), _obj("cube1", "cube", "posA", bottom=Z + 0.04)).values())
    types = {"base1": "base", "cube1": "cube", **{n: "position" for n in XY}}
    s0 = _state(types, ("base1", "posA"), ("cube1", "base1"))
    s1 = _state(types, ("base1", "posM"), ("cube1", "base1"))
    f = effect_frames(objs, [s0, s1], ["move(base1, posA, posM)"], Z)[1]
    assert set(f.moved) == {"base1", "cube1"} and f.by_name()["cube1"].center[:2] == XY["posM"]


def test_a_carried_ghost_goes_up_across_and_down() -> None:
    a, b = (0.6, -0.3, -0.2), (0.8, 0.2, -0.15)
    assert carry_point(a, b, 0.0) == a and carry_point(a, b, 1.0) == b
    top = max(a[2], b[2]) + 0.12
    mid = carry_point(a, b, 0.5)
    assert math.isclose(mid[2], top) and mid[0] == pytest.approx(0.7)
    zs = [carry_point(a, b, t)[2] for t in np.linspace(0, 1 / 3, 10)]
    assert zs == sorted(zs)
    objs = list(_scene(_obj("base1", "base", "posA")).values())
    types = {"base1": "base", **{n: "position" for n in XY}}
    frames = effect_frames(objs, [_state(types, ("base1", "posA")), _state(types, ("base1", "posB"))], ["m"], Z)
    half = {o.name: o for o in between(frames[0], frames[1], 0.5)}
    assert half["base1"].center[2] > frames[1].by_name()["base1"].center[2] + 0.1
    assert half["posA"] == frames[0].by_name()["posA"]


def test_preview_input_errors_are_named() -> None:
    objs = list(_scene(_obj("base1", "base", "posA"), _obj("cube1", "cube", "posC")).values())
    types = {"base1": "base", "cube1": "cube", **{n: "position" for n in XY}}
    s0 = _state(types, ("base1", "posA"))
    with pytest.raises(PreviewError, match="labels: 0 step labels for 1 steps"):
        effect_frames(objs, [s0, s0], [], Z)
    loop = _state(types, ("base1", "cube1"), ("cube1", "base1"))
    with pytest.raises(PreviewError, match="cycle of 'on' facts"):
        effect_frames(objs, [s0, loop], ["x"], Z)


# ---------------------------------------------------------------- what the view draws
def _perceived() -> Perceived:
    lms = {
        "posA": Landmark("posA", "position", (*XY["posA"], Z + 0.0025), dims=MARK_DIMS),
        "cube1": Landmark("cube1", "cube", (*XY["posA"], Z + 0.025), dims=(0.07, 0.065, 0.05)),
        "roof1": Landmark("roof1", "roof", (*XY["posC"], Z + 0.025), dims=(0.07, 0.04, 0.05)),
        "thing": Landmark("thing", "unknown", (0.9, 0.3, Z + 0.03), dims=(0.03, 0.02, 0.06)),
    }
    return Perceived(State({n: lm.type for n, lm in lms.items()}, frozenset()), lms)


def test_objects_are_drawn_as_their_typed_shapes_and_labelled_as_the_panels_name_them() -> None:
    drawn = {o.name: o for o in scene_objects(_perceived().landmarks)}
    assert drawn["posA"].shape == "mark" and drawn["posA"].label() == "posA"
    assert drawn["cube1"].dims == (0.066, 0.066, 0.05) and drawn["cube1"].label() == "cube1 (CUBE)"
    assert drawn["roof1"].shape == "roof" and drawn["roof1"].dims == (0.067, 0.04, 0.05)  # turned to its footprint
    assert drawn["thing"].shape == "box" and drawn["thing"].dims == (0.03, 0.02, 0.06)  # as measured


def test_a_held_object_is_drawn_in_the_gripper_and_not_where_it_was() -> None:
    p = _perceived()
    sc = from_perceived(p)
    ee = ((XY["posA"][0], XY["posA"][1], Z + 0.04), top_down(0.0))
    obj = (p.landmarks["cube1"].position, (0.0, 0.0, 0.0, 1.0))
    sc = sc.attach("cube1", "right", grasp_transform(ee, obj))
    ee_later = ((0.7, 0.1, Z + 0.2), top_down(0.3))
    drawn = {o.name: o for o in scene_objects(p.landmarks, sc, {"right": ee_later})}
    want = compose(ee_later, sc.attached["cube1"].T_ee_obj)
    assert drawn["cube1"].held_by == "right" and drawn["cube1"].label() == "cube1 (CUBE) held"
    assert np.allclose(drawn["cube1"].center, want[0]) and np.allclose(drawn["cube1"].orientation, want[1])
    assert "cube1" not in {o.name for o in scene_objects(p.landmarks, sc, {})}  # pose unknown: not drawn stale
    moved = sc.detach("cube1", ((XY["posC"][0], XY["posC"][1], Z + 0.075), (0, 0, 0, 1)), "roof1")
    assert {o.name: o for o in scene_objects(p.landmarks, moved)}["cube1"].center[:2] == XY["posC"]


@pytest.mark.parametrize("dims", [(0.04, 0.067, 0.05), (0.067, 0.04, 0.05)])
def test_the_roof_prism_fills_its_box_with_the_ridge_along_the_long_side(dims: tuple[float, float, float]) -> None:
    v, f = roof_mesh(dims)
    assert v.shape == (10, 3) and f.shape == (16, 3)
    assert np.allclose(v.max(axis=0) - v.min(axis=0), dims, atol=1e-6)
    ridge = v[np.isclose(v[:, 2], dims[2] / 2)]
    long_axis = int(np.argmax(dims[:2]))
    assert np.ptp(ridge[:, long_axis]) == pytest.approx(max(dims[:2]), abs=1e-6)
    assert np.ptp(ridge[:, 1 - long_axis]) == pytest.approx(0.0, abs=1e-6)
    c = v.mean(axis=0)
    for i, j, k in f:  # every face wound outwards
        n = np.cross(v[j] - v[i], v[k] - v[i])
        assert float(n @ ((v[i] + v[j] + v[k]) / 3 - c)) > 0
