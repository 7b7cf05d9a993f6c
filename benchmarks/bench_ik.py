"""IK latency and success rate of ``baxter_sim.ik.IKSolver`` (target: p50 <= 5 ms per solve).

Poses are the FK of uniformly random in-limit joint angles, so every pose is reachable and a
failure is the solver's. Scenarios:

* ``auto/neutral``: SEED_AUTO with the current angles at neutral (a fresh IK request);
* ``current/near``: SEED_CURRENT 0.1 rad from the answer (tracking a moving target);
* ``ns_map``: SEED_NS_MAP only (no seed given);
* ``unreachable``: 3 m away (must fail, and fast);
* ``far side``: gripper-down poses over the table on the other arm's side (x 0.45-0.9 m,
  y 0.25-0.65 m across, z from the table up 0.35 m): mostly just beyond the arm's reach, as the
  reach check asks them. Run with the solver's early stop (``agree=4``) and without
  (``agree=0``) on the same poses: how many solved with both, and how long the failures take.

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
    far_side(solver, Path(tmp), args.n, rng)
    solver.close()


def far_side(solver: IKSolver, tmp: Path, n: int, rng: np.random.Generator) -> None:
    """The ``far side`` rows: the same poses with and without the early stop."""
    from iropro_baxter.core.geometry import gripper_down_tilted

    exhaustive = IKSolver(write_urdf(tmp / "baxter_all.urdf", RobotConfig()), agree=0)
    print(f"{'far side':<14} {'arm':<6} {'n':>5} {'solved':>8} {'both':>6} {'fail p50 ms':>12} {'(all seeds)':>12}")
    for side in ("left", "right"):
        sign = -1.0 if side == "left" else 1.0
        poses = [
            ((rng.uniform(0.45, 0.9), sign * rng.uniform(0.25, 0.65), rng.uniform(-0.22, 0.13)), rng.uniform(-3, 3))
            for _ in range(n)
        ]
        fast, slow, fail_fast, fail_slow, both = 0, 0, [], [], 0
        for pos, yaw in poses:
            quat = gripper_down_tilted(yaw, 0.0)
            t = time.perf_counter()
            a = solver.solve(side, pos, quat).valid
            ta = time.perf_counter() - t
            t = time.perf_counter()
            b = exhaustive.solve(side, pos, quat).valid
            tb = time.perf_counter() - t
            fast, slow, both = fast + a, slow + b, both + (a and b)
            if not a:
                fail_fast.append(ta * 1e3)
            if not b:
                fail_slow.append(tb * 1e3)
        print(
            f"{'':<14} {side:<6} {n:>5} {fast:>4}/{slow:<3} {both:>6} "
            f"{np.median(fail_fast) if fail_fast else 0:>12.1f} {np.median(fail_slow) if fail_slow else 0:>12.1f}"
        )
    exhaustive.close()


if __name__ == "__main__":
    main()
