#!/usr/bin/env python3
"""Read an ``IROPRO_TRACE=1`` run's trace.jsonl and list every release: where each carried object
was let go, where it came to rest, and how far it moved after the gripper let go of it.

Why: a tower that ends a centimetre off, or falls, was either placed off or knocked after the
release (by the opening fingers or the retreat). This tells the two apart without a viewer.

Usage: python tools/trace_releases.py RUN_DIR [--arm left]
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

HELD = 0.012  # m: an object this close to where it was relative to the endpoint moves with it


def releases(rows: list[dict], arm: str) -> list[dict]:
    out = []
    names = sorted(rows[0]["objects"])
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


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--arm", default="left")
    a = ap.parse_args()
    rows = [json.loads(l) for l in (a.run_dir / "trace.jsonl").read_text().splitlines() if l.strip()]
    print("| object | carried from (s) | let go (s) | let go at | rest | moved after (mm) | dropped (mm) |")
    print("|---|---|---|---|---|---|---|")
    for r in releases(rows, a.arm):
        print(
            f"| {r['object']} | {r['carried_from']:.1f} | {r['let_go']:.1f} | {r['let_go_at']} | {r['rest']} | "
            f"{r['moved_after_mm']} | {r['dropped_mm']} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
