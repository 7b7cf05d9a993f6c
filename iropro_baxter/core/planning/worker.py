"""The planner worker: a long-lived process that keeps Fast Downward's translator imported and
runs the ``downward`` search binary as a child per search phase.

Why a separate process: importing the translator costs ≈55 ms, paid once here instead of per
call (planners.md §3: 10–35 ms per paper task instead of ≈150 ms through ``fast-downward.py``),
and the GPL-3.0 planner code stays out of our own processes. Why a child per phase: the search
is killed on its deadline (a ``max_time`` inside FD's ``iterated`` reports a solvable task as
unsolvable, planners.md §5 d) and capped in memory. The translation runs here, in Python, and can take minutes on a large
problem (it grounds every action): a timer signal stops it at the request's deadline
(:func:`translate_bounded`).

Protocol: one JSON object per line on stdin → one JSON object per line on the original stdout
(the translator's chatter goes into the ``log`` field). Request::

    {"domain": text, "problem": text, "phases": [{"name", "search", ("evaluators", "work_budget")}],
     "deadline_s": float, "mem_mb": int}

While it works on a request the worker writes ``{"status": "alive"}`` every
:data:`HEARTBEAT_S` (the client declares it hung only when these stop), then one answer whose
``status`` is a :class:`~.codes.WorkerStatus` (plan | unsolvable | timeout | memory |
pddl_error | error); a search phase's status is decided from Fast Downward's exit code
(:class:`~.codes.FDExitCode`). An answer with ``"exiting": true`` is the worker's last (after a
translation stopped at its deadline, or out of memory): the client starts a fresh worker.

A phase's ``search`` is a mode (``ff``, ``optimal``, ``auto``: the searches are chosen here from
the translated task's size, :func:`search_phase`) or an explicit Fast Downward search string,
optionally with a ``work_budget``. Budgets are in *work units* (evaluated states × cost of one
evaluation, :mod:`.race`), never in seconds, so that the same task gives the same answer on a
busy and on an idle machine. Plain STRIPS problems are translated by :mod:`.fastground`, anything
else by Fast Downward's translator.

Run as ``python -m iropro_baxter.core.planning.worker``.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import json
import math
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

from . import fastground
from .codes import WorkerStatus
from .race import (
    AUTO_OPTIMAL_MAX_OPERATORS,
    AUTO_OPTIMAL_WORK,
    BLIND_MAX_STATES,
    Lane,
    Spawn,
    Step,
    eval_cost,
    ff_step,
    optimal_steps,
    race,
    run_lanes,
)
from .race import BLIND_EVAL_COST as BLIND_EVAL_COST  # (tests and callers name these from here)
from .race import phase_status as _phase_status  # noqa: F401

#: Seconds between two heartbeats while a request is worked on.
HEARTBEAT_S = 0.2
#: A request's deadline may not exceed this (the client caps timeouts lower; this guards the protocol).
MAX_DEADLINE_S = 3600.0

Beat = Callable[[], None]


def _no_beat() -> None:
    return None


def downward_binary() -> Path:
    """The ``downward`` search binary shipped in the up-fast-downward wheel (not imported:
    the package's ``__init__`` needs unified-planning)."""
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise FileNotFoundError("up-fast-downward is not installed (pip install up-fast-downward)")
    path = Path(list(spec.submodule_search_locations)[0]) / "downward" / "builds" / "release" / "bin" / "downward"
    if not path.is_file():
        raise FileNotFoundError(f"no Fast Downward search binary at {path}")
    return path


def translate(domain: str, problem: str, workdir: Path) -> tuple[Path, int, str, int]:
    """PDDL → SAS in this process. Returns (sas file, state-space size bound, log, operators)."""
    from fast_downward.translate import main as fd_main
    from fast_downward.translate import normalize, options, pddl_parser

    dom, prob, sas = workdir / "domain.pddl", workdir / "problem.pddl", workdir / "output.sas"
    dom.write_text(domain)
    prob.write_text(problem)
    log = io.StringIO()
    with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        # invariant synthesis is bounded by the request's deadline, not by FD's own wall-time cut-off
        # (a plan must not depend on how fast the machine was that moment)
        options.set_options([str(dom), str(prob), "--sas-file", str(sas), "--invariant-generation-max-time", "3600"])
        task = pddl_parser.open(domain_filename=str(dom), problem_filename=str(prob))
        normalize.normalize(task)
        # plain STRIPS (every task our writer makes without negative preconditions): the fast
        # grounding, 2-3x faster on paper tasks and at 15 CUBEs, the same operators; else FD's own
        sas_task = fastground.pddl_to_sas(task)
        fast = sas_task is not None
        if sas_task is None:
            sas_task = fd_main.pddl_to_sas(task)
        with open(sas, "w") as f:
            (fastground.write_sas(sas_task, f) if fast else sas_task.output(f))
    states = 1
    for r in sas_task.variables.ranges:
        states = min(states * r, 10**12)
    return sas, states, log.getvalue(), len(sas_task.operators)


class _Deadline(BaseException):
    """The request's deadline passed during translation (a BaseException: the translator's own
    ``except Exception`` clauses must not swallow it)."""


TRANSLATE_TIMEOUT = {
    "status": WorkerStatus.TIMEOUT,
    "message": "translating the problem (grounding every action) did not finish within the timeout; the problem "
    "is too large for it: plan with fewer objects or a longer timeout",
}
GiveUp = Callable[[dict[str, Any]], None]


def translate_bounded(
    domain: str,
    problem: str,
    workdir: Path,
    deadline: float,
    beat: Beat = _no_beat,
    give_up: GiveUp | None = None,
) -> dict[str, Any]:
    """Translate in this process, stopped at ``deadline`` (monotonic) by a timer signal that also
    sends the heartbeats. Returns ``status`` None (then ``states``, ``operators``, ``unsolvable``;
    ``workdir/output.sas`` is written) or a :class:`WorkerStatus` with a ``message``.

    ``give_up`` (the worker's main loop) is called from the signal handler with the timeout
    answer instead of unwinding: it answers and exits the process at once, because freeing a
    large half-grounded task takes seconds (measured: an answer 0.5 s late on 49 cubes on 49
    positions) and leaves a bloated heap; the client starts a fresh worker when it reads
    ``"exiting": true``. Without ``give_up`` the translation is unwound (tests, direct calls).

    Why a signal and not a forked child: a fork costs ≈25 ms per call in copy-on-write faults
    (measured: 38 vs 14 ms for swap2), more than the whole translation of a paper task. The
    translator keeps no state between calls that an interruption could corrupt (only option
    values set per call, statistics counters and the set of warnings already printed)."""
    active = [True]

    def tick(signum: int, frame: Any) -> None:
        if not active[0]:
            return
        beat()
        left = deadline - time.monotonic()
        if left <= 0:
            if give_up is not None:
                shutil.rmtree(workdir, ignore_errors=True)  # the process exits without unwinding
                give_up(dict(TRANSLATE_TIMEOUT, exiting=True))
            raise _Deadline
        signal.setitimer(signal.ITIMER_REAL, max(0.001, min(HEARTBEAT_S, left)))

    old = signal.signal(signal.SIGALRM, tick)
    signal.setitimer(signal.ITIMER_REAL, max(0.001, min(HEARTBEAT_S, deadline - time.monotonic())))
    try:
        _, states, log, ops = translate(domain, problem, workdir)
        active[0] = False
    except _Deadline:
        return dict(TRANSLATE_TIMEOUT)
    except MemoryError:  # answered, then the worker exits: its heap is fragmented
        return {"status": WorkerStatus.MEMORY, "message": "the translator ran out of memory", "exiting": True}
    except (Exception, SystemExit) as e:  # the translator exits (SystemExit) or raises on bad input
        msg = str(e) or type(e).__name__
        if msg.isdigit():  # sys.exit(code): the reason is in what it printed
            msg = f"translator exit code {msg}"
        return {"status": WorkerStatus.PDDL_ERROR, "message": msg}
    finally:
        active[0] = False
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    unsolvable = "No relaxed solution" in log or "Trivially false goal" in log
    return {"status": None, "states": states, "operators": ops, "unsolvable": unsolvable}


def _limit(mem_mb: int, pid: int = 0) -> None:
    """Cap the address space of process ``pid`` (0: this one) at ``mem_mb``."""
    resource.prlimit(pid, resource.RLIMIT_AS, (mem_mb << 20, mem_mb << 20))


def configuration(search: str, states: int) -> tuple[str, str]:
    """(Fast Downward search, heuristic) of an explicit search string; ``optimal`` becomes
    blind A* on a tiny state space (cheapest per state, planners.md §4.1), else A* with LM-cut."""
    if search == "optimal":
        return ("astar(blind())", "blind") if states <= BLIND_MAX_STATES else ("astar(lmcut())", "lmcut")
    return search, "other"


def evaluation_limit(work_budget: int | None, heuristic: str, operators: int) -> int | None:
    """How many states a search with ``work_budget`` units may evaluate (see :mod:`.race`)."""
    if work_budget is None:
        return None
    return max(1, int(int(work_budget) // eval_cost(heuristic, operators)))


def _spawner(sas: Path, mem_mb: int) -> Spawn:
    def spawn(step: Step, plan_file: Path) -> subprocess.Popen[bytes]:
        args = [str(downward_binary())]
        for e in step.evaluators:
            args += ["--evaluator", e]
        args += ["--search", step.conf, "--internal-plan-file", str(plan_file)]
        with open(sas) as stdin:
            p = subprocess.Popen(args, stdin=stdin, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, cwd=sas.parent)
        # The memory cap is set on the running child, not in a ``preexec_fn``: that forces a
        # fork of this large process (8-10 ms per search, measured) where Popen otherwise
        # uses vfork (< 1 ms). The child reads its input for milliseconds before it grows.
        with contextlib.suppress(ProcessLookupError):  # (it may have exited already)
            _limit(mem_mb, p.pid)
        return p

    return spawn


def search_phase(
    sas: Path, phase: dict[str, Any], states: int, operators: int, deadline: float, mem_mb: int, beat: Beat = _no_beat
) -> dict[str, Any]:
    """Run one requested phase: ``ff``, ``optimal``, ``auto`` (the race of :mod:`.race`, or ff
    alone above :data:`~.race.AUTO_OPTIMAL_MAX_OPERATORS` operators) or an explicit Fast Downward
    search string (with an optional ``work_budget``). Returns status, plan, records, seconds."""
    spawn = _spawner(sas, mem_mb)
    kind = phase["search"]
    note = ""
    if kind == "auto" and operators > AUTO_OPTIMAL_MAX_OPERATORS:
        kind, note = "ff", f"auto: {operators} operators > {AUTO_OPTIMAL_MAX_OPERATORS}, FF only"
    if kind == "auto":
        opt = Lane(optimal_steps(states, float(AUTO_OPTIMAL_WORK)), sas, operators, spawn)
        answer, took, ff = race(opt, lambda: Lane([ff_step(operators)], sas, operators, spawn), deadline, beat)
        lanes = {"optimal": opt} if ff is None else {"optimal": opt, "ff": ff}
    else:
        if kind == "ff":
            steps = [ff_step(operators)]
        elif kind == "optimal":
            steps = optimal_steps(states, None)
        else:
            conf, heur = configuration(kind, states)
            budget = phase.get("work_budget")
            steps = [Step(phase.get("name", "search"), conf, heur, phase.get("evaluators", []), budget)]
        lane = Lane(steps, sas, operators, spawn)
        lanes = {"only": lane}
        answer, took = run_lanes([lane], lambda: "only" if lane.state.done else None, deadline, beat)
    records = [r for ln in lanes.values() for r in ln.records]
    out: dict[str, Any] = {"seconds": took, "records": records, "note": note}
    if answer is None:
        out["status"] = WorkerStatus.TIMEOUT
    elif answer == "unsolvable":
        out["status"] = WorkerStatus.UNSOLVABLE
    elif answer == "none":  # neither side of the race: say why (memory beats budget)
        sts = [ln.state.status for ln in lanes.values()]
        out["status"] = WorkerStatus.MEMORY if WorkerStatus.MEMORY in sts else WorkerStatus.TIMEOUT
    else:
        won = lanes[answer]
        status = won.state.status
        out["status"] = WorkerStatus.TIMEOUT if status in (WorkerStatus.BUDGET, WorkerStatus.INCOMPLETE) else status
        out["plan"] = won.plan
        # the winner's records last: the answer's "search" is the search that produced it
        out["records"] = [r for ln in lanes.values() if ln is not won for r in ln.records] + won.records
    return out


def _deadline_s(req: dict[str, Any]) -> float:
    d = float(req.get("deadline_s", 10.0))
    if not math.isfinite(d) or d <= 0 or d > MAX_DEADLINE_S:
        raise ValueError(f"deadline_s {d!r} must be a finite number of seconds in (0, {MAX_DEADLINE_S:g}]")
    return d


def handle(req: dict[str, Any], beat: Beat = _no_beat, give_up: GiveUp | None = None) -> dict[str, Any]:
    """Translate once, then run the phases in order until one finds a plan or proves there is none."""
    t0 = time.monotonic()
    deadline = t0 + _deadline_s(req)
    mem_mb = int(req.get("mem_mb", 2048))
    with tempfile.TemporaryDirectory(prefix="iropro_plan_") as tmp:
        tr = translate_bounded(req["domain"], req["problem"], Path(tmp), deadline, beat, give_up)
        t_translate = time.monotonic() - t0
        if tr["status"] is not None:
            return dict(tr, translate_s=t_translate)
        states = int(tr["states"])
        if tr["unsolvable"]:
            return {
                "status": WorkerStatus.UNSOLVABLE,
                "message": "translator: goal not relaxed-reachable",
                "translate_s": t_translate,
                "phases": [],
                "states": states,
            }
        phases: list[dict[str, Any]] = []
        status = WorkerStatus.TIMEOUT
        sas = Path(tmp) / "output.sas"
        plan, notes, search_s = "", [], 0.0
        for ph in req["phases"]:
            if deadline - time.monotonic() <= 0:
                break
            r = search_phase(sas, ph, states, int(tr["operators"]), deadline, mem_mb, beat)
            phases += r["records"]
            search_s += r["seconds"]
            notes += [r["note"]] if r["note"] else []
            status = r["status"]
            if status in (WorkerStatus.PLAN, WorkerStatus.UNSOLVABLE, WorkerStatus.ERROR):
                plan = r.get("plan", "")
                break
        out = {
            "status": status,
            "translate_s": t_translate,
            "phases": phases,
            "states": states,
            "operators": int(tr["operators"]),
            "search_s": search_s,
            "total_s": time.monotonic() - t0,
        }
        if notes:
            out["note"] = "; ".join(notes)
        if status is WorkerStatus.PLAN:
            out["plan"] = plan
        if status is WorkerStatus.ERROR:
            out["message"] = phases[-1]["log"][-1500:] if phases else "the search failed"
        return out


def main() -> None:
    """Serve requests until stdin closes. The protocol channel is a private copy of stdout."""
    proto = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)  # anything printed to fd 1 (children, stray prints) goes to stderr
    mem = int(os.environ.get("IROPRO_PLANNER_MEM_MB", "0"))
    if mem:
        _limit(mem)
    import fast_downward.translate.main  # noqa: F401  (the point of the worker: import once)

    last = [0.0]
    alive = json.dumps({"status": WorkerStatus.ALIVE}) + "\n"

    def beat() -> None:
        now = time.monotonic()
        if now - last[0] >= HEARTBEAT_S:
            last[0] = now
            proto.write(alive)

    def give_up(answer: dict[str, Any]) -> None:
        proto.write(json.dumps(answer) + "\n")
        proto.flush()
        os._exit(0)  # the operating system frees the half-grounded task at once

    proto.write(json.dumps({"status": WorkerStatus.READY, "pid": os.getpid()}) + "\n")
    for line in sys.stdin:
        if not line.strip():
            continue
        last[0] = 0.0
        try:
            resp = handle(json.loads(line), beat, give_up)
        except Exception as e:  # keep serving: one bad request must not kill the worker
            resp = {"status": WorkerStatus.ERROR, "message": f"{type(e).__name__}: {e}"}
        proto.write(json.dumps(resp) + "\n")
        if resp.get("exiting"):
            proto.flush()
            os._exit(0)


if __name__ == "__main__":
    main()
