"""The tabletop model: iRoPro's reference numbers, and the on/clear rules at their thresholds."""

from __future__ import annotations

import pytest

from iropro_baxter.core import tabletop
from iropro_baxter.core.tabletop import (
    DEFAULT_POSITIONS,
    MARK_DIMS,
    OBJECT_TYPES,
    ON_RADIUS,
    REST_TOLERANCE,
    TABLE,
    Body,
    on_clear_atoms,
    position_xy,
    support,
)
from iropro_baxter.core.world import Atom

Z = TABLE.top_z
POS = {"p1": (0.6, 0.0), "p2": (0.6, 0.2)}


def on(a: str, b: str) -> Atom:
    return Atom("on", (a, b))


def clear(e: str) -> Atom:
    return Atom("clear", (e,))


def resting(x: float, y: float, h: float = 0.04, gap: float = 0.0, below: float = Z) -> Body:
    """A body of height ``h`` whose bottom is ``gap`` above ``below``."""
    return Body((x, y, below + gap + h / 2), h)


def test_reference_numbers() -> None:
    """iRoPro's B.2 positions and B.3 dims: a change here changes every world, so it is deliberate."""
    assert position_xy() == {
        "posC": (0.656, 0.25),
        "posM": (0.656, -0.02),
        "posA": (0.656, -0.33),
        "posB": (0.76, -0.01),
    }
    assert {n: t.dims for n, t in OBJECT_TYPES.items()} == {
        "BASE": (0.04, 0.11, 0.04),
        "CUBE": (0.066, 0.066, 0.05),
        "ROOF": (0.04, 0.067, 0.05),
    }
    assert [n for n, t in OBJECT_TYPES.items() if t.flat_top] == ["BASE", "CUBE"]
    assert [n for n, t in OBJECT_TYPES.items() if t.thin] == ["ROOF"]
    assert (TABLE.top_z, TABLE.size, TABLE.center_xy) == (-0.22, (0.7, 1.5), (0.75, 0.0))
    assert MARK_DIMS == (0.05, 0.05, 0.005) and (REST_TOLERANCE, ON_RADIUS) == (0.02, 0.07)


def test_rest_tolerance_is_half_the_thinnest_object() -> None:
    """The docstring's reason for 0.02: it can never put an object on the wrong layer."""
    assert REST_TOLERANCE == min(t.dims[2] for t in OBJECT_TYPES.values()) / 2


def test_stackable_on_follows_b5() -> None:
    assert OBJECT_TYPES["BASE"].stackable_on == ("base", "position")
    assert "roof" not in {s for t in OBJECT_TYPES.values() for s in t.stackable_on}  # nothing on a roof
    assert all(t.perception_type == t.name.lower() for t in OBJECT_TYPES.values())


def test_stack_on_positions_and_clear() -> None:
    bodies = {"b": resting(0.6, 0.0), "c": resting(0.6, 0.0, 0.05, below=Z + 0.04), "r": resting(0.61, 0.21)}
    atoms = on_clear_atoms(bodies, POS, Z)
    assert atoms == {on("b", "p1"), on("c", "b"), on("r", "p2"), clear("c"), clear("r")}


@pytest.mark.parametrize("gap,rests", [(0.0, True), (0.019, True), (-0.019, True), (0.021, False), (-0.021, False)])
def test_rest_tolerance_on_the_table(gap: float, rests: bool) -> None:
    bodies = {"a": resting(0.6, 0.0, gap=gap)}
    assert support("a", bodies, POS, Z) == ("p1" if rests else None)


@pytest.mark.parametrize("gap,rests", [(0.0, True), (0.015, True), (-0.015, True), (0.025, False)])
def test_rest_tolerance_on_an_object(gap: float, rests: bool) -> None:
    bodies = {"b": resting(0.6, 0.0), "c": resting(0.6, 0.0, 0.05, gap=gap, below=Z + 0.04)}
    assert support("c", bodies, POS, Z) == ("b" if rests else None)


@pytest.mark.parametrize("dx,expect", [(0.0, "p1"), (0.069, "p1"), (0.071, None)])
def test_on_radius_for_positions(dx: float, expect: str | None) -> None:
    assert support("a", {"a": resting(0.6 + dx, 0.0)}, POS, Z) == expect


def test_on_radius_for_objects_covers_the_end_of_a_base() -> None:
    """A ROOF at the end of a BASE's long side (0.055 m off centre) stands on it."""
    bodies = {"b": resting(0.6, 0.0), "r": resting(0.6, 0.055, 0.05, below=Z + 0.04)}
    assert support("r", bodies, POS, Z) == "b"
    bodies["r"] = resting(0.6, 0.075, 0.05, below=Z + 0.04)
    assert support("r", bodies, POS, Z) is None  # in the air beside it (it would fall)


def test_nearest_support_wins_and_ties_go_to_the_first_name() -> None:
    bodies = {"near": resting(0.6, 0.0), "far": resting(0.6, 0.05), "top": resting(0.6, 0.01, below=Z + 0.04)}
    assert support("top", bodies, POS, Z) == "near"
    tie = {"y": resting(0.6, 0.02), "x": resting(0.6, -0.02), "top": resting(0.6, 0.0, below=Z + 0.04)}
    assert support("top", tie, POS, Z) == "x"
    near_two = {"q2": (0.6, 0.05), "q1": (0.6, -0.05)}
    assert support("a", {"a": resting(0.6, 0.0)}, near_two, Z) == "q1"  # equidistant positions: first name


def test_object_on_a_thin_plate_is_on_the_plate_not_the_table() -> None:
    bodies = {"plate": resting(0.6, 0.0, 0.01), "cube": resting(0.6, 0.0, 0.05, below=Z + 0.01)}
    assert support("cube", bodies, POS, Z) == "plate"


def test_held_object_is_on_nothing_but_still_carries() -> None:
    bodies = {"b": resting(0.6, 0.0, gap=0.005), "c": resting(0.6, 0.0, 0.05, below=Z + 0.045)}
    atoms = on_clear_atoms(bodies, POS, Z, held={"b"})
    assert on("c", "b") in atoms and not any(a.predicate == "on" and a.args[0] == "b" for a in atoms)
    assert clear("p1") in atoms and clear("b") not in atoms


def test_no_positions_and_empty_table() -> None:
    assert support("a", {"a": resting(0.6, 0.0)}, {}, Z) is None
    assert on_clear_atoms({}, POS, Z) == {clear("p1"), clear("p2")}


def test_thresholds_can_be_given() -> None:
    bodies = {"a": resting(0.6 + 0.05, 0.0)}
    assert support("a", bodies, POS, Z, on_radius=0.04) is None
    assert support("a", {"a": resting(0.6, 0.0, gap=0.015)}, POS, Z, rest_tolerance=0.01) is None


def test_default_positions_are_named_once() -> None:
    names = [p.name for p in DEFAULT_POSITIONS]
    assert len(set(names)) == len(names) and tabletop.position_xy(DEFAULT_POSITIONS[:1]) == {"posC": (0.656, 0.25)}
