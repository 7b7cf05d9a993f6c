#!/usr/bin/env python3
"""Every shipped scenario, N seeds each: success rate, planning time, plan length, execution time,
and the objects disturbed (moved, tilted or dropped by a step that was not meant to move them).

Usage: python benchmarks/bench_scenarios.py [--repeat 10] [--seed 1] [SCENARIO.yaml ...]
Each run is a full `iropro run` (own roscore, sim in sim-time mode, perception); see README.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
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


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenarios", nargs="*", type=Path)
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    files = a.scenarios or sorted((ROOT / "scenarios").glob("*.yaml"))
    rows = [
        "| scenario | success | plan length | planning p50 (s) | execution sim p50 (s) | execution wall p50 (s) "
        "| disturbed |",
        "|---|---|---|---|---|---|---|",
    ]
    all_ok = True
    for f in files:
        out = subprocess.run(
            [
                sys.executable,
                "-m",
                "iropro_testbed.cli",
                "run",
                str(f),
                "--repeat",
                str(a.repeat),
                "--seed",
                str(a.seed),
                "--json",
            ],
            capture_output=True,
            text=True,
        )
        try:
            res = json.loads(out.stdout)
        except ValueError:
            print(f"{f.name}: no result\n{out.stderr[-2000:]}", file=sys.stderr)
            all_ok = False
            continue
        ok = sum(r["ok"] for r in res)
        all_ok &= ok == len(res)
        lengths = sorted({n for r in res for n in r.get("plan_lengths", [])})
        plan_t = [t for r in res for t in r.get("planning_s", [])]
        sim_t = [r.get("execution_sim_s", 0.0) for r in res if r["ok"]]
        wall_t = [r.get("execution_wall_s", 0.0) for r in res if r["ok"]]
        med = lambda xs: f"{statistics.median(xs):.2f}" if xs else "-"  # noqa: E731
        rows.append(
            f"| {res[0]['scenario']} | {ok}/{len(res)} | {','.join(map(str, lengths)) or '-'} | "
            f"{med(plan_t)} | {med(sim_t)} | {med(wall_t)} | {disturbed_column(res)} |"
        )
        for r in res:
            if not r["ok"]:
                why = r.get("error") or "; ".join(f"{c['what']}: {c['detail']}" for c in r["checks"] if not c["ok"])
                print(f"  {r['scenario']} seed {r['seed']}: {why[:300]}", file=sys.stderr)
        print(rows[-1], file=sys.stderr, flush=True)
    print("\n".join(rows))
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main())
