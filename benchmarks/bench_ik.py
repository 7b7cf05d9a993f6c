"""IK latency and success rate of ``baxter_sim.ik.IKSolver`` (target: p50 <= 5 ms per solve).

Poses are the FK of uniformly random in-limit joint angles, so every pose is reachable and a
failure is the solver's. Scenarios:

* ``auto/neutral``: SEED_AUTO with the current angles at neutral (a fresh IK request);
* ``current/near``: SEED_CURRENT 0.1 rad from the answer (tracking a moving target);
* ``ns_map``: SEED_NS_MAP only (no seed given);
* ``unreachable``: 3 m away (must fail, and fast).

Run: ``.venv/bin/python benchmarks/bench_ik.py [--n 300]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from baxter_sim.ik import SEED_AUTO, SEED_CURRENT, SEED_NS_MAP, IKSolver  # noqa: E402
from iropro_baxter.core.baxter import ARM_LIMITS, ARM_SUFFIXES, NEUTRAL, RobotConfig, arm_joint_names, write_urdf  # noqa: E402

LOWER = np.array([ARM_LIMITS[s][0] for s in ARM_SUFFIXES])
UPPER = np.array([ARM_LIMITS[s][1] for s in ARM_SUFFIXES])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=300, help="poses per arm and scenario")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        solver = IKSolver(write_urdf(Path(tmp) / "baxter.urdf", RobotConfig()))
        print(f"IKSolver start-up: {(time.perf_counter() - t0) * 1e3:.0f} ms")
    rng = np.random.default_rng(2024)
    print(f"{'scenario':<14} {'arm':<6} {'n':>5} {'p50 ms':>8} {'p95 ms':>8} {'max ms':>8} {'success':>8}")
    for scenario in ("auto/neutral", "current/near", "ns_map", "unreachable"):
        for side in ("left", "right"):
            names = arm_joint_names(side)
            times, ok = [], 0
            for _ in range(args.n):
                truth = rng.uniform(LOWER, UPPER)
                pos, quat = solver.fk(side, dict(zip(names, truth)))
                kwargs: dict = {}
                if scenario == "auto/neutral":
                    kwargs = dict(seed_mode=SEED_AUTO, current=dict(zip(names, NEUTRAL)))
                elif scenario == "current/near":
                    near = np.clip(truth + rng.uniform(-0.1, 0.1, 7), LOWER, UPPER)
                    kwargs = dict(seed_mode=SEED_CURRENT, current=dict(zip(names, near)))
                elif scenario == "ns_map":
                    kwargs = dict(seed_mode=SEED_NS_MAP)
                else:
                    pos = (3.0, 0.0, 0.0)
                t = time.perf_counter()
                res = solver.solve(side, pos, quat, **kwargs)
                times.append(time.perf_counter() - t)
                ok += res.valid
            ms = np.array(times) * 1e3
            print(
                f"{scenario:<14} {side:<6} {args.n:>5} {np.median(ms):>8.2f} {np.percentile(ms, 95):>8.2f} "
                f"{ms.max():>8.2f} {ok / args.n:>8.1%}"
            )
    solver.close()


if __name__ == "__main__":
    main()
