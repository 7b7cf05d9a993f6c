"""Planner backends behind one interface: each search runs in a subprocess with a deadline and a
memory cap, and returns a :class:`RawResult` (text-level: status, plan text, planner log).

* ``ff``: FF's algorithm on Fast Downward: enforced hill-climbing on h_FF with helpful actions,
  then a complete greedy best-first search on h_FF when EHC fails (planners.md §8); on a task
  with more than 1000 operators the greedy search alone (EHC failed on every such task measured,
  after seconds: race.ff_step).
* ``optimal``: blind A* (alone on a tiny state space, else first for a small work budget), then
  A* with LM-cut.
* ``auto`` (default): optimal and ff side by side on the same translated task; the optimal plan
  wins if optimal search needed at most as much work as ff did (at least
  :data:`~.race.AUTO_MIN_WORK`, at most :data:`AUTO_OPTIMAL_WORK` units), so auto costs about the
  faster of the two. A task with more than 1000 operators gets ff alone, decided up front. Work
  is counted by the searches (evaluated states x cost per evaluation), never in seconds, so a
  loaded machine gives the same plan as an idle one (:mod:`.race`; issue 17: hanoi8 gave 255 or
  267 steps depending on the load when the budget was 1 s of wall time).
* ``ff-external``: an ``ff`` binary on PATH (FF 2.x command line), when one is installed.

Why a worker: :class:`WorkerClient` keeps one ``python -m iropro_baxter.core.planning.worker``
alive (translator imported once, ≈55 ms saved per call); the worker stops its own translation
and searches at the request's deadline, and a worker that stops sending heartbeats is killed
and replaced at once. :class:`~.pool.WorkerPool` serves concurrent requests with a few of them.
"""

from __future__ import annotations

import contextlib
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
from .race import AUTO_OPTIMAL_WORK, FF_FALLBACK, FF_SEARCH

__all__ = ["AUTO_OPTIMAL_WORK", "FF_FALLBACK", "FF_SEARCH", "MODES", "RawResult", "WorkerClient", "phases_for"]

MODES = ("auto", "ff", "optimal", "ff-external")
DEFAULT_MEM_MB = 2048
HUNG_AFTER_S = 3.0  # heartbeat silence after which the worker is hung (it beats every 0.2 s)
ANSWER_GRACE_S = 0.5  # after the deadline, time for the worker's answer to arrive
START_TIMEOUT_S = 20.0  # a worker not ready this long after its start is broken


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
    queued_s: float = 0.0  # time spent waiting for a free worker


def phases_for(mode: str) -> list[dict[str, Any]]:
    """The search phases of a Fast Downward mode; the worker picks the searches from the
    translated task's size (``ff``: EHC first only on small tasks; ``optimal``: blind A* first;
    ``auto``: optimal and FF side by side, or FF alone on a large task)."""
    if mode in ("ff", "optimal", "auto"):
        return [{"name": mode, "search": mode}]
    raise PlannerModeError(f"planner mode {mode!r}: use one of {MODES}")


class WorkerClient:
    """One long-lived planner worker process, one request at a time (thread-safe).

    Liveness is judged by the worker's heartbeat (a line every ``HEARTBEAT_S`` while it works):
    a worker silent for :data:`HUNG_AFTER_S` is *hung* (stopped, swapping, stuck in C code) and
    is killed at once, not at the end of a long timeout. A slow translation or search is not
    hung: the worker itself stops it at the deadline and answers ``timeout``. A worker that was
    killed (hung, late, cancelled, crashed) is replaced by a fresh one right away, so the next
    request finds a worker starting or ready instead of failing.
    """

    def __init__(self, mem_mb: int = DEFAULT_MEM_MB) -> None:
        self.mem_mb = mem_mb
        self._proc: subprocess.Popen[bytes] | None = None
        self._buf = b""
        self._ready = False
        self._spawned = 0.0
        self._life = threading.Lock()  # spawn / stop
        self._busy = threading.Lock()  # one request at a time
        self._cancel = threading.Event()
        self.starts = 0  # how many workers were started (tests, benchmark)

    @property
    def alive(self) -> bool:
        """A worker process exists (it may still be starting)."""
        p = self._proc
        return p is not None and p.poll() is None

    @property
    def ready(self) -> bool:
        """A worker process exists and has said it is ready."""
        return self.alive and self._ready

    def _spawn(self) -> None:
        """Start a worker process (caller holds ``_life``); its ready line is read later."""
        env = dict(
            os.environ, IROPRO_PLANNER_MEM_MB=str(self.mem_mb + 512), PYTHONUNBUFFERED="1", PYTHONHASHSEED="0"
        )  # the translator's set order, hence the SAS task, is fixed
        root = str(Path(__file__).resolve().parents[3])
        env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        p = subprocess.Popen(
            [sys.executable, "-m", "iropro_baxter.core.planning.worker"],
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
            bufsize=0,
        )
        assert p.stdin is not None
        os.set_blocking(p.stdin.fileno(), False)  # a stopped worker must not block our write
        self._proc, self._buf, self._ready, self._spawned = p, b"", False, time.monotonic()
        self.starts += 1

    def spawn(self) -> None:
        """Start the worker process without waiting for it (a pool warms its workers this way)."""
        with self._life:
            if not self.alive:
                self._spawn()

    def start(self, timeout: float = START_TIMEOUT_S) -> None:
        """Start the worker now (else on the first request) and wait until it is ready."""
        if not self._await_ready(time.monotonic() + timeout):
            self.stop()
            raise PlannerUnavailable(f"the planner worker did not start within {timeout:.0f} s")

    def _await_ready(self, until: float) -> bool:
        """True once the worker is ready; False if ``until`` came first (it keeps starting)."""
        with self._life:
            if not self.alive:
                self._spawn()
            p = self._proc
        assert p is not None
        while not self._ready:
            limit = min(until, self._spawned + START_TIMEOUT_S)
            try:
                msg = self._poll_line(p, limit)
            except EOFError:
                self.stop()
                raise PlannerUnavailable(
                    "the planner worker exited while starting (is up-fast-downward installed?)"
                ) from None
            if msg is None:
                if time.monotonic() >= self._spawned + START_TIMEOUT_S:
                    self.stop()
                    raise PlannerUnavailable(f"the planner worker did not start within {START_TIMEOUT_S:.0f} s")
                return False
            self._ready = msg.get("status") == WorkerStatus.READY
        return True

    def _poll_line(self, p: subprocess.Popen[bytes], until: float) -> dict[str, Any] | None:
        """The next line from ``p``, None if none came by ``until``; EOFError if it closed.

        What ``p`` wrote already is read even when ``until`` has passed: a worker warmed long
        before its first request (``WorkerPool.warm``) said "ready" minutes ago, and its start
        deadline is long gone."""
        assert p.stdout is not None
        fd = p.stdout.fileno()
        while b"\n" not in self._buf:
            left = until - time.monotonic()
            try:
                r, _, _ = select.select([fd], [], [], min(max(left, 0.0), 0.1))
                chunk = os.read(fd, 1 << 16) if r else None
            except (OSError, ValueError):  # closed under us (stop() from another thread)
                raise EOFError from None
            if chunk is not None:
                if not chunk:
                    raise EOFError
                self._buf += chunk
            elif left <= 0:
                return None
        line, self._buf = self._buf.split(b"\n", 1)
        try:
            return dict(json.loads(line))
        except (ValueError, TypeError):
            return {"status": WorkerStatus.ERROR, "message": f"unreadable planner worker line {line[:200]!r}"}

    def stop(self) -> None:
        """Kill the worker and its searches (process group). Its pipes are left to the thread of
        a request in flight (it reads EOF and says the planner was closed) or to the collector."""
        with self._life:
            p, self._proc = self._proc, None
        _kill(p, close=False)

    def cancel(self) -> None:
        """Abort the request in flight (from another thread): its worker is replaced."""
        self._cancel.set()

    def solve(
        self, domain: str, problem: str, mode: str, timeout: float, cancel: threading.Event | None = None
    ) -> RawResult:
        """Plan on this worker with ``timeout`` seconds from now."""
        return self.solve_until(domain, problem, mode, time.monotonic() + timeout, timeout, cancel)

    def solve_until(
        self,
        domain: str,
        problem: str,
        mode: str,
        deadline: float,
        timeout: float,
        cancel: threading.Event | None = None,
    ) -> RawResult:
        """Plan, answering by ``deadline`` (monotonic) + :data:`ANSWER_GRACE_S`; ``timeout`` is for
        messages. ``cancel`` (or :meth:`cancel`) aborts the request."""
        with self._busy:
            self._cancel.clear()
            events = [self._cancel] + ([cancel] if cancel is not None else [])
            if not self._await_ready(deadline):
                return RawResult(
                    WorkerStatus.TIMEOUT,
                    message=f"the planner worker was still starting when the "
                    f"timeout of {timeout:.1f} s ran out (a cold start); it is ready for the next request",
                )
            p = self._proc
            assert p is not None
            req = {
                "domain": domain,
                "problem": problem,
                "phases": phases_for(mode),
                "mem_mb": self.mem_mb,
                "deadline_s": max(0.001, deadline - time.monotonic()),
            }
            why, silent = self._send(p, (json.dumps(req) + "\n").encode(), deadline, events)
            resp = None
            if not why:
                resp, why, silent = self._answer(p, deadline, events)
            if resp is not None:
                if resp.get("exiting"):  # its last answer (a stopped translation): replace it now
                    self._retire(p)
                return _raw(resp)
            return self._failed(p, why, silent, timeout)

    def _send(
        self, p: subprocess.Popen[bytes], data: bytes, deadline: float, events: list[threading.Event]
    ) -> tuple[str, float]:
        """Write the request without blocking on a worker that does not read it."""
        assert p.stdin is not None
        fd, last = p.stdin.fileno(), time.monotonic()
        while data:
            now = time.monotonic()
            if any(e.is_set() for e in events):
                return "cancelled", 0.0
            if now - last >= HUNG_AFTER_S or now >= deadline + ANSWER_GRACE_S:
                return "hung", now - last
            try:
                _, w, _ = select.select([], [fd], [], 0.1)
            except (OSError, ValueError):
                return "died", 0.0
            if w:
                try:
                    data = data[os.write(fd, data) :]
                except BlockingIOError:
                    continue
                except OSError:  # the worker died (broken pipe)
                    return "died", 0.0
                last = time.monotonic()
        return "", 0.0

    def _answer(
        self, p: subprocess.Popen[bytes], deadline: float, events: list[threading.Event]
    ) -> tuple[dict[str, Any] | None, str, float]:
        """The worker's answer, skipping heartbeats; else (None, why, seconds of silence)."""
        last, hard = time.monotonic(), deadline + ANSWER_GRACE_S
        while True:
            if any(e.is_set() for e in events):
                return None, "cancelled", 0.0
            now = time.monotonic()
            silent = now - last
            if silent >= HUNG_AFTER_S:
                return None, "hung", silent
            if now >= hard:
                return None, "hung" if silent >= 1.0 else "late", silent
            try:
                msg = self._poll_line(p, min(now + 0.1, hard))
            except EOFError:
                return None, "died", silent
            if msg is None:
                continue
            last = time.monotonic()
            if msg.get("status") != WorkerStatus.ALIVE:
                return msg, "", 0.0

    def _retire(self, p: subprocess.Popen[bytes]) -> bool:
        """Kill ``p`` and start its replacement now; False if ``p`` had been stopped (closed)."""
        with self._life:
            closed = self._proc is not p  # stop() was called meanwhile (the planner was closed)
            if not closed:
                self._proc = None
                self._spawn_quietly()
        _kill(p)
        return not closed

    def _failed(self, p: subprocess.Popen[bytes], why: str, silent: float, timeout: float) -> RawResult:
        """No answer from ``p``: kill it, start its replacement now, and say what happened."""
        code = p.poll()
        closed = not self._retire(p)
        if why == "cancelled":
            return RawResult(WorkerStatus.CANCELLED, message="planning was cancelled")
        if closed:
            return RawResult(WorkerStatus.ERROR, message="the planner was closed while planning")
        if why == "died":
            return RawResult(
                WorkerStatus.ERROR,
                message=f"the planner worker died (exit code {code}) while planning; a fresh worker is starting",
            )
        if why == "hung":
            return RawResult(
                WorkerStatus.HUNG,
                message=f"the planner did not answer for {silent:.1f} s (no "
                "heartbeat): its worker was hung and has been killed; a fresh worker is starting for "
                "the next request",
            )
        return RawResult(
            WorkerStatus.TIMEOUT,
            message=f"the planner worker did not answer within the timeout of "
            f"{timeout:.1f} s; it has been killed and a fresh worker is starting",
        )

    def _spawn_quietly(self) -> None:
        try:
            self._spawn()
        except OSError:  # cannot start one now: the next request tries again and says why
            self._proc = None


def _kill(p: subprocess.Popen[bytes] | None, close: bool = True) -> None:
    """Kill a worker's process group and (``close``) release its pipes."""
    if p is None:
        return
    if p.poll() is None:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    try:
        p.wait(5)
    except subprocess.TimeoutExpired:
        pass
    for f in (p.stdin, p.stdout) if close else ():
        if f is not None:
            with contextlib.suppress(OSError):
                f.close()


def _raw(resp: dict[str, Any]) -> RawResult:
    phases = resp.get("phases", [])
    searched = resp.get("search_s")  # wall time (auto's two searches run side by side)
    last = phases[-1] if phases else {}
    try:
        status = WorkerStatus(str(resp.get("status")))
    except ValueError:  # a worker of another version: say so rather than guess
        return RawResult(
            WorkerStatus.ERROR, message=f"the planner worker answered an unknown status {resp.get('status')!r}"
        )
    return RawResult(
        status,
        resp.get("plan", ""),
        resp.get("message", ""),
        last.get("search", ""),
        float(resp.get("translate_s", 0.0)),
        float(searched) if searched is not None else sum(float(p.get("seconds", 0.0)) for p in phases),
        phases,
    )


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
        return RawResult(
            WorkerStatus.ERROR, message="no 'ff' binary on PATH; use mode 'ff' (FF's algorithm on Fast Downward)"
        )
    import resource

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (mem_mb << 20, mem_mb << 20))

    with tempfile.TemporaryDirectory(prefix="iropro_ff_") as tmp:
        d, p = Path(tmp) / "domain.pddl", Path(tmp) / "problem.pddl"
        d.write_text(domain)
        p.write_text(problem)
        t0 = time.monotonic()
        try:
            r = subprocess.run(
                [exe, "-o", str(d), "-f", str(p)], capture_output=True, timeout=timeout, preexec_fn=limit, cwd=tmp
            )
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
        return RawResult(
            WorkerStatus.PDDL_ERROR, message=(out + r.stderr.decode(errors="replace"))[-1500:], search="ff"
        )
