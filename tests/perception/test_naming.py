"""Object names across detections: an object keeps its name when it stays, when it is the only
one of its type that moved, and when it moved together with others as one pile."""

from __future__ import annotations

from iropro_baxter.core.perception.state import Placed, assign_names
from iropro_baxter.core.tabletop import OBJECT_TYPES
from iropro_baxter.core.world import Landmark

Q = (0.0, 0.0, 0.0, 1.0)
CUBE = OBJECT_TYPES["CUBE"].dims


def _lm(name: str, xyz: tuple[float, float, float], t: str = "cube") -> Landmark:
    return Landmark(name, t, xyz, Q, CUBE)


def _placed(xyz: tuple[float, float, float], stack: int, level: int, t: str = "cube") -> Placed:
    return Placed(t, xyz, Q, CUBE, stack, level)


def test_a_pile_moved_whole_keeps_its_names() -> None:
    before = {
        "obj1": _lm("obj1", (0.656, 0.25, -0.195)),
        "obj2": _lm("obj2", (0.656, 0.25, -0.145)),
        "obj3": _lm("obj3", (0.657, 0.249, -0.095)),
        "obj4": _lm("obj4", (0.76, -0.01, -0.195)),
    }
    # the pile went 20 cm to -y (a few mm of jitter per level), obj4 stayed
    now = [
        _placed((0.76, -0.011, -0.195), 1, 0),
        _placed((0.657, 0.052, -0.094), 0, 2),
        _placed((0.655, 0.05, -0.195), 0, 0),
        _placed((0.652, 0.051, -0.145), 0, 1),
    ]
    assert assign_names(now, before, 0.02) == ["obj4", "obj3", "obj1", "obj2"]


def test_two_cubes_that_swapped_places_are_not_a_pile() -> None:
    """Two moves at once with different displacements: no rigid group, no unique candidate: new names."""
    before = {"obj1": _lm("obj1", (0.6, 0.2, -0.195)), "obj2": _lm("obj2", (0.6, -0.2, -0.195))}
    now = [_placed((0.6, -0.2, -0.195), 0, 0), _placed((0.6, 0.2, -0.195), 1, 0)]
    names = assign_names(now, before, 0.02)
    assert names == ["obj2", "obj1"]  # each is within 2 cm of where the other was: matched by place


def test_one_moved_cube_among_others_keeps_its_name() -> None:
    before = {
        "obj1": _lm("obj1", (0.6, 0.2, -0.195)),
        "obj2": _lm("obj2", (0.6, -0.2, -0.195)),
        "obj3": _lm("obj3", (0.7, 0.0, -0.195)),
    }
    now = [_placed((0.6, 0.2, -0.195), 0, 0), _placed((0.6, -0.2, -0.145), 1, 1), _placed((0.6, -0.2, -0.195), 1, 0)]
    assert assign_names(now, before, 0.02) == ["obj1", "obj3", "obj2"]


def test_a_pile_and_a_lone_cube_moving_differently() -> None:
    """The rigid group is the one the displacement explains; the other mover is named by type-uniqueness only if unique."""
    before = {
        "obj1": _lm("obj1", (0.656, 0.25, -0.195)),
        "obj2": _lm("obj2", (0.656, 0.25, -0.145)),
        "r1": _lm("r1", (0.76, -0.01, -0.195), "roof"),
    }
    now = [
        _placed((0.656, 0.05, -0.195), 0, 0),
        _placed((0.656, 0.05, -0.145), 0, 1),
        _placed((0.5, -0.2, -0.195), 1, 0, "roof"),
    ]
    assert assign_names(now, before, 0.02) == ["obj1", "obj2", "r1"]
