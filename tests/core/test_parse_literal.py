"""The one literal reader (core/world.parse_literal): the forms it takes and the messages it gives."""

from __future__ import annotations

import pytest

from iropro_baxter.core.errors import IroproInputError
from iropro_baxter.core.names import NameError_
from iropro_baxter.core.world import DEFAULT_PREDICATES, Atom, Literal, WorldError, parse_literal


def L(p: str, *args: str, positive: bool = True) -> Literal:
    return Literal(Atom(p, args), positive)


@pytest.mark.parametrize(
    "text,want",
    [
        ("on c2 c1", L("on", "c2", "c1")),
        ("not clear ?to", L("clear", "?to", positive=False)),
        ("(on c2 c1)", L("on", "c2", "c1")),
        ("(not (clear ?to))", L("clear", "?to", positive=False)),
        ("  ( on   base1 posB )  ", L("on", "base1", "posB")),
        ("(not(on a b))", L("on", "a", "b", positive=False)),
        ("not (clear posA)", L("clear", "posA", positive=False)),
        ("thin roof1", L("thin", "roof1")),
    ],
)
def test_valid_forms(text: str, want: Literal) -> None:
    assert parse_literal(text, "goal", DEFAULT_PREDICATES) == want


def test_round_trip_of_the_pddl_text() -> None:
    """str(Literal) is PDDL text, and reads back to the same literal (Fix.literal in diagnosis_json)."""
    for lit in (L("on", "?obj", "?to"), L("clear", "posA", positive=False), L("stackable", "cube1", "roof1")):
        assert parse_literal(str(lit)) == lit


def test_without_predicates_only_the_syntax_is_checked() -> None:
    """A domain may have its own predicates: the executor node's goals are checked by the planner."""
    assert parse_literal("(handempty)") == L("handempty")
    assert parse_literal("(holds robot1 cube1)") == L("holds", "robot1", "cube1")


@pytest.mark.parametrize(
    "text",
    [
        "",
        "   ",
        "not",
        "(on a b",
        "on a b)",
        "on base1 (posB)",
        "((on a b))",
        "(not clear a)",
        "(not (on a b) x)",
        "on b1 pos/B",
        "on ?a? b",
        "1on a b",
        "(on a (b))",
        "not not on a b",
    ],
)
def test_malformed_text_says_how_to_write_it(text: str) -> None:
    with pytest.raises(WorldError) as e:
        parse_literal(text, "operations[1].solve.goals[0]", DEFAULT_PREDICATES)
    msg = str(e.value)
    assert msg.startswith("operations[1].solve.goals[0]: ") and f"{text!r} is not a condition" in msg, msg
    assert "'on obj1 posA'" in msg and "(not (clear posB))" in msg, msg  # the fix: both forms, by example


def test_unknown_predicate_and_wrong_arity_name_the_choices() -> None:
    with pytest.raises(
        WorldError,
        match=r"^goals\[0\]: unknown predicate 'onn'; use one of \['clear', 'flat', "
        r"'on', 'stackable', 'thin'\]$",
    ):
        parse_literal("onn b1 posB", "goals[0]", DEFAULT_PREDICATES)
    with pytest.raises(WorldError, match=r"^goals\[0\]: on takes 2 argument\(s\), got 1 in 'on b1'$"):
        parse_literal("on b1", "goals[0]", DEFAULT_PREDICATES)
    with pytest.raises(WorldError, match=r"clear takes 1 argument\(s\), got 2"):
        parse_literal("(not (clear a b))", "goal", DEFAULT_PREDICATES)


def test_bad_argument_names_are_name_errors_naming_the_argument() -> None:
    with pytest.raises(NameError_, match=r"^goal argument 2: 'and' is a reserved PDDL word"):
        parse_literal("on b1 and", "goal")
    with pytest.raises(NameError_, match=r"^goal argument 1: .* use at most 48"):
        parse_literal("clear " + "x" * 60, "goal")


def test_non_text_is_refused() -> None:
    with pytest.raises(WorldError, match=r"^goals\[2\]: write a condition as text, got int; "):
        parse_literal(5, "goals[2]")


def test_errors_are_user_input_errors() -> None:
    """The GUI and the nodes show these messages as they are (not as internal errors)."""
    for text in ("", "onn a b"):
        with pytest.raises(IroproInputError):
            parse_literal(text, "goal", DEFAULT_PREDICATES)
