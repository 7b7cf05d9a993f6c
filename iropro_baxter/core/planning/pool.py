"""A small pool of planner workers: concurrent requests run side by side up to the pool's size,
the rest wait in a first-come queue that honours each request's own deadline.

Why: the planner node serves the GUI, the executor and jsk clients at once. With one worker
behind a lock, 8 clients with 3 s timeouts were answered after up to 15.6 s (issue 17): every
request waited for all earlier ones, whatever its own timeout. Here a request's deadline starts
when it arrives; if no worker is free by then it is answered ``timeout`` saying it waited in
the queue, and a request that gets a worker late only has the rest of its time.

Size: ``min(2, os.cpu_count())`` by default (Fast Downward's search is single-threaded; more
workers than cores only slow each other down). Workers start lazily: sequential use (the GUI,
a scenario) only ever starts the first one; :meth:`WorkerPool.start` warms all of them (the node).
"""

from __future__ import annotations

import os
import threading
import time
from collections import deque

from .backends import DEFAULT_MEM_MB, RawResult, WorkerClient
from .codes import WorkerStatus

#: A request with less time than this left when a worker frees up is answered from the queue.
MIN_USEFUL_S = 0.05


def default_size() -> int:
    """Workers for this machine: ``min(2, os.cpu_count())``."""
    return max(1, min(2, os.cpu_count() or 1))


class WorkerPool:
    """Planner workers shared by concurrent requests (thread-safe)."""

    def __init__(self, mem_mb: int = DEFAULT_MEM_MB, size: int | None = None) -> None:
        self.mem_mb = mem_mb
        self._cond = threading.Condition()
        self._queue: deque[object] = deque()
        self._events: set[threading.Event] = set()
        self.clients: list[WorkerClient] = []
        self._busy: list[bool] = []
        self.resize(default_size() if size is None else size)

    @property
    def size(self) -> int:
        return len(self.clients)

    @property
    def starts(self) -> int:
        """Worker processes started so far (all workers)."""
        return sum(c.starts for c in self.clients)

    def resize(self, size: int) -> None:
        """Use ``size`` workers (1..16); only while no request is in flight."""
        if isinstance(size, bool) or not isinstance(size, int) or not 1 <= size <= 16:
            raise ValueError(f"workers: {size!r} must be a whole number from 1 to 16")
        with self._cond:
            if any(self._busy):
                raise RuntimeError("workers: cannot resize the planner pool while it is planning")
            for c in self.clients[size:]:
                c.stop()
            self.clients = self.clients[:size] + [WorkerClient(self.mem_mb) for _ in range(size - len(self.clients))]
            self._busy = [False] * size

    def start(self) -> None:
        """Start every worker now and wait until all are ready (a server warms up before it serves)."""
        for c in self.clients:
            c.spawn()
        for c in self.clients:
            c.start()

    def warm(self) -> None:
        """Start the first worker's process without waiting for it: the first request (made
        seconds later, e.g. after a demonstration) then finds it ready instead of paying its
        start (0.3 s quiet: the interpreter and the translator's imports)."""
        if self.clients:
            self.clients[0].spawn()

    def stop(self) -> None:
        """Stop every worker (a later request starts them again)."""
        for c in self.clients:
            c.stop()

    def cancel(self) -> None:
        """Cancel every request in flight or queued (the GUI's STOP)."""
        with self._cond:
            for e in self._events:
                e.set()
            self._cond.notify_all()

    def _pick(self) -> int | None:
        """A free worker: a ready one first, then one that is starting, then a new one."""
        free = [i for i, b in enumerate(self._busy) if not b]
        for good in (lambda c: c.ready, lambda c: c.alive, lambda c: True):
            for i in free:
                if good(self.clients[i]):
                    return i
        return None

    def solve(
        self, domain: str, problem: str, mode: str, timeout: float, cancel: threading.Event | None = None
    ) -> RawResult:
        """Plan within ``timeout`` seconds from now, queue time included."""
        t0 = time.monotonic()
        deadline = t0 + timeout
        event = cancel if cancel is not None else threading.Event()
        ticket = object()
        i: int | None = None
        refusal: RawResult | None = None
        with self._cond:
            self._events.add(event)
            self._queue.append(ticket)
            ahead = len(self._queue) - 1
            try:
                while refusal is None:
                    if event.is_set():
                        refusal = RawResult(WorkerStatus.CANCELLED, message="planning was cancelled")
                        break
                    left = deadline - time.monotonic()
                    i = self._pick() if self._queue[0] is ticket and left > MIN_USEFUL_S else None
                    if i is not None:
                        self._busy[i] = True
                        break
                    if left <= MIN_USEFUL_S:
                        refusal = RawResult(
                            WorkerStatus.TIMEOUT,
                            message=(
                                f"the request waited {time.monotonic() - t0:.1f} s in the planning queue ({ahead} "
                                f"request(s) ahead, {self.size} worker(s) busy) and its timeout of {timeout:.1f} s ran "
                                "out before a worker was free; try again or give a longer timeout"
                            ),
                        )
                        break
                    self._cond.wait(min(left - MIN_USEFUL_S, 0.1))
            finally:
                self._queue.remove(ticket)
                if i is None:
                    self._events.discard(event)
                self._cond.notify_all()
        waited = time.monotonic() - t0
        if refusal is not None or i is None:
            raw = refusal or RawResult(WorkerStatus.ERROR, message="no planner worker")
        else:
            try:
                raw = self.clients[i].solve_until(domain, problem, mode, deadline, timeout, event)
            finally:
                with self._cond:
                    self._busy[i] = False
                    self._events.discard(event)
                    self._cond.notify_all()
        raw.queued_s = waited
        return raw


__all__ = ["WorkerPool", "default_size"]
