"""PDDL writer/reader/plan parsing: portable types, requirements only when used, name gate,
independent re-parse with the maintained ``pddl`` parser."""

from __future__ import annotations

import pytest
from paper_tasks import MOVE, L, paper_tasks, scene

from iropro_baxter.core.actions.schema import ActionSchema, Parameter
from iropro_baxter.core.domain import Domain, Problem
from iropro_baxter.core.names import NameError_
from iropro_baxter.core.pddl import parse_plan, read_domain, read_problem, to_pddl
from iropro_baxter.core.pddl.check import reparse, summary
from iropro_baxter.core.pddl.plans import PlanParseError, format_ff, format_sas
from iropro_baxter.core.pddl.reader import PddlReadError

TASKS = paper_tasks()


@pytest.mark.parametrize("name", sorted(TASKS))
def test_generated_text_reparses(name: str) -> None:
    d, p, _ = TASKS[name]
    t = to_pddl(d, p)
    s = summary(t.domain_text, t.problem_text)
    assert s["actions"] == sorted(a.name for a in d.actions)
    assert ":negative-preconditions" not in t.domain_text  # no negation used in these domains
    assert "object -" not in t.domain_text.replace("element - object", "")  # never `object - element`
    assert "(not (= ?obj ?to))" in t.domain_text


@pytest.mark.parametrize("name", sorted(TASKS))
def test_reader_roundtrip(name: str) -> None:
    d, p, _ = TASKS[name]
    t = to_pddl(d, p)
    d2 = read_domain(t.domain_text)
    p2 = read_problem(t.problem_text, d2)
    assert {a.name for a in d2.actions} == {a.name for a in d.actions}
    assert len(p2.init.atoms) == len(p.init.atoms) and len(p2.goals) == len(p.goals)
    assert to_pddl(d2, p2).domain_text.count("(:action") == len(d.actions)


def test_negative_preconditions_only_when_used() -> None:
    neg = ActionSchema(
        "touch", (Parameter("x", "cube"),), frozenset({L("flat", "?x", positive=False)}), frozenset(), frozenset()
    )
    d = Domain("neg", actions=(neg,))
    p = Problem("p", scene(["pA"], {"pA": [("c1", "cube")]}), frozenset({L("on", "c1", "pA")}))
    t = to_pddl(d, p)
    assert ":negative-preconditions" in t.domain_text and ":equality" not in t.domain_text
    reparse(t.domain_text, t.problem_text)


def test_iropro_literal_hierarchy_is_read() -> None:
    """iRoPro sends `object - element`; our reader accepts it, the writer renames it."""
    dom = """(define (domain d) (:requirements :typing :strips)
      (:types element position - element object - element cube - object)
      (:predicates (clear ?a - element) (on ?a - object ?b - element))
      (:action move :parameters (?obj - object ?from - position ?to - position)
        :precondition (and (on ?obj ?from) (clear ?to) (not (= ?from ?to)))
        :effect (and (on ?obj ?to) (not (on ?obj ?from)) (clear ?from) (not (clear ?to)))))"""
    prob = """(define (problem p) (:domain d) (:objects obj1 - cube posA posB - position)
      (:init (on obj1 posA) (not(clear posA)) (clear posB)) (:goal (on obj1 posB)))"""
    d = read_domain(dom)
    assert d.types.root == "element" and d.types.parents["object"] == "element"
    p = read_problem(prob, d)
    assert p.init.objects["posA"] == "position"
    t = to_pddl(d, p)
    assert "- item" in t.domain_text
    reparse(t.domain_text, t.problem_text)


@pytest.mark.parametrize(
    "bad",
    [
        "move)",
        "(define (domain d) (:action a :parameters (?x) :precondition (or (p ?x) (q ?x)) :effect (p ?x)))",
        "(define (domain d) (:durative-action a))",
    ],
)
def test_reader_refuses_unsupported(bad: str) -> None:
    with pytest.raises(PddlReadError):
        read_domain(bad)


@pytest.mark.parametrize("name", ["a(b)", "x y", "and", "1obj", "obj;drop"])
def test_names_with_pddl_syntax_are_rejected(name: str) -> None:
    d = Domain("blocks", actions=MOVE.actions)
    p = Problem("p", scene(["pA"], {"pA": [(name, "cube")]}), frozenset({L("clear", "pA")}))
    with pytest.raises(NameError_):
        to_pddl(d, p)


def test_parse_plan_fd_and_ff_formats() -> None:
    acts, objs = {"move": "move"}, {"obj1": "obj1", "pa": "pA", "pc": "pC"}
    fd = "(move obj1 pa pc)\n; cost = 1 (unit cost)\n"
    ff = "ff: found legal plan as follows\n\nstep    0: MOVE OBJ1 PA PC\n\ntime spent: 0.00 seconds\n"
    assert parse_plan(fd, acts, objs) == parse_plan(ff, acts, objs)
    steps = parse_plan(fd, acts, objs)
    assert str(steps[0]) == "(move obj1 pA pC)"
    assert parse_plan(format_sas(steps), acts, objs) == steps
    assert "step    0: MOVE OBJ1 PA PC" in format_ff(steps)
    with pytest.raises(PlanParseError):
        parse_plan("(fly obj1 pa pc)\n", acts, objs)
