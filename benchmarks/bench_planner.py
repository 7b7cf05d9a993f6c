#!/usr/bin/env python3
"""Planner latency per task and mode: warm worker (translator imported once) vs cold (a fresh
worker per call, i.e. interpreter start-up + imports) vs the plain ``fast-downward.py`` driver;
then the scaling table (4-position towers of 1-26 CUBEs = 5-30 objects) side by side with Fast
Downward's own satisficing configurations; then concurrent clients on the worker pool, and
(``--soak N``) N random requests.

Why: the product targets (issue 18) are p50 <= 30 ms warm on the paper's problems; 15 CUBEs on
4 positions <= 1 s and 20 CUBEs <= 5 s in ff mode with plans no longer than before (46 and 85
steps); ff's time at most FD's best satisficing configuration (run through ``fast-downward.py``
as a user would, in the same run) at every size; auto at most 1.2x the faster of ff and optimal.
The scaling table prints each of these per size, measured side by side (interleaved per size).
The concurrency row checks that 8 clients with 3 s timeouts are all answered within ≈3.5 s
(issue 17). The soak repeats issue 17's finding (500 calls, 5-20 objects, 4 s timeout): it
prints the outcomes and exits 1 if any worker was declared hung or any answer came later than
its timeout + 1 s.

Usage: ``.venv/bin/python benchmarks/bench_planner.py [--reps 5] [--no-cold] [--no-driver]
[--no-table] [--no-scaling] [--sizes 1,2,4,...] [--fd-cap 30] [--soak 500] [--soak-clients 2]
[--seed 1]``
"""

from __future__ import annotations

import argparse
import collections
import math
import random
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "planning"))
sys.path.insert(0, str(ROOT))

from paper_tasks import MOVE, POS4, hanoi, paper_tasks, scene, towers  # noqa: E402

from iropro_baxter.core.domain import Problem  # noqa: E402
from iropro_baxter.core.pddl import to_pddl  # noqa: E402
from iropro_baxter.core.planning import Outcome, Planner, PlanResult  # noqa: E402
from iropro_baxter.core.planning.backends import FF_SEARCH, solve_cold  # noqa: E402
from iropro_baxter.core.planning.worker import downward_binary  # noqa: E402
from iropro_baxter.core.world import Literal  # noqa: E402


def driver_ms(dom: str, prob: str, reps: int) -> float:
    """p50 of the plain Fast Downward driver in FF mode (the ≈150 ms baseline)."""
    drv = downward_binary().parents[3] / "fast-downward.py"
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        d, p = Path(tmp) / "d.pddl", Path(tmp) / "p.pddl"
        d.write_text(dom)
        p.write_text(prob)
        for _ in range(reps):
            t0 = time.monotonic()
            subprocess.run(
                [sys.executable, str(drv), str(d), str(p), "--evaluator", "h=ff()", "--search", FF_SEARCH],
                cwd=tmp,
                capture_output=True,
                timeout=60,
            )
            out.append(time.monotonic() - t0)
    return statistics.median(out) * 1000


def table(planner: Planner, reps: int, cold: bool, driver: bool) -> None:
    """Latency and plan length per task and mode."""
    tasks = {k: (d, p) for k, (d, p, _) in paper_tasks().items()}
    for n in (4, 6, 8):
        tasks[f"hanoi{n}"] = hanoi(n)
    for n in (6, 8):
        tasks[f"towers{n}_k4"] = towers(n)
    print(f"{'task':<18} {'mode':<8} {'len':>4} {'warm p50 ms':>12} {'cold p50 ms':>12} {'FD driver ms':>13}")
    paper = set(paper_tasks())
    paper_p50: dict[str, list[float]] = collections.defaultdict(list)
    for name, (d, p) in tasks.items():
        t = to_pddl(d, p)
        for mode in ("auto", "ff", "optimal"):
            warm, length = [], -1
            for _ in range(reps):
                r = planner.plan(d, p, mode, timeout=20)
                warm.append(r.total_s)
                length = len(r.steps) if r.ok else -1
            if name in paper:
                paper_p50[mode].append(statistics.median(warm))
            c = (
                "-"
                if not cold
                else f"{statistics.median(_cold(t.domain_text, t.problem_text, mode, max(1, reps // 2))):.0f}"
            )
            drv = (
                "-"
                if not driver or mode != "ff"
                else f"{driver_ms(t.domain_text, t.problem_text, max(1, reps // 2)):.0f}"
            )
            print(
                f"{name:<18} {mode:<8} {length:>4} {statistics.median(warm) * 1000:>12.0f} {c:>12} {drv:>13}",
                flush=True,
            )
    print(
        "paper tasks, p50 of the per-task warm p50s: "
        + ", ".join(
            f"{m} {statistics.median(v) * 1000:.0f} ms (max {max(v) * 1000:.0f})" for m, v in paper_p50.items()
        ),
        flush=True,
    )


#: Fast Downward's satisficing configurations compared against (driver arguments after the files).
FD_SAT = {
    "eager-pref": ["--evaluator", "h=ff()", "--search", "eager_greedy([h], preferred=[h])"],
    "lama-first": ["--alias", "lama-first"],  # a driver option: goes before the files
    "eager": ["--evaluator", "h=ff()", "--search", "eager_greedy([h])"],
    "lazy-pref": ["--evaluator", "h=ff()", "--search", "lazy_greedy([h], preferred=[h])"],
}


def fd_driver(dom: str, prob: str, args: list[str], cap: float) -> tuple[float, int]:
    """(seconds, plan length; -1: no plan) of one ``fast-downward.py`` run, killed after ``cap`` s
    (then: (``cap``, -2), the configuration is at least that slow)."""
    drv = downward_binary().parents[3] / "fast-downward.py"
    with tempfile.TemporaryDirectory() as tmp:
        d, p = Path(tmp) / "d.pddl", Path(tmp) / "p.pddl"
        d.write_text(dom)
        p.write_text(prob)
        t0 = time.monotonic()
        try:
            pre, post = (args, []) if args[0] == "--alias" else ([], args)
            cmd = [sys.executable, str(drv), *pre, str(d), str(p), *post]
            subprocess.run(cmd, cwd=tmp, capture_output=True, timeout=cap)
        except subprocess.TimeoutExpired:
            return cap, -2
        dt = time.monotonic() - t0
        plan = Path(tmp) / "sas_plan"
        steps = [ln for ln in plan.read_text().splitlines() if ln.startswith("(")] if plan.is_file() else None
        return dt, -1 if steps is None else len(steps)


def _cell(res: PlanResult, took: float) -> str:
    return f"{len(res.steps) if res.ok else '-':>3} {took:6.2f}"


def scaling(planner: Planner, sizes: list[int], fd_cap: float, reps: int) -> None:
    """ff / auto / optimal vs FD's satisficing configurations on 4-position towers, per size.

    ``ratio`` = ff's time / the fastest FD configuration's (<= 1.0 is the target); ``auto/best``
    = auto's time / min(ff, optimal) (<= 1.2). Times are p50s: ff and auto of max(3, ``reps``) interleaved
    runs, optimal of ``reps`` runs up to 2 s, else one run."""
    names = list(FD_SAT)
    head = " ".join(f"{n:>14}" for n in names)
    print(
        f"\n{'objects':>7} {'CUBEs':>5} | {'ff len / s':>10} {'transl s':>8} | {'auto':>10} {'optimal':>10} "
        f"{'auto/best':>9} | {head} | {'ratio':>5}"
    )
    for n in sizes:
        d, p = towers(n)
        t = to_pddl(d, p)
        row: dict[str, tuple[PlanResult, float]] = {}
        # ff and auto interleaved, at least 3 runs each: their ratio is the target, and on a
        # shared machine one run of each differs by ±30 % from load alone
        timed: dict[str, list[tuple[PlanResult, float]]] = {"ff": [], "auto": [], "optimal": []}
        for k in range(max(3, reps)):
            for mode in ("ff", "auto") if k % 2 == 0 else ("auto", "ff"):  # neither always runs first
                timed[mode].append(_timed(planner, (d, p), mode, 60.0))
        timed["optimal"].append(_timed(planner, (d, p), "optimal", 20.0))
        while timed["optimal"][0][1] < 2.0 and len(timed["optimal"]) < reps:
            timed["optimal"].append(_timed(planner, (d, p), "optimal", 20.0))
        for mode, runs in timed.items():
            runs.sort(key=lambda r: r[1])
            row[mode] = runs[len(runs) // 2]
        fd = {k: fd_driver(t.domain_text, t.problem_text, a, fd_cap) for k, a in FD_SAT.items()}
        ff_t = row["ff"][1] if row["ff"][0].ok else math.inf
        opt_t = row["optimal"][1] if row["optimal"][0].ok else math.inf
        best = min(s for s, _ in fd.values())
        cells = " ".join(
            f"{(str(ln) if ln >= 0 else '-'):>4} {s:6.2f}{'+' if ln == -2 else ' '}  " for s, ln in fd.values()
        )
        print(
            f"{n + 4:>7} {n:>5} | {_cell(*row['ff'])} {row['ff'][0].translate_s:8.2f} | {_cell(*row['auto'])} "
            f"{_cell(*row['optimal'])} {row['auto'][1] / min(ff_t, opt_t):9.2f} | {cells} | {ff_t / best:5.2f}",
            flush=True,
        )
    print("(FD columns: plan length and seconds through fast-downward.py; '+': killed at the cap, at least that slow)")


def _cold(dom: str, prob: str, mode: str, reps: int) -> list[float]:
    out = []
    for _ in range(reps):
        t0 = time.monotonic()
        solve_cold(dom, prob, mode, 20)
        out.append((time.monotonic() - t0) * 1000)
    return out


def _timed(planner: Planner, task: tuple[Any, Any], mode: str, timeout: float) -> tuple[PlanResult, float]:
    t0 = time.monotonic()
    res = planner.plan(*task, mode, timeout)
    return res, time.monotonic() - t0


def concurrency(planner: Planner, clients: int = 8, timeout: float = 3.0) -> None:
    """``clients`` requests at once (half easy, half needing more than ``timeout``)."""
    easy, hard = paper_tasks()["tower4"][:2], towers(14)
    t0 = time.monotonic()
    with ThreadPoolExecutor(clients) as ex:
        answers = list(ex.map(lambda i: _timed(planner, hard if i % 2 else easy, "optimal", timeout), range(clients)))
    wall = time.monotonic() - t0
    counts = collections.Counter(r.outcome.value for r, _ in answers)
    queued = sum("planning queue" in r.message for r, _ in answers)
    latest = max(took for _, took in answers)
    print(
        f"\nconcurrency: {clients} clients x {timeout:.0f} s timeout on {planner.worker.size} workers: all answered "
        f"in {wall:.2f} s (latest {latest:.2f} s); outcomes {dict(counts)}, {queued} timed out in the queue",
        flush=True,
    )


def soak_task(rng: random.Random) -> tuple[Any, Problem]:
    """A random 4-position tabletop with 1-16 cubes (5-20 objects): random stacks → random stacks."""
    n = rng.randint(1, 16)
    cubes = [f"c{i}" for i in range(1, n + 1)]

    def layout() -> dict[str, list[tuple[str, str]]]:
        order = cubes[:]
        rng.shuffle(order)
        stacks: dict[str, list[tuple[str, str]]] = {}
        for c in order:
            stacks.setdefault(rng.choice(POS4), []).append((c, "cube"))
        return stacks

    goal_state = scene(POS4, layout())
    goals = [Literal(a) for a in sorted(goal_state.atoms, key=str) if a.predicate == "on"]
    picked = frozenset(rng.sample(goals, max(1, min(len(goals), rng.randint(1, 6)))))
    return MOVE, Problem(f"soak{n}", scene(POS4, layout()), picked)


def soak(planner: Planner, calls: int, clients: int, seed: int, timeout: float = 4.0) -> int:
    """``calls`` random requests from ``clients`` threads; returns the exit code (1: a hung worker
    or an answer later than its timeout + 1 s)."""
    rng = random.Random(seed)
    jobs = [(soak_task(rng), rng.choice(("auto", "ff", "optimal"))) for _ in range(calls)]
    t0 = time.monotonic()
    with ThreadPoolExecutor(clients) as ex:
        answers = list(ex.map(lambda j: _timed(planner, j[0], j[1], timeout), jobs))
    wall = time.monotonic() - t0
    counts = collections.Counter(r.outcome.value for r, _ in answers)
    hung = sum("hung" in r.message for r, _ in answers)
    late = [took for _, took in answers if took > timeout + 1.0]
    bad = [r for r, _ in answers if r.outcome not in (Outcome.PLAN, Outcome.GOAL_TRUE, Outcome.TIMEOUT)]
    times = sorted(took for _, took in answers)
    print(
        f"\nsoak: {calls} calls ({clients} clients, seed {seed}, 5-20 objects, {timeout:.0f} s timeout, "
        f"{planner.worker.size} workers) in {wall:.0f} s: outcomes {dict(sorted(counts.items()))}; "
        f"hung {hung}; later than timeout + 1 s: {len(late)}; p50 {times[len(times) // 2]:.2f} s, "
        f"max {times[-1]:.2f} s; worker starts {planner.worker.starts}",
        flush=True,
    )
    for r in bad[:5]:
        print(f"  unexpected {r.outcome.value}: {r.message[:200]}")
    return 1 if hung or late or bad else 0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--no-cold", action="store_true")
    ap.add_argument("--no-driver", action="store_true")
    ap.add_argument("--no-table", action="store_true", help="skip the latency table")
    ap.add_argument("--no-scaling", action="store_true", help="skip the scaling table")
    ap.add_argument("--sizes", default="1,2,4,6,8,10,12,15,20,26", help="CUBEs per scaling row (objects = CUBEs + 4)")
    ap.add_argument("--fd-cap", type=float, default=30.0, help="seconds after which an FD run is killed")
    ap.add_argument("--soak", type=int, default=0, metavar="N", help="N random requests (issue 17: 500)")
    ap.add_argument("--soak-clients", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    planner = Planner()
    planner.worker.start()
    code = 0
    try:
        if not args.no_table:
            table(planner, args.reps, not args.no_cold, not args.no_driver)
        if not args.no_scaling:
            scaling(planner, [int(x) for x in args.sizes.split(",")], args.fd_cap, max(1, min(3, args.reps)))
        concurrency(planner)
        if args.soak:
            code = soak(planner, args.soak, args.soak_clients, args.seed)
    finally:
        planner.close()
    sys.exit(code)


if __name__ == "__main__":
    main()
