"""Benchmark of SimWorld.step(): both arms moving (POSITION + VELOCITY streams), 6 objects.

Why: the emulator must run >= 10x real time *including* ROS publishing, so the physics core
alone should cost <= 0.15 ms (p50) per 10 ms tick at 100 Hz physics. Prints ms/tick p50/p95 and
the real-time factor.

Run: .venv/bin/python benchmarks/bench_sim_core.py [--ticks 3000] [--substeps 2]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from baxter_sim.scene import load_scene, scene_path  # noqa: E402
from baxter_sim.world import SimWorld  # noqa: E402


def run(ticks: int, substeps: int) -> dict[str, float]:
    """Step a six-object world ``ticks`` times with both arms in motion; return timing stats."""
    world = SimWorld(BulletClient(pybullet.DIRECT), load_scene(scene_path("six_objects")), substeps=substeps)
    left, right = world.arm("left"), world.arm("right")
    left.set_speed_ratio(0.6)
    costs = np.empty(ticks)
    for i in range(ticks):
        phase = i * world.dt
        left.set_positions({"left_s0": 0.5 * math.sin(phase), "left_e1": 1.0 + 0.3 * math.sin(2 * phase)})
        right.set_velocities({"right_s0": 0.3 * math.cos(phase), "right_w1": 0.5 * math.sin(phase)})
        if i % 200 == 0:
            world.set_fingers("left", 0.0 if (i // 200) % 2 else 100.0, 40.0)
        t0 = time.perf_counter()
        world.step()
        costs[i] = time.perf_counter() - t0
    world.pb.disconnect()
    ms = costs * 1e3
    return {
        "p50": float(np.percentile(ms, 50)),
        "p95": float(np.percentile(ms, 95)),
        "mean": float(ms.mean()),
        "rtf": world.dt * 1e3 / float(ms.mean()),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=3000)
    ap.add_argument("--substeps", type=int, nargs="*", default=[1, 2, 5])
    args = ap.parse_args()
    print(f"{'physics Hz':>10} {'p50 ms':>8} {'p95 ms':>8} {'mean ms':>8} {'RTF':>7}")
    for n in args.substeps:
        r = run(args.ticks, n)
        print(f"{100 * n:>10} {r['p50']:>8.3f} {r['p95']:>8.3f} {r['mean']:>8.3f} {r['rtf']:>7.1f}")


if __name__ == "__main__":
    main()
