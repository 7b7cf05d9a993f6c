"""Property: the PDDL reader raises nothing but :class:`PddlReadError`, whatever the text.

Clients of the planner node send PDDL text; any other exception (RecursionError from a deep
``(not (not ...``, TypeError, AssertionError) escaped ``plan_text`` as a crash instead of an
answer saying what is wrong. Texts are drawn from PDDL-like tokens, mutations of a valid
domain, and arbitrary characters.
"""

from __future__ import annotations

import badkit as K
import pytest
from hypothesis import given
from hypothesis import strategies as st

from iropro_baxter.core.pddl.reader import MAX_DEPTH, PddlReadError, read_domain, read_problem

DOMAIN = """(define (domain house)
  (:requirements :strips :typing :negative-preconditions)
  (:types element - object position obj - element base cube - obj)
  (:predicates (on ?o - obj ?p - element) (clear ?e - element) (flat ?o - obj))
  (:action move-base
    :parameters (?obj - base ?from - element ?to - position)
    :precondition (and (on ?obj ?from) (clear ?obj) (clear ?to) (not (= ?from ?to)))
    :effect (and (on ?obj ?to) (clear ?from) (not (on ?obj ?from)) (not (clear ?to)))))"""
PROBLEM = """(define (problem p) (:domain house)
  (:objects base1 - base posa posb - position)
  (:init (on base1 posa) (clear base1) (clear posb) (not (clear posa)))
  (:goal (and (on base1 posb))))"""

TOKENS = [
    "(",
    ")",
    "(",
    ")",
    "define",
    "domain",
    "problem",
    ":domain",
    ":types",
    ":predicates",
    ":action",
    ":parameters",
    ":precondition",
    ":effect",
    ":objects",
    ":init",
    ":goal",
    ":requirements",
    ":constants",
    "and",
    "not",
    "or",
    "=",
    "-",
    "?x",
    "?y",
    "object",
    "element",
    "position",
    "on",
    "clear",
    "house",
    "base1",
    "posa",
    "either",
    "forall",
    ";c\n",
    "\n",
    "é",
    "1",
    "-x",
    "?",
    ":durative-action",
]
pddl_like = st.lists(st.sampled_from(TOKENS), max_size=60).map(" ".join)


@st.composite
def mutated(draw: st.DrawFn, base: str) -> str:
    """``base`` with a few slices deleted, duplicated or replaced by tokens."""
    text = base
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        j = draw(st.integers(i, min(len(text), i + 40)))
        kind = draw(st.sampled_from(["delete", "dup", "token"]))
        text = (
            text[:i] + text[j:]
            if kind == "delete"
            else text[:i] + text[i:j] * 2 + text[j:]
            if kind == "dup"
            else text[:i] + " " + draw(st.sampled_from(TOKENS)) + " " + text[j:]
        )
    return text


texts = st.one_of(
    pddl_like,
    mutated(DOMAIN),
    st.text(max_size=200),
    st.builds(
        lambda n, w: (
            "(define (domain d) (:action a :parameters () :precondition " + w * n + "(clear ?x)" + ")" * n + "))"
        ),
        st.integers(1, 6000),
        st.sampled_from(["(not ", "(and ", "("]),
    ),
)


def _domain():
    return read_domain(DOMAIN)


@given(texts)
def test_read_domain_raises_only_its_own_error(text: str) -> None:
    try:
        read_domain(text)
    except PddlReadError as e:
        assert "\n" not in str(e) and len(str(e)) < 2000, str(e)[:300]


@given(st.one_of(pddl_like, mutated(PROBLEM), st.text(max_size=200)))
def test_read_problem_raises_only_its_own_error(text: str) -> None:
    try:
        read_problem(text, _domain())
    except PddlReadError as e:
        assert "\n" not in str(e) and len(str(e)) < 2000, str(e)[:300]


@pytest.mark.parametrize(
    "wrapper", [pytest.param("(not ", id="pddl-not-nested-5000"), pytest.param("(and ", id="pddl-and-nested-5000")]
)
def test_deep_nesting_is_a_clear_error(wrapper: str) -> None:
    """5,000 nested ``(not`` raised RecursionError out of the reader (and of the planner node)."""
    text = (
        "(define (domain d) (:predicates (clear ?x)) (:action a :parameters (?x) :precondition "
        + wrapper * 5000
        + "(clear ?x)"
        + ")" * 5000
        + "))"
    )
    msg = K.raises_saying(PddlReadError, lambda: read_domain(text), "nested", f"at most {MAX_DEPTH}")
    assert len(msg) < 300


def test_the_valid_texts_are_read() -> None:
    """The control case: the unmutated domain and problem are accepted."""
    d = _domain()
    p = read_problem(PROBLEM, d)
    assert [a.name for a in d.actions] == ["move-base"] and p.name == "p"
