#!/usr/bin/env python3
"""Read an ``IROPRO_TRACE=1`` run's trace.jsonl and list every release: which arm carried which
object, where it was let go, where it came to rest, and how far it moved after the gripper let go.

Why: a tower that ends a centimetre off, or falls, was either placed off or knocked after the
release (by the opening fingers or the retreat). This tells the two apart without a viewer.

The arm comes from the run: both arms' endpoints are in the trace, and a release is listed under
the arm whose endpoint the object moved with (a suction run's releases are the right arm's, a
claw run's the left's); ``--arm left|right`` keeps one. Gaps in the trace (the tracer got no CPU:
rows are meant to be 0.1 s of sim time apart) are listed after the table, since a release inside a
gap is seen late or not at all.

Usage: python tools/trace_releases.py RUN_DIR [--arm both|left|right]   (README "Expectations")
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

HELD = 0.012  # m: an object this close to where it was relative to the endpoint moves with it
ARMS = ("left", "right")
#: s between two rows above which the trace has a gap worth reporting (rows are 0.1 s apart).
GAP = 0.5


def releases(rows: list[dict], arm: str) -> list[dict]:
    """The releases by ``arm`` ('left', 'right' or 'both'), in time order."""
    if arm == "both":
        return sorted((r for a in ARMS for r in releases(rows, a)), key=lambda r: r["let_go"])
    out = []
    names = sorted(rows[0]["objects"]) if rows else []
    for n in names:
        carried_since = None
        for i in range(1, len(rows)):
            a, b = rows[i - 1], rows[i]
            ea, eb = a["endpoints"][arm], b["endpoints"][arm]
            oa, ob = a["objects"][n], b["objects"][n]
            ee_moved = math.dist(ea, eb) > 0.01
            rel_a = [oa[k] - ea[k] for k in range(3)]
            rel_b = [ob[k] - eb[k] for k in range(3)]
            with_ee = ee_moved and math.dist(rel_a, rel_b) < HELD and math.dist(oa, ob) > 0.01
            if with_ee and carried_since is None:
                carried_since = a["t"]
            elif carried_since is not None and not with_ee and ee_moved and math.dist(oa, ob) < 0.005:
                # let go at row i-1: follow the object for 3 s
                rest = next((r for r in rows[i:] if r["t"] >= b["t"] + 3.0), rows[-1])
                moved = math.dist(oa[:2], rest["objects"][n][:2])
                out.append(
                    {
                        "arm": arm,
                        "object": n,
                        "carried_from": carried_since,
                        "let_go": a["t"],
                        "let_go_at": [round(v, 4) for v in oa],
                        "rest": [round(v, 4) for v in rest["objects"][n]],
                        "moved_after_mm": round(1000 * moved, 1),
                        "dropped_mm": round(1000 * (oa[2] - rest["objects"][n][2]), 1),
                    }
                )
                carried_since = None
    return sorted(out, key=lambda r: r["let_go"])


def gaps(rows: list[dict], longer_than: float = GAP) -> list[tuple[float, float]]:
    """(start t, length s) of every stretch between two rows longer than ``longer_than``."""
    return [(a["t"], round(b["t"] - a["t"], 2)) for a, b in zip(rows, rows[1:]) if b["t"] - a["t"] > longer_than]


def report(rows: list[dict], arm: str = "both") -> str:
    """The table (and the gaps) as printed."""
    lines = [
        "| arm | object | carried from (s) | let go (s) | let go at | rest | moved after (mm) | dropped (mm) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    found = releases(rows, arm)
    for r in found:
        lines.append(
            f"| {r['arm']} | {r['object']} | {r['carried_from']:.1f} | {r['let_go']:.1f} | {r['let_go_at']} | "
            f"{r['rest']} | {r['moved_after_mm']} | {r['dropped_mm']} |"
        )
    if not found:
        lines.append(f"(no release by {'either arm' if arm == 'both' else 'the ' + arm + ' arm'} in {len(rows)} rows)")
    holes = gaps(rows)
    if holes:
        lines.append(
            f"trace gaps over {GAP} s (releases inside them may be missed): "
            + ", ".join(f"{d:.1f} s at {t:.1f} s" for t, d in holes)
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="releases in an IROPRO_TRACE=1 run's trace.jsonl")
    ap.add_argument("run_dir", type=Path, help="the run's directory (`logs:` of iropro run, `workdir` in --json)")
    ap.add_argument("--arm", choices=("both", *ARMS), default="both", help="only this arm's releases (default both)")
    a = ap.parse_args(argv)
    trace = a.run_dir / "trace.jsonl"
    if not trace.is_file():
        print(f"trace_releases: no {trace}; run the scenario with IROPRO_TRACE=1 iropro run ...")
        return 2
    rows = [json.loads(l) for l in trace.read_text().splitlines() if l.strip()]
    print(report(rows, a.arm))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
