"""World model: type hierarchy, atom checks, STRIPS semantics of ground actions, names."""

from __future__ import annotations

import pytest

from iropro_baxter.core.actions.schema import ActionSchema, Parameter
from iropro_baxter.core.domain import Domain, Problem
from iropro_baxter.core.names import NameError_, check_name
from iropro_baxter.core.world import Atom, Literal, State, TypeHierarchy, WorldError, check_atom

T = TypeHierarchy()
MOVE = ActionSchema(
    "move",
    (Parameter("obj", "object"), Parameter("from", "position"), Parameter("to", "position")),
    frozenset({Literal(Atom("on", ("?obj", "?from"))), Literal(Atom("clear", ("?to",)))}),
    frozenset({Atom("on", ("?obj", "?to")), Atom("clear", ("?from",))}),
    frozenset({Atom("on", ("?obj", "?from")), Atom("clear", ("?to",))}),
)


def test_hierarchy() -> None:
    assert T.root == "element"
    assert T.is_a("cube", "object") and T.is_a("cube", "element") and not T.is_a("position", "object")
    assert T.ancestors("roof") == ["roof", "object", "element"]
    with pytest.raises(WorldError, match="parent 'thing' is not a type"):
        TypeHierarchy({"element": None, "cube": "thing"})
    with pytest.raises(WorldError, match="exactly one root"):
        TypeHierarchy({"a": None, "b": None})


def test_check_atom_messages() -> None:
    objs = {"obj1": "cube", "posA": "position"}
    check_atom(Atom("on", ("obj1", "posA")), objs, T)
    with pytest.raises(WorldError, match="unknown predicate 'onn'"):
        check_atom(Atom("onn", ("obj1", "posA")), objs, T)
    with pytest.raises(WorldError, match="needs argument 1 to be a object"):
        check_atom(Atom("on", ("posA", "obj1")), objs, T)
    with pytest.raises(WorldError, match="takes 1 argument"):
        check_atom(Atom("clear", ("posA", "obj1")), objs, T)


def test_ground_apply_strips() -> None:
    s0 = State(
        {"obj1": "cube", "posA": "position", "posB": "position"},
        frozenset({Atom("on", ("obj1", "posA")), Atom("clear", ("posB",))}),
    )
    g = MOVE.ground({"obj": "obj1", "from": "posA", "to": "posB"})
    assert g.applicable(s0)
    s1 = g.apply(s0)
    assert s1.atoms == {Atom("on", ("obj1", "posB")), Atom("clear", ("posA",))}
    assert not g.applicable(s1) and g.unmet(s1)
    assert MOVE.signature() == "move(OBJECT, POSITION, POSITION)"


def test_domain_and_problem_validation() -> None:
    d = Domain("blocks", actions=(MOVE,))
    d.validate()
    with pytest.raises(WorldError, match="used twice"):
        Domain("blocks", actions=(MOVE, MOVE)).validate()
    p = Problem("p1", State({"obj1": "cube", "posA": "position"}), frozenset())
    with pytest.raises(WorldError, match="no goal"):
        p.validate(d)


@pytest.mark.parametrize(
    "bad,why",
    [
        ("", "empty"),
        ("1abc", "start with a letter"),
        ("a b", "' '"),
        ("a/b", "'/'"),
        ("x" * 49, "at most 48"),
        ("define", "reserved"),
        ("(and", "start with a letter"),
        ("Object", "reserved"),
    ],
)
def test_names_rejected_with_reason(bad: str, why: str) -> None:
    with pytest.raises(NameError_, match=why):
        check_name(bad, "action name")


def test_names_accepted() -> None:
    assert check_name("move-vacuum_base2", "x") == "move-vacuum_base2"
