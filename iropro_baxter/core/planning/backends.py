"""Planner backends behind one interface: each search runs in a subprocess with a deadline and a
memory cap, and returns a :class:`RawResult` (text-level: status, plan text, planner log).

* ``ff``: FF's algorithm on Fast Downward: enforced hill-climbing on h_FF with helpful actions,
  then a complete greedy best-first search on h_FF when EHC fails (planners.md §8).
* ``optimal``: A* with LM-cut, blind A* when the state space is tiny (Hanoi-like stacking).
* ``auto`` (default): optimal within ≈1 s (its own ``downward`` process, killed on expiry), then
  ff on the same translated task: a robot move takes seconds, so fewer moves beat a faster search.
* ``ff-external``: an ``ff`` binary on PATH (FF 2.x command line), when one is installed.

Why a worker: :class:`WorkerClient` keeps one ``python -m iropro_baxter.core.planning.worker``
alive (translator imported once, ≈55 ms saved per call); a request that overruns its deadline
kills the worker's process group and the next call starts a fresh one.
"""

from __future__ import annotations

import json
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import IroproInputError, IroproPlanningError
from .codes import WorkerStatus

FF_SEARCH = "iterated([ehc(h, preferred=[h]), eager_greedy([h])], continue_on_solve=false)"
MODES = ("auto", "ff", "optimal", "ff-external")
AUTO_OPTIMAL_BUDGET_S = 1.0
DEFAULT_MEM_MB = 2048
GRACE_S = 2.0  # extra time for translation/IPC before the worker is declared hung


class PlannerUnavailable(IroproPlanningError, RuntimeError):
    """The planner worker could not be started (Fast Downward missing or broken)."""


class PlannerModeError(IroproInputError, ValueError):
    """An unknown planner mode; the message lists the modes."""


@dataclass
class RawResult:
    """What a backend reports: a :class:`WorkerStatus` (never ``ready``, ``incomplete``: those
    stay inside the worker), the plan text, the planner's message and timings."""

    status: WorkerStatus
    plan_text: str = ""
    message: str = ""
    search: str = ""
    translate_s: float = 0.0
    search_s: float = 0.0
    phases: list[dict[str, Any]] = field(default_factory=list)


def phases_for(mode: str) -> list[dict[str, Any]]:
    """The search phases of a Fast Downward mode (run in order on one translated task)."""
    ff = {"name": "ff", "search": FF_SEARCH, "evaluators": ["h=ff()"]}
    opt = {"name": "optimal", "search": "optimal"}
    if mode == "ff":
        return [ff]
    if mode == "optimal":
        return [opt]
    if mode == "auto":
        return [dict(opt, budget=AUTO_OPTIMAL_BUDGET_S), ff]
    raise PlannerModeError(f"planner mode {mode!r}: use one of {MODES}")


class WorkerClient:
    """A long-lived planner worker process, one request at a time (thread-safe)."""

    def __init__(self, mem_mb: int = DEFAULT_MEM_MB) -> None:
        self.mem_mb = mem_mb
        self._proc: subprocess.Popen[bytes] | None = None
        self._buf = b""
        self._lock = threading.Lock()
        self._cancelled = False
        self.starts = 0  # how many workers were started (tests, benchmark)

    def start(self, timeout: float = 20.0) -> None:
        """Start the worker now (else on the first request) and wait until it is ready."""
        if self._proc is not None and self._proc.poll() is None:
            return
        env = dict(os.environ, IROPRO_PLANNER_MEM_MB=str(self.mem_mb + 512), PYTHONUNBUFFERED="1")
        root = str(Path(__file__).resolve().parents[3])
        env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        self._proc = subprocess.Popen([sys.executable, "-m", "iropro_baxter.core.planning.worker"], env=env,
                                      stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                      start_new_session=True, bufsize=0)
        self._buf = b""
        self.starts += 1
        ready = self._read(time.monotonic() + timeout)
        if ready is None or ready.get("status") != WorkerStatus.READY:
            self.stop()
            raise PlannerUnavailable("the planner worker did not start (is up-fast-downward installed?)")

    def _read(self, deadline: float) -> dict[str, Any] | None:
        assert self._proc is not None and self._proc.stdout is not None
        fd = self._proc.stdout.fileno()
        while b"\n" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            r, _, _ = select.select([fd], [], [], min(left, 0.1))
            if r:
                chunk = os.read(fd, 1 << 16)
                if not chunk:
                    return None  # worker died (killed by cancel, crash)
                self._buf += chunk
        line, self._buf = self._buf.split(b"\n", 1)
        return json.loads(line)

    def stop(self) -> None:
        """Kill the worker and its searches (process group)."""
        p, self._proc = self._proc, None
        if p is not None and p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait(5)

    def cancel(self) -> None:
        """Abort the request in flight (from another thread): the worker is killed."""
        self._cancelled = True
        self.stop()

    def solve(self, domain: str, problem: str, mode: str, timeout: float) -> RawResult:
        with self._lock:
            self._cancelled = False
            t0 = time.monotonic()
            self.start()
            req = {"domain": domain, "problem": problem, "phases": phases_for(mode), "deadline_s": timeout,
                   "mem_mb": self.mem_mb}
            assert self._proc is not None and self._proc.stdin is not None
            try:
                self._proc.stdin.write((json.dumps(req) + "\n").encode())
                resp = self._read(t0 + timeout + GRACE_S)
            except (BrokenPipeError, OSError, ValueError):
                resp = None
            if resp is None:
                return self._no_answer(timeout, time.monotonic() - t0)
            return _raw(resp)

    def _no_answer(self, timeout: float, waited: float) -> RawResult:
        """The worker said nothing: cancelled, died, or hung (e.g. stopped, swapping, stuck in C code).

        A search that merely runs long is killed by the worker itself at ``timeout`` and answers
        "timeout"; silence beyond ``timeout + GRACE_S`` means the worker itself is stuck. Either
        way it is killed (its whole process group) and the next request starts a fresh one.
        """
        died = self._proc is not None and self._proc.poll() is not None
        code = self._proc.returncode if died and self._proc is not None else None
        self.stop()
        if self._cancelled:
            return RawResult(WorkerStatus.CANCELLED, message="planning was cancelled")
        if died:
            return RawResult(WorkerStatus.ERROR, message=f"the planner worker died (exit code {code}) while planning; "
                             "it is restarted on the next request")
        return RawResult(WorkerStatus.HUNG, message=f"the planner did not answer within {waited:.1f} s (timeout "
                         f"{timeout:.1f} s + {GRACE_S:.1f} s grace): it was hung and has been killed; "
                         "a fresh planner starts on the next request")


def _raw(resp: dict[str, Any]) -> RawResult:
    phases = resp.get("phases", [])
    last = phases[-1] if phases else {}
    try:
        status = WorkerStatus(str(resp.get("status")))
    except ValueError:  # a worker of another version: say so rather than guess
        return RawResult(WorkerStatus.ERROR,
                         message=f"the planner worker answered an unknown status {resp.get('status')!r}")
    return RawResult(status, resp.get("plan", ""), resp.get("message", ""), last.get("search", ""),
                     float(resp.get("translate_s", 0.0)), sum(float(p.get("seconds", 0.0)) for p in phases), phases)


def solve_cold(domain: str, problem: str, mode: str, timeout: float, mem_mb: int = DEFAULT_MEM_MB) -> RawResult:
    """One request on a fresh worker (pays interpreter start-up and imports: the 'cold' latency)."""
    w = WorkerClient(mem_mb)
    try:
        return w.solve(domain, problem, mode, timeout)
    finally:
        w.stop()


def external_ff() -> str | None:
    """Path of an ``ff`` binary on PATH, if any."""
    return shutil.which("ff")


def solve_external_ff(domain: str, problem: str, timeout: float, mem_mb: int = DEFAULT_MEM_MB) -> RawResult:
    """Run FF 2.x (``ff -o DOMAIN -f PROBLEM``) in a subprocess with deadline and memory cap."""
    exe = external_ff()
    if exe is None:
        return RawResult(WorkerStatus.ERROR, message="no 'ff' binary on PATH; use mode 'ff' (FF's algorithm on Fast Downward)")
    import resource

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (mem_mb << 20, mem_mb << 20))

    with tempfile.TemporaryDirectory(prefix="iropro_ff_") as tmp:
        d, p = Path(tmp) / "domain.pddl", Path(tmp) / "problem.pddl"
        d.write_text(domain)
        p.write_text(problem)
        t0 = time.monotonic()
        try:
            r = subprocess.run([exe, "-o", str(d), "-f", str(p)], capture_output=True, timeout=timeout,
                               preexec_fn=limit, cwd=tmp)
        except subprocess.TimeoutExpired:
            return RawResult(WorkerStatus.TIMEOUT, message=f"ff did not finish within {timeout:.1f} s", search="ff")
        out = r.stdout.decode(errors="replace")
        dt = time.monotonic() - t0
        low = out.lower()
        if "found legal plan" in low:
            return RawResult(WorkerStatus.PLAN, out, search="ff", search_s=dt)
        if "goal can be simplified to true" in low:
            return RawResult(WorkerStatus.PLAN, "", search="ff", search_s=dt)
        if "problem proven unsolvable" in low or "goal can be simplified to false" in low:
            return RawResult(WorkerStatus.UNSOLVABLE, message=out[-1500:], search="ff", search_s=dt)
        return RawResult(WorkerStatus.PDDL_ERROR, message=(out + r.stderr.decode(errors="replace"))[-1500:], search="ff")
