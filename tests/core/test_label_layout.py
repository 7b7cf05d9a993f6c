"""The 3-D view's label layout: no two labels overlap on screen, for the shipped scenes and random
ones, in every standard view; the layout is exact (re-projecting the world positions gives the
boxes it planned); bad input is named."""

from __future__ import annotations

import math
import random

import pytest

from iropro_baxter.core.label_layout import (
    DEFAULT_VIEW,
    VIEWS,
    LayoutError,
    View,
    label_size,
    layout_labels,
    overlaps,
    screen_boxes,
)
from iropro_baxter.core.scene_model import SceneObject
from iropro_baxter.core.tabletop import DEFAULT_POSITIONS, MARK_DIMS, OBJECT_TYPES, TABLE

Z = TABLE.top_z


def _marks() -> list[SceneObject]:
    return [
        SceneObject(p.name, "position", (p.x, p.y, Z + MARK_DIMS[2] / 2), (0, 0, 0, 1), MARK_DIMS, "mark")
        for p in DEFAULT_POSITIONS
    ]


def _obj(name: str, typ: str, x: float, y: float, bottom: float = Z) -> SceneObject:
    t = OBJECT_TYPES[typ.upper()]
    return SceneObject(name, typ, (x, y, bottom + t.dims[2] / 2), (0, 0, 0, 1), t.dims, t.shape)


def _at(pos: str) -> tuple[float, float]:
    p = next(p for p in DEFAULT_POSITIONS if p.name == pos)
    return p.x, p.y


def _anchors(objects: list[SceneObject]) -> dict[str, tuple[tuple[float, float, float], str]]:
    return {o.name: (o.top, o.label()) for o in objects}


def _overlapping(placements, view: View) -> list[tuple[str, str]]:  # type: ignore[no-untyped-def]
    boxes = screen_boxes(placements, view)
    names = sorted(boxes)
    return [(a, b) for i, a in enumerate(names) for b in names[i + 1 :] if overlaps(boxes[a], boxes[b])]


#: The scenes a user meets first: the marks alone (before any detection), the GUI study scene
#: (base1 on posA, roof1 on posC), issue 16's crowded corner (obj3 on posA, something on posB
#: in front of posM) and a tower on posM.
SCENES = {
    "marks only": _marks(),
    "study": _marks() + [_obj("base1", "base", *_at("posA")), _obj("roof1", "roof", *_at("posC"))],
    "issue 16": _marks()
    + [
        _obj("obj3", "base", *_at("posA")),
        _obj("cube1", "cube", *_at("posB")),
        _obj("roof1", "roof", *_at("posM")),
        _obj("base2", "base", *_at("posC")),
    ],
    "tower": _marks()
    + [
        _obj("base1", "base", *_at("posM")),
        _obj("cube1", "cube", *_at("posM"), bottom=Z + 0.04),
        _obj("roof1", "roof", *_at("posM"), bottom=Z + 0.09),
    ],
}


@pytest.mark.parametrize("scene", sorted(SCENES))
@pytest.mark.parametrize("view", sorted(VIEWS))
def test_no_two_labels_overlap_in_the_shipped_scenes(scene: str, view: str) -> None:
    objects = SCENES[scene]
    placements = layout_labels(_anchors(objects), VIEWS[view])
    assert set(placements) == {o.name for o in objects}
    assert _overlapping(placements, VIEWS[view]) == []


def test_without_a_neighbour_a_label_sits_right_above_its_object() -> None:
    o = _obj("cube1", "cube", 0.7, 0.1)
    pl = layout_labels(_anchors([o]))["cube1"]
    assert not pl.moved and pl.text == "cube1 (CUBE)"
    u, v, _ = DEFAULT_VIEW.project(o.top)
    assert pl.box[1] > v and math.isclose((pl.box[0] + pl.box[2]) / 2, u, abs_tol=1e-9)


def test_the_layout_is_exact_and_labels_never_go_below_their_object() -> None:
    objects = SCENES["issue 16"]
    for view in VIEWS.values():
        placements = layout_labels(_anchors(objects), view)
        again = screen_boxes(placements, view)
        for n, pl in placements.items():
            assert all(math.isclose(a, b, abs_tol=1e-9) for a, b in zip(pl.box, again[n])), (view.name, n)
            assert pl.box[1] >= view.project(pl.anchor)[1] - 1e-9  # the label is above its anchor


def test_the_crowded_corner_moves_labels_apart_with_leaders() -> None:
    """posB lies in front of posM and both carry objects: without the layout their labels overlap."""
    objects = SCENES["issue 16"]
    naive = {
        n: (lambda u, v, w, h: (u - w / 2, v, u + w / 2, v + h))(*DEFAULT_VIEW.project(a)[:2], *label_size(t))
        for n, (a, t) in _anchors(objects).items()
    }
    names = sorted(naive)
    assert any(overlaps(naive[a], naive[b]) for i, a in enumerate(names) for b in names[i + 1 :])
    placements = layout_labels(_anchors(objects))
    assert _overlapping(placements, DEFAULT_VIEW) == []
    assert sum(p.moved for p in placements.values()) >= 2


@pytest.mark.parametrize("seed", range(60))
def test_random_tables_never_overlap(seed: int) -> None:
    rng = random.Random(seed)
    (cx, cy), (sx, sy) = TABLE.center_xy, TABLE.size
    objects = _marks()
    for k in range(rng.randint(1, 9)):
        typ = rng.choice(("base", "cube", "roof"))
        x, y = cx + rng.uniform(-sx / 2.5, sx / 2.5), cy + rng.uniform(-sy / 3, sy / 3)
        if objects and rng.random() < 0.3:  # sometimes on top of another one
            below = rng.choice(objects)
            x, y = below.center[0], below.center[1]
            objects.append(_obj(f"{typ}{k}", typ, x, y, bottom=below.top[2]))
        else:
            objects.append(_obj(f"{typ}{k}", typ, x, y))
    for view in VIEWS.values():
        assert _overlapping(layout_labels(_anchors(objects), view), view) == [], (seed, view.name)


def test_twelve_labels_on_one_point_still_do_not_overlap() -> None:
    anchors = {f"cube{i}": ((0.7, 0.0, Z + 0.05), f"cube{i} (CUBE)") for i in range(12)}
    assert _overlapping(layout_labels(anchors), DEFAULT_VIEW) == []


def test_bad_input_is_named() -> None:
    with pytest.raises(LayoutError, match=r"anchors\['cube1'\]: expected a finite point"):
        layout_labels({"cube1": ((0.7, float("nan"), 0.0), "cube1")})
    with pytest.raises(LayoutError, match="position and look_at coincide"):
        View("bad", (1.0, 0.0, 0.0), (1.0, 0.0, 0.0)).axes()
    with pytest.raises(LayoutError, match="behind the camera"):
        DEFAULT_VIEW.project((5.0, 0.0, 0.0))


def test_the_default_view_is_the_users_side_with_the_positions_in_the_middle() -> None:
    """Opposite the robot (which stands at the origin), every marked position well inside a
    4:3 canvas (the GUI's side panel takes the rest of a wide window), the far edge in view."""
    v = DEFAULT_VIEW
    assert v.position[0] > TABLE.center_xy[0] + TABLE.size[0] / 2
    for p in DEFAULT_POSITIONS:
        u, w, _ = v.project((p.x, p.y, Z))
        assert abs(u) < 0.5 * 4 / 3 * 0.6 and abs(w) < 0.3, (p.name, u, w)
    far_edge = v.project((TABLE.center_xy[0] - TABLE.size[0] / 2, TABLE.center_xy[1], Z))
    assert abs(far_edge[1]) < 0.45
    # the robot's left (+y) is on the screen's right, as the user standing there sees it
    assert v.project((0.7, 0.5, Z))[0] > v.project((0.7, -0.5, Z))[0]
