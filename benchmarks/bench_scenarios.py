#!/usr/bin/env python3
"""Every shipped scenario, N seeds each: success rate, planning time, plan length, execution time,
and the objects disturbed (moved, tilted or dropped by a step that was not meant to move them).

Usage: python benchmarks/bench_scenarios.py [--repeat 10] [--seed 1] [--jobs N] [SCENARIO.yaml ...]
Each run is a full `iropro run` (own roscore, sim in sim-time mode, perception); see README.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def disturbed_column(res: list[dict]) -> str:
    """``none``, or in how many runs something was disturbed and the largest displacement, e.g.
    ``2/10 (max: c3 109 mm during demonstration stack-claw)`` (iropro_testbed/scenario/disturbed.py)."""
    found = [(d["moved_mm"], d["text"]) for r in res for d in r.get("disturbed", [])]
    if not found:
        return "none"
    runs = sum(bool(r.get("disturbed")) for r in res)
    return f"{runs}/{len(res)} (max: {max(found)[1]})".replace("|", "/")


def expected_cost(f: Path) -> float:
    """A rough size of one run of ``f``, to start the runs longest first (a long scenario
    started last keeps one stack busy while the others idle): ~12 s of sim time per
    demonstration and ~7 s per plan step (its length bound, else 3 per solve that executes a
    plan). A file that does not load sorts first, so its error shows at once."""
    from iropro_testbed.scenario.format import Demonstrate, SolveProblem, load_scenario

    try:
        sc = load_scenario(f)
    except Exception:
        return float("inf")
    steps = sum(
        (o.expect_length or o.max_length or 3)
        for o in sc.operations
        if isinstance(o, SolveProblem) and o.execute != "none" and o.expect_plan
    )
    return 12.0 * sum(isinstance(o, Demonstrate) for o in sc.operations) + 7.0 * steps


def run_scenario(f: Path, repeat: int, seed: int) -> tuple[str, list[str], bool]:
    """One ``iropro run`` of ``f`` (``repeat`` seeds from ``seed``, one stack): its table row, the
    failed runs in words, and whether every run passed."""
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "iropro_testbed.cli",
            "run",
            str(f),
            "--repeat",
            str(repeat),
            "--seed",
            str(seed),
            "--json",
        ],
        capture_output=True,
        text=True,
    )
    try:
        res = json.loads(out.stdout)
    except ValueError:
        return f"| {f.stem} | no result | - | - | - | - | - |", [f"{f.name}: no result\n{out.stderr[-2000:]}"], False
    ok = sum(r["ok"] for r in res)
    lengths = sorted({n for r in res for n in r.get("plan_lengths", [])})
    plan_t = [t for r in res for t in r.get("planning_s", [])]
    sim_t = [r.get("execution_sim_s", 0.0) for r in res if r["ok"]]
    wall_t = [r.get("execution_wall_s", 0.0) for r in res if r["ok"]]
    med = lambda xs: f"{statistics.median(xs):.2f}" if xs else "-"  # noqa: E731
    row = (
        f"| {res[0]['scenario']} | {ok}/{len(res)} | {','.join(map(str, lengths)) or '-'} | "
        f"{med(plan_t)} | {med(sim_t)} | {med(wall_t)} | {disturbed_column(res)} |"
    )
    failed = []
    for r in res:
        if not r["ok"]:
            why = r.get("error") or "; ".join(f"{c['what']}: {c['detail']}" for c in r["checks"] if not c["ok"])
            logs = f" (logs: {r['workdir']})" if r.get("workdir") else ""
            failed.append(f"  {r['scenario']} seed {r['seed']}: {why[:300]}{logs}")
    return row, failed, ok == len(res)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenarios", nargs="*", type=Path)
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument(
        "--jobs",
        type=int,
        default=(os.cpu_count() or 1) + 1,
        help="scenarios run at once, each on its own stack (default: one more than the cores, 3 on "
        "the 2-core machine: a run waits on its own stack's messages and renders part of the time, "
        "and a third stack fills those gaps; outcomes do not depend on the load: sim-time leases; "
        "the wall-clock columns then include the other runs' load). Measured, 6 scenarios x 3 "
        "seeds: 81-87 s with 3, 97-105 s with 2, 88 s with 4",
    )
    a = ap.parse_args()
    if a.jobs < 1:
        ap.error(f"--jobs must be at least 1, got {a.jobs}")
    files = a.scenarios or sorted((ROOT / "scenarios").glob("*.yaml"))
    rows = [
        "| scenario | success | plan length | planning p50 (s) | execution sim p50 (s) | execution wall p50 (s) "
        "| disturbed |",
        "|---|---|---|---|---|---|---|",
    ]
    t0 = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        order = sorted(files, key=expected_cost, reverse=True)  # longest first: no long tail at the end
        by_file = {f: pool.submit(run_scenario, f, a.repeat, a.seed) for f in order}
        futures = [by_file[f] for f in files]
        for fut in concurrent.futures.as_completed(futures):
            row, failed, _ok = fut.result()
            print("\n".join([*failed, row]), file=sys.stderr, flush=True)
        results = [fut.result() for fut in futures]  # the table in the files' order
    rows += [row for row, _f, _ok in results]
    print("\n".join(rows))
    print(f"\n{len(files)} scenario(s) x {a.repeat} seed(s), {a.jobs} at a time: {time.monotonic() - t0:.0f} s")
    return 0 if all(ok for _r, _f, ok in results) else 1


if __name__ == "__main__":
    sys.exit(main())
