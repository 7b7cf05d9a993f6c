#!/usr/bin/env python3
"""Benchmark: collision-free arm motion (issue 15 item 7): planning time, path length, and contacts
when the planned trajectories are executed in the simulator's physics.

Random scenes of 3-12 objects (BASE, CUBE, ROOF; stacks up to 5 high) on the default table; in
each, random start/goal pairs for both arms: the IK (baxter_sim's solver: benchmarks and tests
only) of random gripper-down poses over the table, kept when both configurations are free in the
planning scene (a query from or into a collision is not a motion). The planning scene is built
from the simulator's ground truth (this measures motion, not perception), the other arm at its
neutral pose. Each motion is planned with :class:`iropro_baxter.motion.planner.MotionPlanner`
(the straight joint segment if free, else a raised-shoulder via point, else OMPL RRTConnect;
budget 1 s), then its trajectory is streamed at 100 Hz (RAW_POSITION set-points) to a fresh
in-process ``baxter_sim.world.SimWorld`` (DIRECT), and every robot contact with an object or the
table is counted (target: 0). Control: each blocked straight segment is also executed unplanned,
to show that the count sees contacts.

Targets (issue 15): p50 <= 30 ms, p95 <= 200 ms per motion on this 2-core machine.

Usage: python benchmarks/bench_motion.py [--pairs 500] [--seed 0] [--budget 1.0] [--no-exec]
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

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "motion"))

from motionkit import ik_solver  # noqa: E402

from baxter_sim.scene import parse_scene  # noqa: E402
from baxter_sim.world import SimWorld  # noqa: E402
from iropro_baxter.core import baxter as rm  # noqa: E402
from iropro_baxter.core.planning_scene import Box, PlanningScene  # noqa: E402
from iropro_baxter.core.tabletop import TABLE  # noqa: E402
from iropro_baxter.core.trajectory import time_parameterize  # noqa: E402
from iropro_baxter.motion.errors import MotionError  # noqa: E402
from iropro_baxter.motion.planner import MotionPlan, MotionPlanner  # noqa: E402

PAIRS_PER_SCENE = 10
X_RANGE = (0.45, 0.88)
Y_REACH = {"left": (-0.20, 0.45), "right": (-0.45, 0.20)}  # each arm's own side and a bit across
HEIGHTS = (1, 1, 1, 2, 2, 3, 4, 5)  # stack heights drawn from this list


def random_scene(rng: np.random.Generator) -> dict:
    """A simulator scene of 3-12 objects in stacks of 1-5 at random places (>= 14 cm apart)."""
    n = int(rng.integers(3, 13))
    objects: list[dict] = []
    centres: list[tuple[float, float]] = []
    k = 0
    while k < n:
        for _ in range(200):
            xy = (float(rng.uniform(0.42, 0.92)), float(rng.uniform(-0.5, 0.5)))
            if all(math.dist(xy, c) >= 0.14 for c in centres):
                break
        else:
            break
        centres.append(xy)
        h = min(int(rng.choice(HEIGHTS)), n - k)
        yaw = float(rng.uniform(-math.pi / 2, math.pi / 2))
        below = None
        for level in range(h):
            top = level == h - 1
            kind = str(rng.choice(["CUBE", "ROOF", "BASE"] if top else ["CUBE", "CUBE", "BASE"]))
            k += 1
            obj: dict = {"name": f"obj{k}", "type": kind, "yaw": yaw}
            obj.update({"on": below} if below else {"xy": list(xy)})
            objects.append(obj)
            below = obj["name"]
    return {"objects": objects}


def planning_scene(world: SimWorld, scene: dict) -> PlanningScene:
    """Boxes from the simulator's ground truth; supports from the scene file (for the words)."""
    support = {o["name"]: o.get("on") for o in scene["objects"]}
    boxes = {
        n: Box(n, t.type.lower(), t.position, t.orientation_xyzw, t.dims, support[n])
        for n, t in world.objects().items()
    }
    return PlanningScene(objects=boxes)


def sample_free(planner: MotionPlanner, solver, arm: str, sc: PlanningScene, rng: np.random.Generator):  # type: ignore[no-untyped-def]
    """A free IK configuration of a random gripper-down pose over the table (None after 60 tries)."""
    from iropro_baxter.core.geometry import top_down

    names = rm.arm_joint_names(arm)
    for _ in range(60):
        xyz = (rng.uniform(*X_RANGE), rng.uniform(*Y_REACH[arm]), TABLE.top_z + rng.uniform(0.03, 0.35))
        r = solver.solve(arm, xyz, top_down(float(rng.uniform(-math.pi / 2, math.pi / 2))))
        if not r.valid:
            continue
        q = [r.joints[n] for n in names]
        if planner.check(arm, q, sc) is None:
            return q
    return None


def execute(world: SimWorld, plan: MotionPlan, hold_ticks: int = 50) -> tuple[set[tuple[str, str]], float, float]:
    """Stream the trajectory at 100 Hz; (robot-object/table contacts, max tracking error rad,
    final error rad)."""
    pb, arm = world.pb, plan.arm
    names = rm.arm_joint_names(arm)
    link_name = {i: n for n, i in world.link_index.items()}
    obstacles = {b: n for n, b in world.bodies.items()}
    obstacles[world.table] = "table"
    hits: set[tuple[str, str]] = set()
    worst = 0.0
    samples = plan.sample(1.0 / world.dt)
    for k in range(len(samples) + hold_ticks):
        target = samples[min(k, len(samples) - 1)].positions
        world.arm(arm).set_positions(dict(zip(names, target)), raw=True)
        world.step()
        q = np.array([world.joint_state()[1][world.joint_state()[0].index(n)] for n in names])
        if k < len(samples):
            worst = max(worst, float(np.abs(q - np.array(samples[min(k + 1, len(samples) - 1)].positions)).max()))
        for c in pb.getContactPoints(bodyA=world.robot):
            if c[2] in obstacles and c[8] < 0.0:
                hits.add((link_name.get(c[3], str(c[3])), obstacles[c[2]]))
    final = float(np.abs(q - np.array(samples[-1].positions)).max())
    return hits, worst, final


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=500, help="start/goal pairs (both arms alternate)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--budget", type=float, default=1.0, help="planning budget per motion (s)")
    parser.add_argument("--no-exec", action="store_true", help="plan only (no simulator execution)")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    solver = ik_solver()
    planner = MotionPlanner()
    rows: list[dict] = []
    rejected = 0
    t_start = time.perf_counter()
    scene_no, tried = 0, 0
    while len(rows) < args.pairs:
        scene = random_scene(rng)
        scene_no += 1
        world = SimWorld(BulletClient(pybullet.DIRECT), parse_scene(scene))
        for _ in range(30):  # let the piles settle before taking the truth
            world.step()
        sc = planning_scene(world, scene)
        world.pb.disconnect()
        for _ in range(min(PAIRS_PER_SCENE, args.pairs - len(rows))):
            arm = rm.SIDES[tried % 2]
            tried += 1
            qs, qg = sample_free(planner, solver, arm, sc, rng), sample_free(planner, solver, arm, sc, rng)
            if qs is None or qg is None:
                rejected += 1
                continue
            row: dict = {"arm": arm, "objects": len(sc.objects), "scene": scene_no}
            t0 = time.perf_counter()
            try:
                plan = planner.plan(arm, qs, qg, sc, budget=args.budget)
            except MotionError as e:
                row.update(ok=False, ms=(time.perf_counter() - t0) * 1e3, error=str(e))
                rows.append(row)
                continue
            straight = float(np.linalg.norm(np.subtract(qg, qs)))
            row.update(
                ok=True,
                ms=(time.perf_counter() - t0) * 1e3,
                method=plan.method,
                checks=plan.checks,
                ratio=plan.trajectory.path.length / straight if straight > 1e-9 else 1.0,
                duration=plan.trajectory.duration,
            )
            if not args.no_exec:
                world = SimWorld(BulletClient(pybullet.DIRECT), parse_scene(scene))
                for _ in range(30):
                    world.step()
                world.reset_arm_positions(arm, dict(zip(rm.arm_joint_names(arm), qs)))
                hits, worst, final = execute(world, plan)
                world.pb.disconnect()
                row.update(hits=sorted(hits), track=worst, final=final)
                if plan.method != "direct":  # control: the blocked straight segment, unplanned, does hit
                    world = SimWorld(BulletClient(pybullet.DIRECT), parse_scene(scene))
                    for _ in range(30):
                        world.step()
                    world.reset_arm_positions(arm, dict(zip(rm.arm_joint_names(arm), qs)))
                    raw = MotionPlan(arm, (tuple(qs), tuple(qg)), time_parameterize([qs, qg]), "raw", 0.0, 0)
                    row["control_hits"] = sorted(execute(world, raw)[0])
                    world.pb.disconnect()
            rows.append(row)
    report(rows, rejected, time.perf_counter() - t_start, planner, args)
    solver.close()
    planner.close()


def _pct(v: list[float], p: float) -> float:
    return float(np.percentile(v, p)) if v else float("nan")


def report(rows: list[dict], rejected: int, wall: float, planner: MotionPlanner, args: argparse.Namespace) -> None:
    ok = [r for r in rows if r["ok"]]
    ms = [r["ms"] for r in rows]
    print(
        f"bench_motion: {len(rows)} motions (seed {args.seed}, budget {args.budget:.1f} s), "
        f"{len({r['scene'] for r in rows})} scenes of 3-12 objects, {wall:.0f} s wall; "
        f"{rejected} pairs skipped (no free IK pose in 60 tries)"
    )
    print(
        f"{'':<22} {'n':>5} {'success':>8} {'p50 ms':>8} {'p95 ms':>8} {'max ms':>8} {'checks p50':>10} "
        f"{'len/straight p50':>16} {'p95':>6}"
    )
    groups = [
        ("all", rows),
        ("left (claw)", [r for r in rows if r["arm"] == "left"]),
        ("right (suction)", [r for r in rows if r["arm"] == "right"]),
        ("direct (straight)", [r for r in ok if r["method"] == "direct"]),
        ("via (2 segments)", [r for r in ok if r["method"] == "via"]),
        ("rrt (OMPL)", [r for r in ok if r["method"] == "rrt"]),
        ("failed", [r for r in rows if not r["ok"]]),
    ]
    for name, g in groups:
        if not g:
            continue
        t = [r["ms"] for r in g]
        good = [r for r in g if r["ok"]]
        ratio = [r["ratio"] for r in good]
        checks = [r["checks"] for r in good]
        print(
            f"{name:<22} {len(g):>5} {len(good) / len(g):>8.1%} {_pct(t, 50):>8.1f} {_pct(t, 95):>8.1f} "
            f"{max(t):>8.1f} {_pct(checks, 50):>10.0f} {_pct(ratio, 50):>16.2f} {_pct(ratio, 95):>6.2f}"
        )
    print(
        f"planning time over all motions: p50 {_pct(ms, 50):.1f} ms, p95 {_pct(ms, 95):.1f} ms "
        f"(targets 30 / 200 ms); {planner.checker.checks} collision checks"
    )
    for r in [r for r in rows if not r["ok"]][:5]:
        print(f"  failed ({r['arm']}, {r['objects']} objects): {r['error']}")
    if args.no_exec:
        return
    executed = [r for r in ok if "hits" in r]
    bad = [r for r in executed if r["hits"]]
    print(
        f"executed in baxter_sim: {len(executed)} trajectories, "
        f"{sum(r['duration'] for r in executed):.0f} s of motion; motions with a robot contact on an object "
        f"or the table: {len(bad)} (target 0)"
    )
    track = [r["track"] for r in executed]
    final = [r["final"] for r in executed]
    print(
        f"tracking error (commanded vs measured, rad): p50 {_pct(track, 50):.4f}, max {max(track, default=0):.4f}; "
        f"at the end (after 0.5 s): max {max(final, default=0):.4f}"
    )
    for r in bad[:10]:
        print(f"  contact ({r['arm']}, {r['method']}): {r['hits']}")
    control = [r for r in executed if "control_hits" in r]
    if control:
        print(
            f"control (the measurement sees contacts): the straight joint segments the planner found blocked, "
            f"executed unplanned, touched an object or the table in {sum(bool(r['control_hits']) for r in control)} "
            f"of {len(control)}"
        )


if __name__ == "__main__":
    main()
