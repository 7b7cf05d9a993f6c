"""Bad-input catalogue, planning and perception rows (pure core, no planner process, no ROS).

Planner output garbage is fed to the parser used on Fast Downward's output (``parse_plan``);
problems that can never be planned are refused before any search starts; PDDL text from jsk
clients is read by our reader; malformed PointCloud2 contents go through the perception core.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import badkit as K
import numpy as np
import pytest

from iropro_baxter.core.domain import Domain, Problem
from iropro_baxter.core.pddl import PddlReadError, read_domain, read_problem
from iropro_baxter.core.pddl.plans import PlanParseError, PlanStep, parse_plan
from iropro_baxter.core.perception import Perceiver, PerceptionError
from iropro_baxter.core.perception.cloud import CloudData, Field, make_cloud, unpack_xyzrgb
from iropro_baxter.core.planning.planner import Outcome, Planner
from iropro_baxter.core.planning.validate import validate_plan
from iropro_baxter.core.world import Atom, Literal, State

DOMAIN = Domain("house", K.T, actions=(K.MOVE.schema,))
ACTIONS = {"move-base": "move-base"}
OBJECTS = {o.lower(): o for o in K.OBJS}

PLAN_OUTPUT_ROWS = [
    pytest.param(
        "Segmentation fault (core dumped)\n",
        ["planner output", "'segmentation fault (core dumped)'", "not executed", "another planner mode"],
        id="plan-output-garbage-line",
    ),
    pytest.param(
        "(move-base base1 posa posm\n",
        ["planner output", "not executed", "another planner mode"],
        id="plan-output-unclosed-step",
    ),
    pytest.param(
        "()\n; cost = 1\n", ["planner output", "empty step", "another planner mode"], id="plan-output-empty-step"
    ),
    pytest.param(
        "(fly base1 posa posm)\n",
        ["unknown action 'fly'", "not executed", "another planner mode"],
        id="plan-output-unknown-action",
    ),
    pytest.param(
        "(move-base ghost posa posm)\n", ["unknown object 'ghost'", "not executed"], id="plan-output-unknown-object"
    ),
    pytest.param(
        "ff: found legal plan as follows\nstep    0: \n",
        ["planner output", "empty step"],
        id="plan-output-ff-empty-step",
    ),
]


@pytest.mark.parametrize("text,words", PLAN_OUTPUT_ROWS)
def test_planner_output_garbage(text: str, words: list[str]) -> None:
    K.raises_saying(PlanParseError, lambda: parse_plan(text, ACTIONS, OBJECTS), *words)


PLAN_CHECK_ROWS = [
    pytest.param(
        [PlanStep("move-base", ("base1", "posA"))], ["step 1", "takes 3 arguments", "gives 2"], id="plan-wrong-arity"
    ),
    pytest.param(
        [PlanStep("move-base", ("posA", "base1", "posM"))],
        ["step 1", "?obj must be a base", "posA is a position"],
        id="plan-argument-type-mismatch",
    ),
    pytest.param(
        [PlanStep("move-base", ("base1", "posB", "posM"))],
        ["step 1", "not possible because", "base1 is on posB"],
        id="plan-precondition-unmet",
    ),
]


@pytest.mark.parametrize("steps,words", PLAN_CHECK_ROWS)
def test_invalid_plan_is_refused(steps: list[PlanStep], words: list[str]) -> None:
    check = validate_plan(DOMAIN, K.PROBLEM, steps)
    assert not check.ok and check.failed_step == 0
    K.assert_says("; ".join(check.problems), *words)


def _prob(goals: set[Literal], objects: dict[str, str] | None = None) -> Problem:
    return Problem("p", State(objects or dict(K.OBJS), K.O1.atoms), frozenset(goals))


GOAL = Literal(Atom("on", ("base1", "posM")))
PLANNER_ROWS = [
    pytest.param(
        K.PROBLEM, "fastest", Outcome.ERROR, ["planner mode 'fastest'", "use one of", "auto"], id="planner-unknown-mode"
    ),
    pytest.param(_prob(set()), "auto", Outcome.PDDL_ERROR, ["goals", "add at least one goal"], id="planner-empty-goal"),
    pytest.param(
        _prob({Literal(Atom("on", ("ghost", "posM")))}),
        "auto",
        Outcome.PDDL_ERROR,
        ["goal", "'ghost' is not a known object", "known:"],
        id="planner-goal-unknown-object",
    ),
    pytest.param(
        _prob({GOAL, GOAL.negate()}),
        "auto",
        Outcome.UNSOLVABLE,
        ["can never hold together"],
        id="planner-contradictory-goals",
    ),
    pytest.param(
        _prob({GOAL}, {**K.OBJS, "Base1": "base"}),
        "auto",
        Outcome.PDDL_ERROR,
        ["objects", "differ only in upper/lower case", "rename one"],
        id="planner-names-differ-by-case",
    ),
]


@pytest.mark.parametrize("prob,mode,outcome,words", PLANNER_ROWS)
def test_unplannable_request(prob: Problem, mode: str, outcome: Outcome, words: list[str]) -> None:
    planner = Planner()
    try:
        res = planner.plan(DOMAIN, prob, mode=mode, timeout=5.0)
        assert planner.worker.starts == 0  # refused before any search process was started
    finally:
        planner.close()
    assert res.outcome == outcome and not res.ok and not res.steps
    text = res.message + " " + (res.diagnosis.english() if res.diagnosis else "")
    K.assert_says(text, *words)


DOMAIN_TEXT = """(define (domain d) (:requirements :strips :typing) (:types box - object)
  (:predicates (on ?a - box ?b - box))
  (:action stack :parameters (?a - box ?b - box) :precondition (and) :effect (on ?a ?b)))"""
PDDL_ROWS = [
    pytest.param(DOMAIN_TEXT[:-2], None, ["unclosed '('"], id="pddl-unbalanced-parentheses"),
    pytest.param(
        DOMAIN_TEXT.replace(":action stack", ":durative-action stack"),
        None,
        [":durative-action", "not supported", "strips"],
        id="pddl-durative-action",
    ),
    pytest.param(
        DOMAIN_TEXT.replace("(and)", "(or (on ?a ?b) (on ?b ?a))"),
        None,
        ["'or' is not supported", "conjunction of literals"],
        id="pddl-disjunction",
    ),
    pytest.param(
        DOMAIN_TEXT.replace("(domain d)", "(domain define)"),
        None,
        ["domain name", "reserved", "choose another name"],
        id="pddl-reserved-domain-name",
    ),
    pytest.param(
        DOMAIN_TEXT,
        "(define (problem p) (:domain d) (:objects a b - box) (:init (under a b)) (:goal (on a b)))",
        ["initial state", "unknown predicate 'under'", "use one of"],
        id="pddl-problem-unknown-predicate",
    ),
    pytest.param(
        DOMAIN_TEXT,
        "(define (problem p) (:domain d) (:objects a - box) (:init) (:goal (on a zz)))",
        ["goal", "'zz' is not a known object"],
        id="pddl-problem-goal-unknown-object",
    ),
]


@pytest.mark.parametrize("domain_text,problem_text,words", PDDL_ROWS)
def test_bad_pddl_text(domain_text: str, problem_text: str | None, words: list[str]) -> None:
    def go() -> Any:
        dom = read_domain(domain_text)
        return read_problem(problem_text, dom) if problem_text is not None else dom

    K.raises_saying(PddlReadError, go, *words)


XYZ = [Field("x", 0, 7), Field("y", 4, 7), Field("z", 8, 7)]


def _good(n: int = 4) -> CloudData:
    return make_cloud(np.tile([0.6, 0.0, -0.2], (n, 1)), np.full((n, 3), 200), "base")


def _replace(**kw: Any) -> Callable[[], CloudData]:
    def go() -> CloudData:
        c = _good()
        for k, v in kw.items():
            setattr(c, k, v)
        return c

    return go


CLOUD_ROWS = [
    pytest.param(_replace(width=0, data=b""), ["empty point cloud", "check the cloud topic"], id="cloud-empty"),
    pytest.param(_replace(fields=XYZ[:2]), ["no field(s) ['z']", "need an xyz(rgb) cloud"], id="cloud-missing-z"),
    pytest.param(_replace(data=b"\0" * 20), ["data is 20 bytes", "too short", "row_step"], id="cloud-data-too-short"),
    pytest.param(
        _replace(fields=[Field("x", 0, 11), *XYZ[1:]]),
        ["field 'x'", "unknown datatype 11", "1..8"],
        id="cloud-unknown-datatype",
    ),
    pytest.param(
        _replace(point_step=4, row_step=16),
        ["point_step 4", "field 'y'", "ends at byte 8"],
        id="cloud-point-step-too-small",
    ),
    pytest.param(_replace(width=-4, height=-1), ["width", "height", "must not be negative"], id="cloud-negative-size"),
    pytest.param(
        lambda: make_cloud(np.full((8, 3), np.nan), np.zeros((8, 3)), "base"),
        ["all are nan/inf", "sensor covered"],
        id="cloud-all-nan",
    ),
    pytest.param(
        _replace(frame_id="kinect_optical"),
        ["unknown frame 'kinect_optical'", "camera tf published"],
        id="cloud-unknown-frame",
    ),
]


@pytest.mark.parametrize("make,words", CLOUD_ROWS)
def test_malformed_point_cloud(make: Callable[[], CloudData], words: list[str]) -> None:
    perceiver = Perceiver()
    K.raises_saying(PerceptionError, lambda: perceiver.detect(make(), {}), *words)
    assert perceiver.previous == {}  # no half-detected names remembered


def test_good_cloud_still_unpacks() -> None:
    """The checks above do not refuse a well-formed cloud (the control case, not a catalogue row)."""
    xyz, rgb = unpack_xyzrgb(_good())
    assert xyz.shape == (4, 3) and math.isclose(float(xyz[0, 0]), 0.6, rel_tol=1e-6) and rgb[0, 0] == 200
