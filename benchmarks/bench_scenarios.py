#!/usr/bin/env python3
"""Every shipped scenario, N seeds each: success rate, planning time, plan length, execution time,
and the objects disturbed (moved, tilted or dropped by a step that was not meant to move them).

Usage: python benchmarks/bench_scenarios.py [--repeat 10] [--seed 1] [--jobs N] [SCENARIO.yaml ...]
Runs go in `--jobs` lanes, each one `iropro run` over its scenarios (one roscore, simulator in
sim-time mode and perception for the lane, reset between runs); see README.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import os
import statistics
import subprocess
import sys
import threading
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


def lanes(files: list[Path], jobs: int) -> list[list[Path]]:
    """``files`` split into at most ``jobs`` lanes of about equal :func:`expected_cost`, each
    longest first (the longest file goes to the least loaded lane, and so on).

    Why lanes: each lane is one ``iropro run`` over its files, so one stack (roscore, simulator,
    perception, fork server) serves all of them through the simulator's reset. One invocation per
    scenario started 21 stacks for the table; 3 lanes start 3."""
    cost = {f: expected_cost(f) for f in files}  # each file read once
    out: list[list[Path]] = [[] for _ in range(max(1, min(jobs, len(files))))]
    load = [0.0] * len(out)
    for f in sorted(files, key=cost.__getitem__, reverse=True):
        k = min(range(len(out)), key=lambda i: (load[i], i))
        out[k].append(f)
        load[k] += cost[f] if cost[f] != float("inf") else 0.0
    return [lane for lane in out if lane]


def no_result(name: str, detail: str = "") -> tuple[str, list[str], bool]:
    """The row of a scenario that gave no result (``detail``: what the lane printed)."""
    return (
        f"| {name} | no result | - | - | - | - | - |",
        [f"{name}: no result" + (f"\n{detail}" if detail else "")],
        False,
    )


def row_of(name: str, res: list[dict]) -> tuple[str, list[str], bool]:
    """The table row of scenario ``name``'s runs, the failed runs in words, and whether all passed."""
    if not res:
        return no_result(name)
    ok = sum(r["ok"] for r in res)
    lengths = sorted({n for r in res for n in r.get("plan_lengths", [])})
    plan_t = [t for r in res for t in r.get("planning_s", [])]
    sim_t = [r.get("execution_sim_s", 0.0) for r in res if r["ok"]]
    wall_t = [r.get("execution_wall_s", 0.0) for r in res if r["ok"]]
    med = lambda xs: f"{statistics.median(xs):.2f}" if xs else "-"  # noqa: E731
    row = (
        f"| {name} | {ok}/{len(res)} | {','.join(map(str, lengths)) or '-'} | "
        f"{med(plan_t)} | {med(sim_t)} | {med(wall_t)} | {disturbed_column(res)} |"
    )
    failed = []
    for r in res:
        if not r["ok"]:
            why = r.get("error") or "; ".join(f"{c['what']}: {c['detail']}" for c in r["checks"] if not c["ok"])
            logs = f" (logs: {r['workdir']})" if r.get("workdir") else ""
            failed.append(f"  {r['scenario']} seed {r['seed']}: {why[:300]}{logs}")
    return row, failed, ok == len(res)


def run_lane(files: list[Path], repeat: int, seed: int) -> dict[Path, tuple[str, list[str], bool]]:
    """One ``iropro run`` of ``files`` (``repeat`` seeds each from ``seed``, one stack): per file,
    its row, failed runs and whether all passed. Its per-run progress lines go to stderr as
    they come."""
    cmd = [sys.executable, "-m", "iropro_testbed.cli", "run", *map(str, files), "--repeat", str(repeat)]
    proc = subprocess.Popen(
        [*cmd, "--seed", str(seed), "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    tail: list[str] = []

    def relay() -> None:
        assert proc.stderr is not None
        for line in proc.stderr:
            tail[:] = [*tail[-40:], line]
            if line.startswith("iropro:"):
                print(line.rstrip(), file=sys.stderr, flush=True)

    reader = threading.Thread(target=relay, daemon=True)
    reader.start()
    assert proc.stdout is not None
    stdout = proc.stdout.read()  # not communicate(): it reads stderr too, beside the relay (it hung)
    proc.wait()
    reader.join(5.0)
    try:
        res = json.loads(stdout)
    except ValueError:
        err = "".join(tail)[-2000:]
        return {f: no_result(f.stem, err) for f in files}
    names = {f: _scenario_name(f) for f in files}
    return {f: row_of(names[f], [r for r in res if r["scenario"] == names[f]]) for f in files}


def _scenario_name(f: Path) -> str:
    """The ``name`` a scenario file gives its runs (the file's stem if it does not load)."""
    from iropro_testbed.scenario.format import load_scenario

    try:
        return load_scenario(f).name
    except Exception:
        return f.stem


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenarios", nargs="*", type=Path)
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument(
        "--jobs",
        type=int,
        default=(os.cpu_count() or 1) + 1,
        help="lanes run at once, each one iropro run (one stack) over its share of the scenarios (default: one more than the cores, 3 on "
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
    done: dict[Path, tuple[str, list[str], bool]] = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        futures = [pool.submit(run_lane, lane, a.repeat, a.seed) for lane in lanes(files, a.jobs)]
        for fut in concurrent.futures.as_completed(futures):
            for row, failed, _ok in fut.result().values():
                print("\n".join([*failed, row]), file=sys.stderr, flush=True)
            done.update(fut.result())
    results = [done[f] for f in files]  # the table in the files' order
    rows += [row for row, _f, _ok in results]
    print("\n".join(rows))
    print(f"\n{len(files)} scenario(s) x {a.repeat} seed(s), {a.jobs} at a time: {time.monotonic() - t0:.0f} s")
    return 0 if all(ok for _r, _f, ok in results) else 1


if __name__ == "__main__":
    sys.exit(main())
