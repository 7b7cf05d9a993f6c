#!/usr/bin/env python3
"""Perception benchmark: seeded random scenes rendered in-process (no ROS), scored against truth.

Prints a table: exact predicate-set match rate, type accuracy and box centre error, without
and with Kinect noise, and the latency of render, segmentation and inference at 640×480.
Targets (issue 3): ≥ 99 % exact match without noise, ≥ 95 % with noise, detection ≤ 150 ms p50.

Usage: ``python benchmarks/bench_perception.py [--scenes 100] [--width 640 --height 480]``
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from baxter_sim.camera import Intrinsics, KinectCamera, NoiseModel, optical_pose  # noqa: E402
from baxter_sim.kinect_scenes import ground_truth, make_world, match_names, random_scene, rename_state  # noqa: E402
from iropro_baxter.core.perception import Perceiver, make_cloud  # noqa: E402

OPTICAL = "camera_rgb_optical_frame"


def run(n: int, noise: bool, width: int, height: int) -> dict[str, float]:
    exact = typed = total_objs = 0
    errs: list[float] = []
    t_render: list[float] = []
    t_seg: list[float] = []
    t_inf: list[float] = []
    for seed in range(n):
        w = make_world(random_scene(seed))
        cam = KinectCamera(intrinsics=Intrinsics.kinect(width, height), noise=NoiseModel(enabled=noise, seed=seed))
        cam.attach(w)
        t0 = time.perf_counter()
        f = cam.render(w)
        t_render.append(time.perf_counter() - t0)
        per = Perceiver()
        p = per.detect(make_cloud(f.xyz, f.rgb, OPTICAL), {OPTICAL: optical_pose()})
        t_seg.append(per.timings.unpack + per.timings.segmentation)
        t_inf.append(per.timings.inference)
        truth = ground_truth(w)
        objs = {k: lm.position for k, lm in p.landmarks.items() if lm.type != "position"}
        m = match_names(objs, truth.centers)
        exact += rename_state(p.state, m) == truth.state
        for pn, tn in m.items():
            typed += p.state.objects[pn] == truth.state.objects[tn]
            errs.append(1000.0 * math.dist(objs[pn], truth.centers[tn]))
        total_objs += len(truth.centers)
        w.pb.disconnect()
    return {
        "exact": 100.0 * exact / n,
        "types": 100.0 * typed / max(total_objs, 1),
        "err_mean": float(np.mean(errs)),
        "err_p95": float(np.percentile(errs, 95)),
        "render": 1000 * float(np.median(t_render)),
        "seg": 1000 * float(np.median(t_seg)),
        "inf": 1000 * float(np.median(t_inf)),
        "detect": 1000 * float(np.median(np.add(t_render, np.add(t_seg, t_inf)))),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=100)
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    a = ap.parse_args()
    print(f"perception benchmark: {a.scenes} seeded scenes, {a.width}×{a.height}")
    print(
        "| noise | exact match % | type acc % | centre err mean / p95 (mm) | render p50 (ms) | "
        "segmentation p50 (ms) | inference p50 (ms) | detect p50 (ms) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for noise in (False, True):
        r = run(a.scenes, noise, a.width, a.height)
        print(
            f"| {'kinect' if noise else 'none'} | {r['exact']:.1f} | {r['types']:.1f} | "
            f"{r['err_mean']:.1f} / {r['err_p95']:.1f} | {r['render']:.0f} | {r['seg']:.0f} | {r['inf']:.2f} | "
            f"{r['detect']:.0f} |"
        )


if __name__ == "__main__":
    main()
