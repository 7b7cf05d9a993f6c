"""Auto's optimal-vs-FF race and ff mode's size rule (issue 18 item 4): the winner is decided by
search effort only, so the same task gives the same plan on an idle and on a busy machine.

The unit tests drive :func:`decide` with work counts in both arrival orders (which side finishes
first is the load's business, the answer must not depend on it). The load test plans the race's
two outcomes and the large-task path twice beside 2 busy processes and wants identical plans.
"""

from __future__ import annotations

import subprocess
from typing import Iterator

import pytest
from paper_tasks import cpu_hogs, hanoi, towers

from iropro_baxter.core.planning import Outcome, Planner
from iropro_baxter.core.planning.codes import WorkerStatus
from iropro_baxter.core.planning.race import (
    AUTO_MIN_WORK,
    AUTO_OPTIMAL_WORK,
    EHC_MAX_OPERATORS,
    FF_FALLBACK,
    FF_SEARCH,
    LaneState,
    decide,
    eval_cost,
    ff_step,
    optimal_allowance,
    optimal_steps,
)

PLAN, BUDGET = WorkerStatus.PLAN, WorkerStatus.BUDGET


def done(work: float, status: WorkerStatus = PLAN) -> LaneState:
    return LaneState(work, True, status)


def running(work: float) -> LaneState:
    return LaneState(work, False, None)


def test_allowance_is_ff_work_within_floor_and_cap() -> None:
    assert optimal_allowance(10.0) == AUTO_MIN_WORK
    assert optimal_allowance(2e6) == 2e6
    assert optimal_allowance(1e9) == AUTO_OPTIMAL_WORK
    assert optimal_allowance(None) == AUTO_OPTIMAL_WORK  # FF found nothing: optimal may use the cap


@pytest.mark.parametrize(
    ("opt_work", "ff_work", "winner"),
    [
        (1_000, 5e6, "optimal"),  # cheap optimal plan
        (AUTO_MIN_WORK, 10.0, "optimal"),  # within the floor, however little FF needed
        (2e6, 3e6, "optimal"),  # optimal needed less work than FF
        (2e6, 1e6, "ff"),  # more than FF needed: FF's plan
    ],
)
def test_winner_does_not_depend_on_who_finishes_first(opt_work: float, ff_work: float, winner: str) -> None:
    both = decide(done(opt_work), done(ff_work))
    assert both == winner
    # optimal finished first: decided at once when its work is within reach of what FF shows so far,
    # else it waits for FF (never guesses); FF running past optimal's work decides it as well
    early = decide(done(opt_work), running(min(ff_work, 1.0)))
    assert early in (None, winner)
    assert decide(done(opt_work), running(ff_work)) in (None, winner)
    # FF finished first: optimal still running below the allowance -> wait; above -> FF
    assert decide(running(min(opt_work, optimal_allowance(ff_work)) * 0.5), done(ff_work)) is None
    if winner == "ff":
        assert decide(running(opt_work), done(ff_work)) == "ff"


def test_unsolvable_budget_and_failures() -> None:
    assert decide(done(50.0, WorkerStatus.UNSOLVABLE), running(0.0)) == "unsolvable"
    assert decide(running(0.0), done(50.0, WorkerStatus.UNSOLVABLE)) == "unsolvable"
    assert decide(done(AUTO_OPTIMAL_WORK + 1, BUDGET), done(1e9)) == "ff"  # optimal over its cap
    assert decide(running(AUTO_OPTIMAL_WORK + 1), done(1e9)) == "ff"
    assert decide(running(AUTO_OPTIMAL_WORK + 1), running(1e9)) is None  # FF still searching
    assert decide(done(1e6), done(0.0, WorkerStatus.MEMORY)) == "optimal"  # FF failed: any optimal plan
    assert decide(done(1.0, BUDGET), done(1.0, WorkerStatus.MEMORY)) == "none"


def test_ff_mode_runs_ehc_only_on_small_tasks() -> None:
    assert ff_step(EHC_MAX_OPERATORS).conf == FF_SEARCH
    assert ff_step(EHC_MAX_OPERATORS + 1).conf == FF_FALLBACK
    assert "preferred" not in FF_FALLBACK  # FF's own fallback: all actions (shorter plans, measured)


def test_optimal_tries_blind_first_on_a_large_state_space() -> None:
    assert [s.conf for s in optimal_steps(1000, None)] == ["astar(blind())"]
    big = optimal_steps(10**9, float(AUTO_OPTIMAL_WORK))
    assert [s.conf for s in big] == ["astar(blind())", "astar(lmcut())"]
    assert big[0].work_limit is not None and big[0].work_limit < AUTO_OPTIMAL_WORK == big[1].work_limit
    assert eval_cost("lmcut", 500) == 500 and eval_cost("ff", 500) < 500 and eval_cost("blind", 500) == 13


@pytest.fixture
def two_hogs() -> Iterator[list[subprocess.Popen[bytes]]]:
    with cpu_hogs(2, 0.3) as procs:
        yield procs


CASES = [
    ("hanoi8", "auto", hanoi(8)),
    ("towers6", "auto", towers(6)),
    ("towers8", "auto", towers(8)),
    ("towers9", "ff", towers(9)),
]


def test_same_plan_twice_beside_two_busy_processes(two_hogs: list[subprocess.Popen[bytes]]) -> None:
    runs = []
    for _ in range(2):
        planner = Planner()  # a fresh worker each time
        try:
            got = {}
            for name, mode, task in CASES:
                res = planner.plan(*task, mode, timeout=60.0)
                assert res.outcome is Outcome.PLAN, (name, mode, res.message)
                got[name] = ([str(s) for s in res.steps], res.search)
            runs.append(got)
        finally:
            planner.close()
    assert all(p.poll() is None for p in two_hogs)  # the load was there the whole time
    assert runs[0] == runs[1]
    assert len(runs[0]["hanoi8"][0]) == 255  # the race's optimal side won (blind A*)
    assert len(runs[0]["towers6"][0]) == 9 and runs[0]["towers6"][1] == "astar(lmcut())"  # after blind's share
    assert runs[0]["towers8"][1] == FF_SEARCH  # the race's FF side won (optimal needed more work)
    assert runs[0]["towers9"][1] == FF_FALLBACK  # 1188 operators: no EHC
