"""Concurrent planning (issue 17 item 4): requests run side by side on a small worker pool, the
rest queue, and no request is answered later than its own timeout (+ 1 s of slack here; speed
targets are in benchmarks/bench_planner.py)."""

from __future__ import annotations

import threading
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import pytest
from paper_tasks import hanoi, paper_tasks, towers

from iropro_baxter.core.planning import Outcome, Planner, PlanResult
from iropro_baxter.core.planning.pool import WorkerPool, default_size

SWAP = paper_tasks()["swap2"][:2]
HARD = towers(14)  # optimal search does not finish within seconds


def _timed(
    planner: Planner, task: tuple[Any, Any], mode: str, timeout: float, cancel: threading.Event | None = None
) -> tuple[PlanResult, float]:
    t0 = time.monotonic()
    res = planner.plan(*task, mode, timeout, cancel=cancel)
    return res, time.monotonic() - t0


def test_eight_concurrent_clients_are_each_answered_within_their_timeout() -> None:
    planner = Planner(workers=2)
    jobs = [
        (hanoi(8), "optimal", 255),
        (SWAP, "auto", 3),
        (HARD, "optimal", None),
        (hanoi(6), "ff", None),
        (paper_tasks()["tower4"][:2], "auto", 6),
        (HARD, "auto", None),
        (hanoi(8), "auto", 255),
        (SWAP, "ff", 3),
    ]
    try:
        planner.worker.start()
        with ThreadPoolExecutor(8) as ex:
            futures = [ex.submit(_timed, planner, task, mode, 3.0) for task, mode, _ in jobs]
            answers = [f.result(timeout=30) for f in futures]
    finally:
        planner.close()
    plans = 0
    for (_, mode, length), (res, took) in zip(jobs, answers):
        assert took <= 3.0 + 1.5, (mode, res.outcome, res.message, took)
        assert res.outcome in (Outcome.PLAN, Outcome.TIMEOUT), res.message
        if res.outcome is Outcome.PLAN:
            plans += 1
            assert res.check is not None and res.check.ok
            if length is not None:
                assert len(res.steps) == length
        else:
            assert "no plan found within 3.0 s" in res.message
    # how many plans fit in 3 s depends on the machine's load: benchmarks/bench_planner.py measures
    # it; here only that requests are served side by side and none waits past its own timeout
    assert planner.worker.starts >= 2  # both workers served (a translation stopped at its deadline replaces one)


def test_a_queued_request_times_out_in_the_queue_and_says_so() -> None:
    planner = Planner(workers=1)
    try:
        planner.worker.start()
        with ThreadPoolExecutor(2) as ex:
            long = ex.submit(_timed, planner, HARD, "optimal", 3.0)
            time.sleep(0.3)
            res, took = _timed(planner, SWAP, "auto", 1.0)
            first, first_took = long.result(timeout=30)
    finally:
        planner.close()
    assert res.outcome is Outcome.TIMEOUT and took < 1.0 + 0.5
    assert (
        "waited" in res.message
        and "planning queue" in res.message
        and "0 request(s) ahead, 1 worker(s) busy" in res.message
    )
    assert first.outcome is Outcome.TIMEOUT and first_took < 3.0 + 1.0


def test_a_request_queued_behind_a_short_one_gets_the_rest_of_its_time() -> None:
    planner = Planner(workers=1)
    try:
        planner.worker.start()
        with ThreadPoolExecutor(2) as ex:
            a = ex.submit(_timed, planner, hanoi(8), "optimal", 10.0)
            time.sleep(0.05)
            b = ex.submit(_timed, planner, SWAP, "optimal", 10.0)
            (ra, _), (rb, _) = a.result(timeout=30), b.result(timeout=30)
    finally:
        planner.close()
    assert ra.outcome is Outcome.PLAN and len(ra.steps) == 255
    assert rb.outcome is Outcome.PLAN and len(rb.steps) == 3


def test_cancelling_one_request_leaves_the_other_running() -> None:
    planner = Planner(workers=2)
    stop = threading.Event()
    try:
        planner.worker.start()
        with ThreadPoolExecutor(2) as ex:
            victim = ex.submit(_timed, planner, HARD, "optimal", 20.0, stop)
            other = ex.submit(_timed, planner, HARD, "optimal", 2.5)
            time.sleep(0.5)
            stop.set()
            rv, tv = victim.result(timeout=30)
            ro, to = other.result(timeout=30)
        assert rv.outcome is Outcome.CANCELLED and tv < 2.0
        assert ro.outcome is Outcome.TIMEOUT and "no plan found within 2.5 s" in ro.message and to < 3.5
        assert planner.plan(*SWAP).outcome is Outcome.PLAN  # the cancelled worker was replaced
    finally:
        planner.close()


def test_cancel_all_stops_running_and_queued_requests() -> None:
    planner = Planner(workers=1)
    try:
        planner.worker.start()
        with ThreadPoolExecutor(2) as ex:
            running = ex.submit(_timed, planner, HARD, "optimal", 20.0)
            time.sleep(0.3)
            queued = ex.submit(_timed, planner, SWAP, "auto", 20.0)
            time.sleep(0.3)
            planner.cancel()
            outcomes = [running.result(timeout=10)[0].outcome, queued.result(timeout=10)[0].outcome]
    finally:
        planner.close()
    assert outcomes == [Outcome.CANCELLED, Outcome.CANCELLED]


def test_pool_size_and_lazy_workers() -> None:
    assert 1 <= default_size() <= 2
    pool = WorkerPool(size=3)
    assert pool.size == 3 and pool.starts == 0  # nothing started before it is needed
    for bad in (0, 17, 1.5, True):
        with pytest.raises(ValueError, match="workers"):
            pool.resize(bad)  # type: ignore[arg-type]
    planner = Planner(workers=2)
    try:
        for _ in range(3):
            assert planner.plan(*SWAP).ok
        assert planner.worker.starts == 1  # one request at a time: one worker
    finally:
        planner.close()


def test_close_during_a_request_ends_it_with_an_error_not_a_hang() -> None:
    planner = Planner(workers=1)
    planner.worker.start()
    with ThreadPoolExecutor(1) as ex:
        running = ex.submit(_timed, planner, HARD, "optimal", 20.0)
        time.sleep(0.5)
        planner.close()
        res, took = running.result(timeout=10)
    assert res.outcome is Outcome.ERROR and "closed while planning" in res.message and took < 2.0
    assert all(not c.alive for c in planner.worker.clients)  # nothing restarted after close


def test_warm_starts_one_worker_in_the_background_and_the_first_plan_uses_it() -> None:
    """``Planner.warm`` (called by ``compose.ros_stack``): one worker process starts at once,
    without waiting for it; the first request then uses that worker instead of starting one."""
    planner = Planner(workers=2)
    try:
        planner.warm()
        assert planner.worker.starts == 1 and planner.worker.clients[0].alive
        assert not planner.worker.clients[1].alive
        assert planner.plan(*SWAP).ok
        assert planner.worker.starts == 1
    finally:
        planner.close()


def test_a_worker_warmed_long_before_its_first_request_is_used(monkeypatch: pytest.MonkeyPatch) -> None:
    """The GUI warms its worker at start-up and plans minutes later: the worker's "ready" line,
    written long before, must be read although its start deadline has passed (it was taken for
    "did not start within 20 s": the GUI's first Solve failed)."""
    import select

    from iropro_baxter.core.planning import backends

    monkeypatch.setattr(backends, "START_TIMEOUT_S", 0.5)
    planner = Planner(workers=1)
    try:
        planner.warm()
        proc = planner.worker.clients[0]._proc
        assert proc is not None and proc.stdout is not None
        assert select.select([proc.stdout], [], [], 60.0)[0], "the warmed worker never said it was ready"
        time.sleep(0.6)  # its start deadline (0.5 s after the spawn) is past
        assert planner.plan(*SWAP).ok
        assert planner.worker.starts == 1
    finally:
        planner.close()
