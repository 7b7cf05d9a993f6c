#!/usr/bin/env python3
"""Planner latency per task and mode: warm worker (translator imported once) vs cold (a fresh
worker per call, i.e. interpreter start-up + imports) vs the plain ``fast-downward.py`` driver.

Why: the product target is p50 ≤ 30 ms end to end on the paper's problems; the table shows
whether the warm worker delivers it and what the plan lengths per mode are.
Usage: ``.venv/bin/python benchmarks/bench_planner.py [--reps 5] [--no-cold] [--no-driver]``
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "planning"))
sys.path.insert(0, str(ROOT))

from paper_tasks import hanoi, paper_tasks, towers  # noqa: E402

from iropro_baxter.core.pddl import to_pddl  # noqa: E402
from iropro_baxter.core.planning import Planner  # noqa: E402
from iropro_baxter.core.planning.backends import FF_SEARCH, solve_cold  # noqa: E402
from iropro_baxter.core.planning.worker import downward_binary  # noqa: E402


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
            subprocess.run([sys.executable, str(drv), str(d), str(p), "--evaluator", "h=ff()", "--search", FF_SEARCH],
                           cwd=tmp, capture_output=True, timeout=60)
            out.append(time.monotonic() - t0)
    return statistics.median(out) * 1000


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--no-cold", action="store_true")
    ap.add_argument("--no-driver", action="store_true")
    args = ap.parse_args()
    tasks = {k: (d, p) for k, (d, p, _) in paper_tasks().items()}
    for n in (4, 6, 8):
        tasks[f"hanoi{n}"] = hanoi(n)
    for n in (6, 8):
        tasks[f"towers{n}_k4"] = towers(n)
    planner = Planner()
    planner.worker.start()
    print(f"{'task':<18} {'mode':<8} {'len':>4} {'warm p50 ms':>12} {'cold p50 ms':>12} {'FD driver ms':>13}")
    for name, (d, p) in tasks.items():
        t = to_pddl(d, p)
        for mode in ("auto", "ff", "optimal"):
            warm, length = [], -1
            for _ in range(args.reps):
                r = planner.plan(d, p, mode, timeout=20)
                warm.append(r.total_s)
                length = len(r.steps) if r.ok else -1
            cold = "-" if args.no_cold else \
                f"{statistics.median(_cold(t.domain_text, t.problem_text, mode, max(1, args.reps // 2))):.0f}"
            drv = "-" if args.no_driver or mode != "ff" else f"{driver_ms(t.domain_text, t.problem_text, max(1, args.reps // 2)):.0f}"
            print(f"{name:<18} {mode:<8} {length:>4} {statistics.median(warm) * 1000:>12.0f} {cold:>12} {drv:>13}",
                  flush=True)
    planner.close()


def _cold(dom: str, prob: str, mode: str, reps: int) -> list[float]:
    out = []
    for _ in range(reps):
        t0 = time.monotonic()
        solve_cold(dom, prob, mode, 20)
        out.append((time.monotonic() - t0) * 1000)
    return out


if __name__ == "__main__":
    main()
