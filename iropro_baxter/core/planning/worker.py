"""The planner worker: a long-lived process that keeps Fast Downward's translator imported and
runs the ``downward`` search binary as a child per search phase.

Why a separate process: importing the translator costs ≈55 ms, paid once here instead of per
call (planners.md §3: 10–35 ms per paper task instead of ≈150 ms through ``fast-downward.py``),
and the GPL-3.0 planner code stays out of our own processes. Why a child per phase: the search
is killed on its deadline (a ``max_time`` inside FD's ``iterated`` reports a solvable task as
unsolvable, planners.md §5 d) and capped in memory.

Protocol: one JSON object per line on stdin → one JSON object per line on the original stdout
(the translator's chatter goes into the ``log`` field). Request::

    {"domain": text, "problem": text, "phases": [{"name", "search", "evaluators", "budget"}],
     "deadline_s": float, "mem_mb": int}

``search == "optimal"`` picks blind A* when the state space is tiny, else A* with LM-cut.
Response ``status``: a :class:`~.codes.WorkerStatus` (plan | unsolvable | timeout | memory |
pddl_error | error); a search phase's status is decided from Fast Downward's exit code
(:class:`~.codes.FDExitCode`).

Run as ``python -m iropro_baxter.core.planning.worker``.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from .codes import MEMORY_CODES, TIMEOUT_CODES, UNSOLVABLE_CODES, FDExitCode, WorkerStatus

BLIND_MAX_STATES = 2_000_000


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


def translate(domain: str, problem: str, workdir: Path) -> tuple[Path, int, str]:
    """PDDL → SAS in this process. Returns (sas file, state-space size bound, log)."""
    from fast_downward.translate import main as fd_main
    from fast_downward.translate import normalize, options, pddl_parser

    dom, prob, sas = workdir / "domain.pddl", workdir / "problem.pddl", workdir / "output.sas"
    dom.write_text(domain)
    prob.write_text(problem)
    log = io.StringIO()
    with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        options.set_options([str(dom), str(prob), "--sas-file", str(sas)])
        task = pddl_parser.open(domain_filename=str(dom), problem_filename=str(prob))
        normalize.normalize(task)
        sas_task = fd_main.pddl_to_sas(task)
        with open(sas, "w") as f:
            sas_task.output(f)
    states = 1
    for r in sas_task.variables.ranges:
        states = min(states * r, 10**12)
    return sas, states, log.getvalue()


def _limit(mem_mb: int) -> None:
    resource.setrlimit(resource.RLIMIT_AS, (mem_mb << 20, mem_mb << 20))


def search(sas: Path, phase: dict[str, Any], states: int, budget: float, mem_mb: int) -> dict[str, Any]:
    """One ``downward`` run on ``sas``, killed after ``budget`` seconds."""
    conf = phase["search"]
    evaluators: list[str] = list(phase.get("evaluators", []))
    if conf == "optimal":
        conf = "astar(blind())" if states <= BLIND_MAX_STATES else "astar(lmcut())"
    plan_file = sas.parent / f"plan_{phase['name']}"
    args = [str(downward_binary())]
    for e in evaluators:
        args += ["--evaluator", e]
    args += ["--search", conf, "--internal-plan-file", str(plan_file)]
    t0 = time.monotonic()
    with open(sas) as stdin:
        p = subprocess.Popen(args, stdin=stdin, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             cwd=sas.parent, preexec_fn=lambda: _limit(mem_mb))
        try:
            out, _ = p.communicate(timeout=max(budget, 0.001))
            code: int | None = p.returncode
        except subprocess.TimeoutExpired:
            p.kill()
            out, _ = p.communicate()
            code = None
    res: dict[str, Any] = {"name": phase["name"], "search": conf, "seconds": time.monotonic() - t0,
                           "code": code, "log": out.decode(errors="replace")[-4000:]}
    res["status"] = _phase_status(code, plan_file)
    if res["status"] is WorkerStatus.PLAN:
        res["plan"] = _plan_files(plan_file)[-1].read_text()  # iterated search numbers its plans
    return res


def _phase_status(code: int | None, plan_file: Path) -> WorkerStatus:
    """A search phase's status from the ``downward`` exit code (None: killed on its deadline)."""
    if code is None or code in TIMEOUT_CODES:
        return WorkerStatus.TIMEOUT
    if code == FDExitCode.SUCCESS and _plan_files(plan_file):
        return WorkerStatus.PLAN
    if code in UNSOLVABLE_CODES:
        return WorkerStatus.UNSOLVABLE
    if code == FDExitCode.SEARCH_UNSOLVED_INCOMPLETE:
        return WorkerStatus.INCOMPLETE  # EHC dead end without fallback: try the next phase
    if code in MEMORY_CODES:
        return WorkerStatus.MEMORY
    return WorkerStatus.ERROR


def _plan_files(base: Path) -> list[Path]:
    numbered = sorted(base.parent.glob(base.name + ".*"), key=lambda p: int(p.suffix[1:]) if p.suffix[1:].isdigit() else -1)
    return ([base] if base.is_file() else []) + numbered


def handle(req: dict[str, Any]) -> dict[str, Any]:
    """Translate once, then run the phases in order until one finds a plan or proves there is none."""
    t0 = time.monotonic()
    deadline = t0 + float(req.get("deadline_s", 10.0))
    mem_mb = int(req.get("mem_mb", 2048))
    with tempfile.TemporaryDirectory(prefix="iropro_plan_") as tmp:
        try:
            sas, states, tlog = translate(req["domain"], req["problem"], Path(tmp))
        except (Exception, SystemExit) as e:  # the translator exits on bad input
            msg = str(e) or type(e).__name__
            return {"status": WorkerStatus.PDDL_ERROR, "message": msg, "translate_s": time.monotonic() - t0}
        t_translate = time.monotonic() - t0
        if "No relaxed solution" in tlog or "Trivially false goal" in tlog:
            return {"status": WorkerStatus.UNSOLVABLE, "message": "translator: goal not relaxed-reachable",
                    "translate_s": t_translate, "phases": [], "states": states}
        phases: list[dict[str, Any]] = []
        status = WorkerStatus.TIMEOUT
        for i, ph in enumerate(req["phases"]):
            left = deadline - time.monotonic()
            if left <= 0:
                break
            budget = left if i == len(req["phases"]) - 1 else min(left, float(ph.get("budget") or left))
            r = search(sas, ph, states, budget, mem_mb)
            phases.append(r)
            if r["status"] in (WorkerStatus.PLAN, WorkerStatus.UNSOLVABLE, WorkerStatus.ERROR):
                status = r["status"]
                break
            status = WorkerStatus.MEMORY if r["status"] is WorkerStatus.MEMORY else WorkerStatus.TIMEOUT
        out = {"status": status, "translate_s": t_translate, "phases": phases, "states": states,
               "total_s": time.monotonic() - t0}
        if status is WorkerStatus.PLAN:
            out["plan"] = phases[-1]["plan"]
        if status is WorkerStatus.ERROR:
            out["message"] = phases[-1]["log"][-1500:]
        return out


def main() -> None:
    """Serve requests until stdin closes. The protocol channel is a private copy of stdout."""
    proto = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)  # anything printed to fd 1 (children, stray prints) goes to stderr
    mem = int(os.environ.get("IROPRO_PLANNER_MEM_MB", "0"))
    if mem:
        _limit(mem)
    import fast_downward.translate.main  # noqa: F401  (the point of the worker: import once)

    proto.write(json.dumps({"status": WorkerStatus.READY, "pid": os.getpid()}) + "\n")
    for line in sys.stdin:
        if not line.strip():
            continue
        try:
            resp = handle(json.loads(line))
        except Exception as e:  # keep serving: one bad request must not kill the worker
            resp = {"status": WorkerStatus.ERROR, "message": f"{type(e).__name__}: {e}"}
        proto.write(json.dumps(resp) + "\n")


if __name__ == "__main__":
    main()
