"""Bounded planning requests (issue 17 item 4): timeout and size limits, translation deadline,
and "hung" only for a worker that really stops answering (no heartbeat)."""

from __future__ import annotations

import math
import os
import signal
import time
from typing import Any

import pytest
from paper_tasks import MOVE, hanoi, paper_tasks, scene, tower_goal, towers

from iropro_baxter.core.domain import Problem
from iropro_baxter.core.pddl import to_pddl
from iropro_baxter.core.planning import Outcome, Planner
from iropro_baxter.core.planning.backends import HUNG_AFTER_S
from iropro_baxter.core.planning.limits import (
    MAX_OBJECTS,
    MAX_PDDL_BYTES,
    MAX_TIMEOUT_S,
    PlanRequestError,
    check_timeout,
)
from iropro_baxter.core.planning.worker import BLIND_EVAL_COST, _deadline_s, evaluation_limit, handle

SWAP = paper_tasks()["swap2"]
SWAP_TEXT = to_pddl(SWAP[0], SWAP[1])


def wide(n: int) -> tuple[Any, Problem]:
    """n cubes on n positions → one tower (k = n): FD's translator grounds ≈ n·(2n)² moves."""
    pos = [f"p{i}" for i in range(1, n + 1)]
    init = scene(pos, {p: [(f"c{i}", "cube")] for i, p in enumerate(pos, 1)})
    return MOVE, Problem(f"wide{n}", init, tower_goal("p1", [f"c{i}" for i in range(n, 1, -1)]))


BAD_TIMEOUTS = [
    pytest.param(math.nan, "nan is not a number of seconds", id="timeout-nan"),
    pytest.param(-1.0, "-1 s must be more than 0", id="timeout-negative"),
    pytest.param(0.0, "0 s must be more than 0", id="timeout-zero"),
    pytest.param(math.inf, "inf s is above the maximum of 60 s", id="timeout-inf"),
    pytest.param(-math.inf, "-inf s must be more than 0", id="timeout-minus-inf"),
    pytest.param(1e9, "1e+09 s is above the maximum of 60 s", id="timeout-1e9"),
    pytest.param(MAX_TIMEOUT_S + 0.5, "60.5 s is above the maximum of 60 s", id="timeout-over-the-cap"),
    pytest.param("3", "'3' is not a number of seconds", id="timeout-text"),
    pytest.param(None, "None is not a number of seconds", id="timeout-none"),
    pytest.param(True, "True is not a number of seconds", id="timeout-bool"),
]


@pytest.mark.parametrize("timeout,words", BAD_TIMEOUTS)
def test_bad_timeouts_are_refused_by_name_before_any_worker_starts(timeout: Any, words: str) -> None:
    planner = Planner()
    try:
        for res in (
            planner.plan(SWAP[0], SWAP[1], "auto", timeout),
            planner.plan_text(SWAP_TEXT.domain_text, SWAP_TEXT.problem_text, "ff", timeout),
        ):
            assert res.outcome is Outcome.PDDL_ERROR and not res.ok
            assert res.message.startswith("timeout: ") and words in res.message and "0 < timeout <= 60" in res.message
        assert planner.worker.starts == 0
    finally:
        planner.close()


def test_timeout_limits_are_exact() -> None:
    assert check_timeout(MAX_TIMEOUT_S) == MAX_TIMEOUT_S and check_timeout(1e-3) == 1e-3
    with pytest.raises(PlanRequestError, match="above the maximum of 60 s"):
        check_timeout(math.nextafter(MAX_TIMEOUT_S, math.inf))


def test_the_maximum_timeout_plans(planner: Planner) -> None:
    assert planner.plan(SWAP[0], SWAP[1], "auto", MAX_TIMEOUT_S).outcome is Outcome.PLAN


def test_oversized_text_and_too_many_objects_are_refused() -> None:
    planner = Planner()
    try:
        pad = SWAP_TEXT.problem_text + ";" * (MAX_PDDL_BYTES - len(SWAP_TEXT.problem_text.encode()) + 1)
        res = planner.plan_text(SWAP_TEXT.domain_text, pad)
        assert res.outcome is Outcome.PDDL_ERROR and "problem text" in res.message
        assert f"above the limit of {MAX_PDDL_BYTES} bytes" in res.message
        d, p = towers(MAX_OBJECTS - 3)  # + 4 positions
        res = planner.plan(d, p)
        assert res.outcome is Outcome.PDDL_ERROR and "problem objects" in res.message
        assert f"{MAX_OBJECTS + 1} objects is above the limit of {MAX_OBJECTS}" in res.message
        assert planner.worker.starts == 0
    finally:
        planner.close()


def test_text_exactly_at_the_limit_is_planned(planner: Planner) -> None:
    pad = SWAP_TEXT.problem_text + ";" * (MAX_PDDL_BYTES - len(SWAP_TEXT.problem_text.encode()))
    assert planner.plan_text(SWAP_TEXT.domain_text, pad).outcome is Outcome.PLAN


DEEP = "(not " * 5000 + "(p)" + ")" * 5000
FLAT_DOMAIN = "(define (domain d) (:predicates (p)) (:action a :parameters () :precondition (and) :effect (p)))"
FLAT_PROBLEM = "(define (problem x) (:domain d) (:init) (:goal (p)))"


@pytest.mark.parametrize(
    "domain,problem",
    [
        (FLAT_DOMAIN.replace("(and)", DEEP), FLAT_PROBLEM),
        (FLAT_DOMAIN, FLAT_PROBLEM.replace("(:goal (p))", f"(:goal {DEEP})")),
        (FLAT_DOMAIN, FLAT_PROBLEM.replace("(:init)", f"(:init {DEEP})")),
    ],
    ids=["precondition", "goal", "init"],
)
def test_deep_nesting_is_a_pddl_error_everywhere(planner: Planner, domain: str, problem: str) -> None:
    res = planner.plan_text(domain, problem)  # our reader and Fast Downward's both see it
    assert res.outcome is Outcome.PDDL_ERROR and "nested more than 64 deep" in res.message, res.message
    assert "planner:" in res.message
    assert planner.plan(*SWAP[:2]).outcome is Outcome.PLAN  # the worker survived


def test_slow_translation_is_a_timeout_not_a_hung_worker(planner: Planner) -> None:
    planner.plan(*SWAP[:2])
    starts = planner.worker.starts
    d, p = wide(40)  # ≈ 26 s of grounding (planners.md §4.3)
    t0 = time.monotonic()
    res = planner.plan(d, p, "ff", timeout=1.0)
    assert time.monotonic() - t0 < 2.0
    assert res.outcome is Outcome.TIMEOUT and "translating the problem" in res.message, res.message
    assert "hung" not in res.message
    assert planner.worker.starts == starts + 1  # the worker answered, then exited: replaced at once
    assert planner.plan(*SWAP[:2]).outcome is Outcome.PLAN


def test_long_search_is_a_timeout_and_keeps_the_worker(planner: Planner) -> None:
    planner.plan(*SWAP[:2])
    starts = planner.worker.starts
    res = planner.plan(*towers(10), "optimal", timeout=1.5)  # quick to translate, too long to search
    assert res.outcome is Outcome.TIMEOUT and "no plan found within 1.5 s" in res.message and "hung" not in res.message
    assert planner.worker.starts == starts


def test_hung_worker_is_detected_by_its_heartbeat_and_replaced_at_once() -> None:
    planner = Planner(workers=1)
    try:
        assert planner.plan(*SWAP[:2]).ok
        worker = planner.worker.clients[0]._proc
        assert worker is not None
        os.kill(worker.pid, signal.SIGSTOP)
        t0 = time.monotonic()
        res = planner.plan(*SWAP[:2], timeout=30.0)  # a long timeout: silence decides, not the timeout
        waited = time.monotonic() - t0
        assert res.outcome is Outcome.TIMEOUT and "no heartbeat" in res.message and "hung" in res.message
        assert HUNG_AFTER_S <= waited < HUNG_AFTER_S + 1.5
        assert worker.poll() is not None  # killed, not left stopped
        assert planner.worker.starts == 2  # its replacement was started right away
        t0 = time.monotonic()
        again = planner.plan(*SWAP[:2], timeout=5.0)
        assert again.outcome is Outcome.PLAN and len(again.steps) == 3
    finally:
        planner.close()


def test_a_worker_that_died_while_idle_is_restarted_without_failing_the_request() -> None:
    planner = Planner(workers=1)
    try:
        assert planner.plan(*SWAP[:2]).ok
        worker = planner.worker.clients[0]._proc
        assert worker is not None
        os.kill(worker.pid, signal.SIGKILL)
        worker.wait(5)
        res = planner.plan(*hanoi(3), "optimal", timeout=10.0)
        assert res.outcome is Outcome.PLAN and len(res.steps) == 7
    finally:
        planner.close()


def test_worker_refuses_a_bad_deadline() -> None:
    for bad in (math.nan, math.inf, -1.0, 0.0, 1e9):
        with pytest.raises(ValueError, match="deadline_s"):
            _deadline_s({"deadline_s": bad})
    with pytest.raises(ValueError, match="deadline_s"):
        handle({"domain": FLAT_DOMAIN, "problem": FLAT_PROBLEM, "phases": [], "deadline_s": math.nan})


def test_evaluation_limit_is_work_over_cost_per_evaluation() -> None:
    assert evaluation_limit(None, "lmcut", 500) is None
    assert evaluation_limit(6_000_000, "lmcut", 500) == 12_000
    assert evaluation_limit(6_000_000, "blind", 500) == 6_000_000 // BLIND_EVAL_COST
    assert evaluation_limit(10, "lmcut", 1000) == 1  # never zero
