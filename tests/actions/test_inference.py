"""Schema inference from O1/O2, and the ground-truth world's on/clear rules."""

from __future__ import annotations

import pytest
from teachkit_fakes import FakeRobotWorld

from iropro_baxter.core.actions.inference import InferenceError, infer_action, infer_schema
from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program
from iropro_baxter.core.world import Atom, Literal, State, TypeHierarchy
from iropro_testbed.ground_truth_world import perceived_from_truth

T = TypeHierarchy()


def lit(*a: str, positive: bool = True) -> Literal:
    return Literal(Atom(a[0], tuple(a[1:])), positive)


def atoms(*xs: tuple[str, ...]) -> frozenset[Atom]:
    return frozenset(Atom(x[0], tuple(x[1:])) for x in xs)


OBJS = {"base1": "base", "cube1": "cube", "posA": "position", "posB": "position", "posM": "position"}
O1 = State(
    OBJS,
    atoms(("on", "base1", "posA"), ("on", "cube1", "posM"), ("clear", "base1"), ("clear", "cube1"), ("clear", "posB")),
)
O2 = State(
    OBJS,
    atoms(("on", "base1", "posB"), ("on", "cube1", "posM"), ("clear", "base1"), ("clear", "cube1"), ("clear", "posA")),
)


def test_move_gives_full_strips_schema_with_friendly_parameters() -> None:
    s, alias = infer_schema("move", O1, O2, T)
    assert alias == {"base1": "obj", "posA": "from", "posB": "to"}
    assert [(p.name, p.type) for p in s.parameters] == [("obj", "base"), ("from", "position"), ("to", "position")]
    assert s.preconditions == {lit("on", "?obj", "?from"), lit("clear", "?obj"), lit("clear", "?to")}
    assert s.add_effects == atoms(("on", "?obj", "?to"), ("clear", "?from"))
    assert s.del_effects == atoms(("on", "?obj", "?from"), ("clear", "?to"))


def test_implied_clear_literals_when_perception_reports_no_clear() -> None:
    # iRoPro's action perception gave only on(); clear(obj), clear(to), clear(from) are implied
    a = State(OBJS, atoms(("on", "base1", "posA")))
    b = State(OBJS, atoms(("on", "base1", "posB")))
    s, _ = infer_schema("move", a, b, T)
    assert lit("clear", "?obj") in s.preconditions and lit("clear", "?to") in s.preconditions
    assert Atom("clear", ("?from",)) in s.add_effects and Atom("clear", ("?to",)) in s.del_effects


def test_stacking_on_an_object() -> None:
    b = State(
        OBJS,
        atoms(
            ("on", "base1", "cube1"), ("on", "cube1", "posM"), ("clear", "base1"), ("clear", "posA"), ("clear", "posB")
        ),
    )
    s, alias = infer_schema("stack", O1, b, T)
    assert alias["cube1"] == "to"
    assert s.add_effects == atoms(("on", "?obj", "?to"), ("clear", "?from"))
    assert Atom("clear", ("?to",)) in s.del_effects


def test_landmark_constants_become_parameters_and_the_program_uses_them() -> None:
    prog = Program(
        "right",
        (
            PoseKeyframe("base1", ((0, 0, 0.02), (1, 0, 0, 0))),
            GripperStep(True),
            PoseKeyframe("posB", ((0, 0, 0.05), (1, 0, 0, 0))),
            GripperStep(False),
            PoseKeyframe("cube1", ((0, 0, 0.3), (1, 0, 0, 0))),
        ),
    )
    a = infer_action("move", O1, O2, T, prog)
    assert a.program.references() == ["obj", "to", "cube1"]
    assert [p.name for p in a.schema.parameters][-1] == "cube1"


def test_no_change_is_refused_with_advice() -> None:
    with pytest.raises(InferenceError, match="looks the same"):
        infer_schema("move", O1, O1, T)
    with pytest.raises(InferenceError, match="did not report"):
        infer_action("move", O1, O2, T, Program("left", (PoseKeyframe("ghost", ((0, 0, 0), (0, 0, 0, 1))),)))


def test_ground_truth_world_on_clear_and_stacks() -> None:
    w = FakeRobotWorld({"base1": ("base", (0.656, -0.33)), "cube1": ("cube", (0.70, 0.10))})
    w.objects["roof1"] = {
        "type": "ROOF",
        "position": [0.66, -0.33, -0.18 + 0.025],
        "orientation": [0, 0, 0, 1],
        "dims": [0.04, 0.067, 0.05],
    }
    st = perceived_from_truth(w.truth()).state
    assert Atom("on", ("base1", "posA")) in st.atoms and Atom("on", ("roof1", "base1")) in st.atoms
    assert not any(a.predicate == "on" and a.args[0] == "cube1" for a in st.atoms)  # between positions
    assert Atom("clear", ("roof1",)) in st.atoms and Atom("clear", ("base1",)) not in st.atoms
    assert Atom("clear", ("posA",)) not in st.atoms and Atom("clear", ("posB",)) in st.atoms
    assert st.objects["roof1"] == "roof" and st.objects["posM"] == "position"
    w.held["right"] = "roof1"
    st = perceived_from_truth(w.truth()).state
    assert not any(a.predicate == "on" and a.args[0] == "roof1" for a in st.atoms)
