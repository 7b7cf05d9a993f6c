"""The planning entry point: checks, PDDL, backend, plan validation and diagnosis in one call.

Why one facade: the ROS node, the GUI and the executor all need the same distinct outcomes
(iRoPro reported a trivially true goal, a syntax error and an unsolvable task all as "no
plan"), and no plan may leave here without STRIPS and physical validation.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from enum import StrEnum

from ..domain import Domain, Problem
from ..names import NameError_
from ..pddl.plans import PlanParseError, PlanStep, parse_plan
from ..pddl.reader import PddlReadError, read_domain, read_problem
from ..pddl.writer import PddlTask, to_pddl
from ..world import WorldError
from . import backends
from .codes import WorkerStatus
from .diagnosis import Diagnosis, Finding, diagnose, diagnose_invalid_plan, goal_problems
from .limits import PlanRequestError, check_objects, check_text, check_timeout
from .pool import WorkerPool
from .shorten import shorten
from .validate import PlanCheck, validate_plan


class Outcome(StrEnum):
    """What one planning call ended with; the values are the ROS ``outcome`` field's words."""

    PLAN = "plan"
    GOAL_TRUE = "goal_already_true"  # empty plan
    UNSOLVABLE = "unsolvable"  # proven: no plan exists
    TIMEOUT = "timeout"
    PDDL_ERROR = "pddl_error"  # bad names/types/syntax; message says where
    INVALID_PLAN = "invalid_plan"  # the planner's plan failed our validation (never executed)
    CANCELLED = "cancelled"
    ERROR = "error"


@dataclass
class PlanResult:
    outcome: Outcome
    steps: list[PlanStep] = field(default_factory=list)
    message: str = ""
    diagnosis: Diagnosis | None = None
    mode: str = "auto"
    search: str = ""  # the Fast Downward search that produced the answer
    translate_s: float = 0.0
    search_s: float = 0.0
    total_s: float = 0.0
    task: PddlTask | None = None
    check: PlanCheck | None = None
    found_steps: int = 0  # the search's plan length, before :func:`~.shorten.shorten`

    @property
    def ok(self) -> bool:
        return self.outcome in (Outcome.PLAN, Outcome.GOAL_TRUE)


class Planner:
    """Plans with a small pool of warm workers (started on first use). ``close()`` stops them.

    Thread-safe: concurrent calls run on different workers, up to ``workers`` at once
    (default ``min(2, os.cpu_count())``); further calls wait in a queue, and never past their
    own ``timeout``. Requests are bounded (:mod:`.limits`): a timeout outside 0 < t ≤ 60 s, a
    PDDL text over 1 MB or a problem with over 100 objects is an outcome ``pddl_error`` naming
    the field, decided before any worker is involved.
    """

    def __init__(self, mem_mb: int = backends.DEFAULT_MEM_MB, workers: int | None = None) -> None:
        self.worker = WorkerPool(mem_mb, workers)

    def close(self) -> None:
        self.worker.stop()

    def warm(self) -> None:
        """Start a worker in the background now (see :meth:`WorkerPool.warm`)."""
        self.worker.warm()

    def cancel(self) -> None:
        """Cancel every planning call in flight or queued (pass ``cancel=`` to stop just one)."""
        self.worker.cancel()

    def plan(
        self,
        domain: Domain,
        problem: Problem,
        mode: str = "auto",
        timeout: float = 10.0,
        *,
        cancel: threading.Event | None = None,
    ) -> PlanResult:
        """Plan ``problem``; ``cancel`` (set from another thread) aborts this call only."""
        t0 = time.monotonic()
        try:
            timeout = check_timeout(timeout)
            check_objects(len(problem.init.objects))
        except PlanRequestError as e:
            res = PlanResult(Outcome.PDDL_ERROR, message=str(e))
        else:
            res = self._plan(domain, problem, mode, timeout, cancel)
        res.mode, res.total_s = mode, time.monotonic() - t0
        return res

    def plan_text(
        self,
        domain_text: str,
        problem_text: str,
        mode: str = "auto",
        timeout: float = 10.0,
        *,
        cancel: threading.Event | None = None,
    ) -> PlanResult:
        """Plan from PDDL text (jsk clients): read into our structures so the plan can be
        validated; if our reader refuses the text, the planner's own message is added."""
        t0 = time.monotonic()
        try:
            timeout = check_timeout(timeout)
            check_text(domain_text, "domain text")
            check_text(problem_text, "problem text")
        except PlanRequestError as e:
            return PlanResult(Outcome.PDDL_ERROR, message=str(e), mode=mode, total_s=time.monotonic() - t0)
        try:
            dom = read_domain(domain_text)
            prob = read_problem(problem_text, dom)
        except (PddlReadError, RecursionError) as e:  # the reader bounds nesting; RecursionError is a backstop
            raw = self._solve(domain_text, problem_text, mode, timeout, cancel)
            planner_msg = raw.message if raw.status is WorkerStatus.PDDL_ERROR else f"(planner status: {raw.status})"
            why = str(e) if isinstance(e, PddlReadError) else "the PDDL text is nested too deeply"
            return PlanResult(
                Outcome.PDDL_ERROR, message=f"{why}\nplanner: {planner_msg}", mode=mode, total_s=time.monotonic() - t0
            )
        return self.plan(dom, prob, mode, timeout, cancel=cancel)

    def _solve(
        self, dom: str, prob: str, mode: str, timeout: float, cancel: threading.Event | None = None
    ) -> backends.RawResult:
        if mode == "ff-external":
            return backends.solve_external_ff(dom, prob, timeout, self.worker.mem_mb)
        if mode not in backends.MODES:
            return backends.RawResult(WorkerStatus.ERROR, message=f"unknown planner mode {mode!r}")
        return self.worker.solve(dom, prob, mode, timeout, cancel)

    def _plan(
        self, domain: Domain, problem: Problem, mode: str, timeout: float, cancel: threading.Event | None = None
    ) -> PlanResult:
        if mode not in backends.MODES:
            return PlanResult(Outcome.ERROR, message=f"unknown planner mode {mode!r}; use one of {backends.MODES}")
        try:
            task = to_pddl(domain, problem)
        except (WorldError, NameError_) as e:
            return PlanResult(Outcome.PDDL_ERROR, message=str(e))
        odd = goal_problems(domain, problem)
        if odd:
            return PlanResult(
                Outcome.UNSOLVABLE,
                message="the goal cannot hold",
                diagnosis=Diagnosis("These goals can never hold together:", tuple(odd)),
                task=task,
            )
        if all(problem.init.holds(g) for g in problem.goals):
            return PlanResult(
                Outcome.GOAL_TRUE,
                message="the goal is already satisfied: nothing to do",
                task=task,
                check=validate_plan(domain, problem, []),
            )
        try:
            raw = self._solve(task.domain_text, task.problem_text, mode, timeout, cancel)
        except backends.PlannerUnavailable as e:  # the worker could not be started: an outcome, not a crash
            return PlanResult(Outcome.ERROR, message=str(e), task=task)
        res = PlanResult(
            Outcome.ERROR,
            message=raw.message,
            search=raw.search,
            translate_s=raw.translate_s,
            search_s=raw.search_s,
            task=task,
        )
        if raw.status is WorkerStatus.PLAN:
            return self._checked(domain, problem, raw, res)
        if raw.status is WorkerStatus.UNSOLVABLE:
            res.outcome, res.diagnosis = Outcome.UNSOLVABLE, diagnose(domain, problem)
            res.message = "proven unsolvable: no sequence of the taught actions reaches the goal"
        elif raw.status is WorkerStatus.HUNG:
            res.outcome = Outcome.TIMEOUT  # message: the worker was hung and has been replaced
        elif raw.status in (WorkerStatus.TIMEOUT, WorkerStatus.MEMORY):
            res.outcome = Outcome.TIMEOUT
            why = (
                f"no plan found within {timeout:.1f} s"
                if raw.status is WorkerStatus.TIMEOUT
                else "the planner ran out of memory"
            )
            res.message = why + (f": {raw.message}" if raw.message else "; try mode 'ff' or a longer timeout")
        elif raw.status is WorkerStatus.PDDL_ERROR:
            res.outcome = Outcome.PDDL_ERROR
        elif raw.status is WorkerStatus.CANCELLED:
            res.outcome = Outcome.CANCELLED
        return res

    def _checked(self, domain: Domain, problem: Problem, raw: backends.RawResult, res: PlanResult) -> PlanResult:
        assert res.task is not None
        try:
            steps = parse_plan(raw.plan_text, res.task.actions, res.task.objects)
        except PlanParseError as e:
            res.outcome, res.message = Outcome.ERROR, str(e)
            return res
        res.found_steps = len(steps)
        if not raw.search.startswith("astar("):  # a greedy search's detours (an optimal plan has none)
            steps = shorten(domain, problem, steps)
        check = validate_plan(domain, problem, steps)
        res.steps, res.check = steps, check
        if check.ok:
            res.outcome = Outcome.GOAL_TRUE if not steps else Outcome.PLAN
            res.message = f"{len(steps)}-step plan" if steps else "the goal is already satisfied"
            if len(steps) < res.found_steps:
                res.message += f" (the search's {res.found_steps} steps with the detours taken out)"
        else:
            bad = steps[check.failed_step].action if check.failed_step is not None else None
            res.outcome, res.message = Outcome.INVALID_PLAN, "; ".join(check.problems)
            res.diagnosis = diagnose_invalid_plan(domain, problem, check, bad)
        return res


__all__ = ["Outcome", "PlanResult", "Planner", "Finding"]
