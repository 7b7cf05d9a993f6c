"""Every generalisation edit and every validation rule, with the message the user sees."""

from __future__ import annotations

import pytest

from iropro_baxter.core.actions import edits as E
from iropro_baxter.core.actions.inference import infer_action
from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program, TaughtAction
from iropro_baxter.core.world import Atom, Literal, State, TypeHierarchy

T = TypeHierarchy()
Q = (1.0, 0.0, 0.0, 0.0)
OBJS = {"base1": "base", "posA": "position", "posB": "position", "posM": "position"}
O1 = State(OBJS, frozenset({Atom("on", ("base1", "posA")), Atom("clear", ("posB",))}))
O2 = State(OBJS, frozenset({Atom("on", ("base1", "posB")), Atom("clear", ("posA",))}))
PROG = Program(
    "right",
    (
        PoseKeyframe("base1", ((0, 0, 0.02), Q)),
        GripperStep(True),
        PoseKeyframe("posB", ((0, 0, 0.05), Q)),
        GripperStep(False),
    ),
)


@pytest.fixture
def move() -> TaughtAction:
    return infer_action("move", O1, O2, T, PROG)


def L(*a: str, positive: bool = True) -> Literal:
    return Literal(Atom(a[0], tuple("?" + x for x in a[1:])), positive)


def refused(fn, match: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(E.EditError, match=match):
        fn()


def test_inferred_action_is_valid(move: TaughtAction) -> None:
    E.validate_action(move, T)
    assert move.schema.signature() == "move(BASE, POSITION, POSITION)"


def test_change_type_generalises_and_refuses_impossible_types(move: TaughtAction) -> None:
    g = E.change_type(move, "obj", "object", T)
    assert g.schema.signature() == "move(OBJECT, POSITION, POSITION)" and move.schema.parameters[0].type == "base"
    refused(lambda: E.change_type(move, "obj", "position", T), "obj can't be a position: A position can't be on")
    refused(lambda: E.change_type(move, "obj", "thing", T), "'thing' is not a type; choose one of")
    refused(lambda: E.change_type(move, "nobody", "object", T), "'nobody' is not a parameter of move")
    assert E.change_type(move, "to", "element", T).schema.parameters[2].type == "element"


def test_add_and_remove_literals(move: TaughtAction) -> None:
    a = E.add_literal(move, "precondition", L("flat", "obj"), T)
    assert L("flat", "obj") in a.schema.preconditions
    a = E.add_literal(a, "effect", L("flat", "obj", positive=False), T)
    assert Atom("flat", ("?obj",)) in a.schema.del_effects
    b = E.remove_literal(a, "precondition", L("flat", "obj"), T)
    assert L("flat", "obj") not in b.schema.preconditions
    refused(lambda: E.remove_literal(b, "precondition", L("flat", "obj"), T), "is not a precondition of move")
    refused(lambda: E.remove_literal(b, "effect", L("thin", "obj"), T), "is not an effect of move")


def test_iropro_validation_messages(move: TaughtAction) -> None:
    pre = "precondition"
    refused(lambda: E.make_literal("on", ["obj"], True, move.schema), "Complete your new predicate before adding it")
    refused(lambda: E.make_literal("above", ["obj", "to"], True, move.schema), "Complete your new predicate")
    refused(lambda: E.add_literal(move, pre, L("on", "from", "to"), T), "A position can't be on something else")
    refused(lambda: E.add_literal(move, pre, L("on", "obj", "obj"), T), "An element can't be set on himself")
    refused(lambda: E.add_literal(move, pre, L("clear", "obj"), T), "This precondition exists already")
    refused(lambda: E.add_literal(move, "effect", L("clear", "from"), T), "This effect exists already")
    refused(lambda: E.add_literal(move, pre, L("on", "obj", "to"), T), "One object can't be on two positions, see :")
    g = E.change_type(move, "to", "object", T)
    g = E.remove_literal(g, pre, L("clear", "to"), T)
    refused(lambda: E.add_literal(g, pre, L("on", "to", "from"), T), "You can't place two objects on one position")
    refused(
        lambda: E.add_literal(move, pre, L("clear", "from"), T),
        "It is not possible to be clear and to have something on it at the same time",
    )
    refused(lambda: E.add_literal(move, pre, L("clear", "to", positive=False), T), "contradict each other")
    refused(lambda: E.add_literal(move, "effect", L("clear", "from", positive=False), T), "already says the opposite")
    refused(lambda: E.add_literal(move, "goal", L("flat", "obj"), T), "use 'precondition' or 'effect'")
    assert E.make_literal("on", ["obj", "?to"], False, move.schema) == L("on", "obj", "to", positive=False)


def test_signature_types_are_checked(move: TaughtAction) -> None:
    # on(object, element): generalising the moved object to ELEMENT would allow a position to be on something
    with pytest.raises(E.EditError, match="on needs argument 1 to be a object, but '\\?obj' is a element"):
        E.change_type(move, "obj", "element", T)
    assert move.schema.parameters[0].type == "base"  # the action itself is left as it was


def test_rename_parameter_updates_schema_and_program(move: TaughtAction) -> None:
    r = E.rename_parameter(move, "to", "dest", T)
    assert [p.name for p in r.schema.parameters] == ["obj", "from", "dest"]
    assert Atom("on", ("?obj", "?dest")) in r.schema.add_effects and r.program.references() == ["obj", "dest"]
    refused(lambda: E.rename_parameter(move, "to", "from", T), "from already exists. Please choose a different name.")
    refused(lambda: E.rename_parameter(move, "to", "2nd", T), "must start with a letter")
    refused(lambda: E.rename_parameter(move, "to", "and", T), "reserved PDDL word")


def test_rename_and_copy_action(move: TaughtAction) -> None:
    assert E.rename_action(move, "carry", ["move", "stack"]).name == "carry"
    assert E.rename_action(move, "MOVE", ["move"]).name == "MOVE"  # same action, new case
    refused(lambda: E.rename_action(move, "Stack", ["move", "stack"]), "Stack already exists. Please choose")
    refused(lambda: E.rename_action(move, "move it", []), "contains ' '")
    c = E.copy_action(move, ["move"])
    assert c.name == "move-copy" and c.program == move.program and c.schema.parameters == move.schema.parameters
    assert E.copy_action(move, ["move", "move-copy"]).name == "move-copy2"


def test_program_reference_must_stay_a_parameter(move: TaughtAction) -> None:
    bad = TaughtAction(move.schema, move.program.rename_references({"obj": "ghost"}))
    assert bad.program.references() == ["ghost", "to"]
    with pytest.raises(E.EditError, match="moves relative to 'ghost', which is not a parameter"):
        E.validate_action(bad, T)


def test_parameters_named_by_type_say_why() -> None:
    """Two objects' supports changed (a second one was pushed): no obj/from/to; the refusal of
    'obj' says why the names are cube1... and what to do, not only which names exist."""
    objs = {"base1": "base", "base2": "base", "posA": "position", "posB": "position", "posM": "position"}
    before = State(objs, frozenset({Atom("on", ("base1", "posA")), Atom("on", ("base2", "posM"))}))
    after = State(objs, frozenset({Atom("on", ("base1", "posB")), Atom("on", ("base2", "posA"))}))
    pushed = infer_action("move", before, after, T, PROG)
    assert "obj" not in {p.name for p in pushed.schema.parameters}
    refused(lambda: E.change_type(pushed, "obj", "object", T), "inference could not tell which one object")
    refused(lambda: E.change_type(move_of(), "nobody", "object", T), r"use one of \['obj', 'from', 'to'\]$")


def move_of() -> TaughtAction:
    return infer_action("move", O1, O2, T, PROG)
