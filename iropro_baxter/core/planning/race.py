"""Auto mode's optimal and FF searches side by side, with a winner decided by search effort only.

Why: auto used to run optimal A* first under a fixed work budget (≈1 s) and FF after it, so a
task too large for optimal search paid that second every time (towers15: 3.7 s auto vs 2.7 s
ff). Here both run at once (two ``downward`` processes on the two cores) and optimal search may
spend only as much effort as FF needed (:data:`AUTO_RACE_FACTOR` x FF's work, at least
:data:`AUTO_MIN_WORK`, at most :data:`AUTO_OPTIMAL_WORK`): auto costs about the faster of the two.

Why effort and not time: "whichever finishes first" would make the plan depend on the load
(issue 17: hanoi8 gave 255 or 267 steps). The winner here is a function of the two searches'
evaluation counts, which Fast Downward prints and which do not depend on the load
(:func:`decide`); waiting for a count only costs time, never changes the answer.

Work units: an evaluated state costs :data:`BLIND_EVAL_COST` for blind A*, one unit per
operator for LM-cut, :data:`FF_EVAL_COST_PER_OP` per operator for h_FF (measured with
up-fast-downward 1.0.0 on 4-position towers: LM-cut 0.13-0.19 µs, h_FF 0.04-0.05 µs per
operator per evaluated state), so equal work is about equal time.
"""

from __future__ import annotations

import os
import re
import select
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from .codes import MEMORY_CODES, TIMEOUT_CODES, UNSOLVABLE_CODES, FDExitCode, WorkerStatus

#: FF's algorithm (planners.md §8): enforced hill-climbing on h_FF with helpful actions, then
#: FF's own complete fallback, greedy best-first search on h_FF with all actions.
FF_SEARCH = "iterated([ehc(h, preferred=[h]), eager_greedy([h])], continue_on_solve=false)"
#: FF mode's search on larger tasks (see ff_step): greedy best-first search on h_FF with all
#: actions, lazy (a state's h_FF is computed when it is expanded, not when generated). Measured
#: side by side on 4-position towers of 10-20 CUBEs (session 10, plans after
#: :mod:`.shorten`): the same plan lengths as the eager search it replaced at 12-20 CUBEs, 28 vs
#: 44 steps at 10 and 39 vs 66 at 11 CUBEs, where it also took 0.4-0.5 s instead of 1.4-2.6 s;
#: 20 CUBEs 3.6 vs 5.1 s (both 83 steps). With preferred operators plans are longer
#: (towers15: 60-66 vs 46 steps; towers16: 50-156 vs 44); LAMA-first: 109 and 373 steps at 15/20.
FF_FALLBACK = "lazy_greedy([h])"
#: Work units of one blind-A* evaluation (see the module docstring).
BLIND_EVAL_COST = 13
#: Work units per operator of one h_FF evaluation (LM-cut: 1).
FF_EVAL_COST_PER_OP = 0.25
#: Auto's optimal search may use this many times FF's work ...
AUTO_RACE_FACTOR = 1.0
#: ... but at least this much (a paper task's optimal plan costs a few thousand units: auto keeps
#: returning optimal plans there, 4 vs 6 moves on buildmove4) ...
AUTO_MIN_WORK = 300_000
#: ... and never more than this (about 1 s of LM-cut search on the measurement machine).
AUTO_OPTIMAL_WORK = 6_000_000
#: Auto does not try optimal search on a task with more operators than this (decided up front:
#: one LM-cut evaluation then costs ≥ 0.15 ms, and an optimal plan of such a task needs far more
#: evaluations than the budget allows, e.g. 4-position towers of 9+ CUBEs).
AUTO_OPTIMAL_MAX_OPERATORS = 1000
#: Blind A* alone on a state space at most this large (the product of the SAS variables' ranges).
BLIND_MAX_STATES = 2_000_000
#: Above it, blind A* still goes first for this much work (≈7 700 evaluations, ≈20 ms): Hanoi-like
#: stacking has few reachable states (hanoi8: 6 349, found in 82 537 units; LM-cut needs 2 M), while
#: on 4-position towers LM-cut is the one that finishes (towers6: 155 520 units).
BLIND_FIRST_WORK = 100_000
#: FF mode runs EHC first on tasks with at most this many operators (paper tasks: < 200;
#: 4-position towers of 8 CUBEs: 880, where EHC still fails within 0.05 s; of 15: 4590, 3 s).
EHC_MAX_OPERATORS = 1000
#: Auto starts FF's search only when optimal search has not settled the answer by then (a paper
#: task's optimal search ends in milliseconds under the floor: no second process). Only the
#: time auto takes depends on it, never the answer (:func:`decide` reads work counts only).
AUTO_FF_AFTER_S = 0.02
#: Seconds between two heartbeats while searching.
HEARTBEAT_S = 0.2

_EVALUATED = re.compile(rb"(\d+) evaluated\b|Evaluated (\d+) state")


def eval_cost(heuristic: str, operators: int) -> float:
    """Work units of one evaluation with ``heuristic`` on a task with ``operators`` operators."""
    if heuristic == "blind":
        return float(BLIND_EVAL_COST)
    if heuristic == "ff":
        return FF_EVAL_COST_PER_OP * max(1, operators)
    return float(max(1, operators))


def optimal_allowance(ff_work: float | None) -> float:
    """How much work auto's optimal search may use once FF needed ``ff_work`` (None: FF found
    no plan, so optimal search may use the whole :data:`AUTO_OPTIMAL_WORK`)."""
    if ff_work is None:
        return float(AUTO_OPTIMAL_WORK)
    return float(min(AUTO_OPTIMAL_WORK, max(AUTO_MIN_WORK, AUTO_RACE_FACTOR * ff_work)))


@dataclass
class LaneState:
    """What one side of the race has shown so far: ``work`` is exact once ``done``, else a lower bound."""

    work: float = 0.0
    done: bool = False
    status: WorkerStatus | None = None  # once done: PLAN, UNSOLVABLE, BUDGET, TIMEOUT, MEMORY, ERROR


def decide(opt: LaneState, ff: LaneState) -> str | None:
    """The race's winner as soon as it is certain: "optimal", "ff", "unsolvable", "none" (neither
    side can give a plan), or None (wait). Depends only on work counts, never on which finished
    first: optimal wins iff it found a plan with work <= :func:`optimal_allowance` (FF's final work)."""
    if WorkerStatus.UNSOLVABLE in (opt.status, ff.status):
        return "unsolvable"  # a complete search proved it: the truth, whoever says it
    ff_failed = ff.done and ff.status is not WorkerStatus.PLAN
    if opt.done and opt.status is WorkerStatus.PLAN:
        if opt.work <= AUTO_MIN_WORK or ff_failed:
            return "optimal"
        if ff.done:
            return "optimal" if opt.work <= optimal_allowance(ff.work) else "ff"
        if opt.work <= optimal_allowance(ff.work):  # FF's final work is at least what it has shown
            return "optimal"
        return None
    opt_out = (opt.done and opt.status is not WorkerStatus.PLAN) or opt.work > AUTO_OPTIMAL_WORK
    if ff.done and ff.status is WorkerStatus.PLAN and (opt_out or opt.work > optimal_allowance(ff.work)):
        return "ff"
    if opt_out and ff_failed:
        return "none"
    return None


Beat = Callable[[], None]


@dataclass
class Run:
    """One ``downward`` process searching a SAS file; its output is read without blocking and
    its evaluation count (the largest one printed) kept up to date."""

    name: str
    conf: str
    heuristic: str
    proc: subprocess.Popen[bytes]
    plan_file: Path
    operators: int
    t0: float = field(default_factory=time.monotonic)
    evaluated: int = 0
    tail: bytes = b""
    partial: bytes = b""
    eof: bool = False

    @property
    def work(self) -> float:
        return self.evaluated * eval_cost(self.heuristic, self.operators)

    def fileno(self) -> int:
        assert self.proc.stdout is not None
        return self.proc.stdout.fileno()

    def read(self) -> None:
        """Read what is there (call when select says readable)."""
        chunk = os.read(self.fileno(), 1 << 16)
        if not chunk:
            self.eof = True
        lines = (self.partial + chunk).split(b"\n")
        self.partial = b"" if not chunk else lines.pop()
        self.tail = (self.tail + chunk)[-4000:]
        for m in _EVALUATED.finditer(b"\n".join(lines)):
            self.evaluated = max(self.evaluated, int(m.group(1) or m.group(2)))

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()

    def close(self, wait_s: float) -> int | None:
        """Exit code (None: killed or still running after ``wait_s``); releases the pipe."""
        try:
            code: int | None = self.proc.wait(max(0.5, wait_s))
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            code = None
        assert self.proc.stdout is not None
        self.proc.stdout.close()
        return code

    def record(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "search": self.conf,
            "seconds": time.monotonic() - self.t0,
            "evaluated": self.evaluated,
            "work": self.work,
            "log": self.tail.decode(errors="replace"),
        }


def pump(runs: list[Run], until: float, beat: Beat, tick: float = HEARTBEAT_S) -> None:
    """Wait until one of ``runs`` printed something (or ``until``, or ``tick`` s) and read it."""
    live = [r for r in runs if not r.eof]
    left = until - time.monotonic()
    if not live or left <= 0:
        beat()
        return
    ready, _, _ = select.select(live, [], [], min(left, tick))
    beat()
    for r in ready:
        r.read()


def phase_status(code: int | None, plan_file: Path) -> WorkerStatus:
    """A search's status from the ``downward`` exit code (None: killed on its deadline)."""
    if code is None or code in TIMEOUT_CODES:
        return WorkerStatus.TIMEOUT
    if code == FDExitCode.SUCCESS and plan_files(plan_file):
        return WorkerStatus.PLAN
    if code in UNSOLVABLE_CODES:
        return WorkerStatus.UNSOLVABLE
    if code == FDExitCode.SEARCH_UNSOLVED_INCOMPLETE:
        return WorkerStatus.INCOMPLETE  # EHC dead end without fallback: try the next step
    if code in MEMORY_CODES:
        return WorkerStatus.MEMORY
    return WorkerStatus.ERROR


def plan_files(base: Path) -> list[Path]:
    """The plan files of a search, last one last (iterated search numbers its plans)."""
    numbered = sorted(
        base.parent.glob(base.name + ".*"), key=lambda p: int(p.suffix[1:]) if p.suffix[1:].isdigit() else -1
    )
    return ([base] if base.is_file() else []) + numbered


@dataclass
class Step:
    """One search of a lane: a Fast Downward search string, the heuristic that prices its
    evaluations, and the lane's total work after which it is stopped (None: no limit)."""

    name: str
    conf: str
    heuristic: str
    evaluators: list[str] = field(default_factory=list)
    work_limit: float | None = None


def ff_step(operators: int) -> Step:
    """FF mode's search, chosen from the task's size (so the same task always gets the same one):
    EHC with helpful actions then greedy best-first search on h_FF (FF's algorithm) up to
    :data:`EHC_MAX_OPERATORS` operators; beyond, the greedy best-first search alone, because EHC
    fails on every larger task measured and spent most of the time failing (towers15: 3 s of EHC
    before a 0.3 s greedy search that finds the 46-step plan)."""
    conf = FF_SEARCH if operators <= EHC_MAX_OPERATORS else FF_FALLBACK
    return Step("ff", conf, "ff", ["h=ff()"])


def optimal_steps(states: int, cap: float | None) -> list[Step]:
    """Optimal search: blind A* on a tiny state space; otherwise blind A* for
    :data:`BLIND_FIRST_WORK` units (it solves Hanoi-like stacking at a twentieth of LM-cut's
    cost: hanoi8 in 0.05 s vs 0.5 s, although the bound on its states is 10^9), then A* with LM-cut.
    ``cap`` bounds the total work of both."""
    if states <= BLIND_MAX_STATES:
        return [Step("optimal", "astar(blind())", "blind", work_limit=cap)]
    first = BLIND_FIRST_WORK if cap is None else min(cap, BLIND_FIRST_WORK)
    return [
        Step("optimal_blind", "astar(blind())", "blind", work_limit=first),
        Step("optimal", "astar(lmcut())", "lmcut", work_limit=cap),
    ]


Spawn = Callable[[Step, Path], subprocess.Popen[bytes]]


class Lane:
    """Steps run one after the other on one SAS task (a step that ends ``budget`` or
    ``incomplete`` hands over to the next); :attr:`state` is what :func:`decide` sees."""

    def __init__(self, steps: list[Step], sas: Path, operators: int, spawn: Spawn) -> None:
        self.steps, self.sas, self.operators, self.spawn = list(steps), sas, operators, spawn
        self.state = LaneState()
        self.records: list[dict[str, Any]] = []
        self.plan = ""
        self.run: Run | None = None
        self._done_work = 0.0
        self._next()

    def _next(self) -> None:
        step = self.steps.pop(0)
        plan = self.sas.parent / f"plan_{step.name}"
        proc = self.spawn(step, plan)
        self.run = Run(step.name, step.conf, step.heuristic, proc, plan, self.operators)
        self._limit = step.work_limit

    def update(self, deadline: float) -> None:
        """Account for what the running step printed; finish it if it ended or is over its limit."""
        r = self.run
        if r is None or self.state.done:
            return
        work = self._done_work + r.work
        self.state.work = work
        over = self._limit is not None and work > self._limit
        if not (r.eof or over):
            return
        if over:
            r.kill()
        code = r.close(deadline - time.monotonic())
        # the limit is judged on the final count: a search that found its plan just past it is
        # still over it (the same answer whatever the timing)
        status = WorkerStatus.BUDGET if over else phase_status(code, r.plan_file)
        rec = dict(r.record(), status=status, code=None if over else code, work_limit=self._limit)
        if status is WorkerStatus.PLAN:
            self.plan = plan_files(r.plan_file)[-1].read_text()
        self.records.append(rec)
        # a step stopped over its limit is charged its limit: it is noticed only at its next progress
        # line, and how far past the limit that is must not eat the next step's share
        self._done_work = min(work, self._limit) if over and self._limit is not None else work
        self.run = None
        if status in (WorkerStatus.BUDGET, WorkerStatus.INCOMPLETE) and self.steps:
            self._next()
            return
        self.state.done, self.state.status = True, status

    def stop(self, why: str = "stopped") -> None:
        """Kill the running step: ``why`` is "deadline" or "stopped" (the other lane decided)."""
        r = self.run
        if r is not None:
            r.kill()
            r.close(0.5)
            status = WorkerStatus.TIMEOUT if why == "deadline" else why
            self.records.append(dict(r.record(), status=status, code=None, work_limit=self._limit))
            self.run = None


def run_lanes(
    lanes: list[Lane],
    choose: Callable[[], str | None],
    deadline: float,
    beat: Beat,
    tick: Callable[[], float] = lambda: HEARTBEAT_S,
) -> tuple[str | None, float]:
    """Drive ``lanes`` (``choose`` may append to it) until ``choose()`` names an answer or the
    deadline passes (None); the other lanes are killed. Returns (answer, seconds)."""
    t0 = time.monotonic()
    answer: str | None = None
    try:
        while answer is None and time.monotonic() < deadline:
            for lane in lanes:
                lane.update(deadline)
            answer = choose()
            if answer is None:
                pump([lane.run for lane in lanes if lane.run is not None], deadline, beat, tick())
    finally:
        for lane in lanes:
            lane.stop("stopped" if answer is not None else "deadline")
    return answer, time.monotonic() - t0


def race(opt: Lane, start_ff: Callable[[], Lane], deadline: float, beat: Beat) -> tuple[str | None, float, Lane | None]:
    """Auto's race: ``opt`` runs at once, FF (``start_ff()``) only once optimal search has not
    settled it within :data:`AUTO_FF_AFTER_S` or needs FF's count. Returns (answer of
    :func:`decide`, seconds, the FF lane if it was started)."""
    lanes, t0 = [opt], time.monotonic()
    ff: list[Lane] = []

    def choose() -> str | None:
        got = decide(opt.state, ff[0].state if ff else LaneState())
        late = time.monotonic() - t0 >= AUTO_FF_AFTER_S
        if got is None and not ff and (late or opt.state.done or opt.state.work > AUTO_MIN_WORK):
            ff.append(start_ff())
            lanes.append(ff[0])
        return got

    answer, took = run_lanes(lanes, choose, deadline, beat, lambda: HEARTBEAT_S if ff else 0.005)
    return answer, took, ff[0] if ff else None


__all__ = [
    "AUTO_FF_AFTER_S",
    "race",
    "Lane",
    "Step",
    "phase_status",
    "plan_files",
    "run_lanes",
    "AUTO_MIN_WORK",
    "AUTO_OPTIMAL_MAX_OPERATORS",
    "AUTO_OPTIMAL_WORK",
    "AUTO_RACE_FACTOR",
    "BLIND_EVAL_COST",
    "BLIND_FIRST_WORK",
    "BLIND_MAX_STATES",
    "EHC_MAX_OPERATORS",
    "FF_FALLBACK",
    "FF_SEARCH",
    "FF_EVAL_COST_PER_OP",
    "LaneState",
    "Run",
    "decide",
    "eval_cost",
    "ff_step",
    "optimal_steps",
    "optimal_allowance",
    "pump",
]
