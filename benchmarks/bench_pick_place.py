#!/usr/bin/env python3
"""Benchmark: pick-and-place success rate and time per action in baxter_sim (issue 4, item 7).

20 seeded placements of cube1 (tests/data/grasp_scene.yaml) with the suction arm: each trial
detects the scene (TESTS/BENCHMARKS-ONLY ground truth, so only execution is measured), binds a
move program (grasp at the object's top face, release 5 mm above the target with the held
height anchored — what a demonstration records) to a random reachable table spot, runs it
through :class:`ProgramExecutor`, and counts a success when the cube rests upright within 2 cm of
the target and nothing is held. Target: >= 95 %. Time per action is reported in sim time and
wall time; sim-time mode (default) runs the simulator faster than real time.

Usage: python benchmarks/bench_pick_place.py [--trials 20] [--seed 0] [--mode sim|wall]
"""

from __future__ import annotations

import argparse
import math
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from iropro_baxter.core.tabletop import TABLE, position_xy  # noqa: E402
from iropro_testbed.rosproc import PrivateMaster, Proc, first_message, wait_until  # noqa: E402

SCENE = ROOT / "tests" / "data" / "grasp_scene.yaml"
TABLE_Z = TABLE.top_z
X_RANGE, Y_RANGE = (0.60, 0.76), (-0.36, -0.08)
KEEP_OUT = {"base1": position_xy()["posM"]}  # other objects the targets avoid (base1 is on posM)


def targets(n: int, seed: int, start: tuple[float, float]) -> list[tuple[float, float]]:
    """Seeded spots at least 10 cm from the other objects and 8 cm from the previous spot."""
    rng = random.Random(seed)
    out, prev = [], start
    while len(out) < n:
        p = (rng.uniform(*X_RANGE), rng.uniform(*Y_RANGE))
        if all(math.dist(p, q) > 0.10 for q in KEEP_OUT.values()) and math.dist(p, prev) > 0.08:
            out.append(p)
            prev = p
    return out


def run(trials: int, seed: int, mode: str) -> list[dict]:
    with tempfile.TemporaryDirectory() as tmp, PrivateMaster(Path(tmp)) as master:
        master.export()
        from baxter_core_msgs.msg import AssemblyState

        sim = Proc(
            [
                "roslaunch",
                "iropro_baxter",
                "sim.launch",
                f"scene:={SCENE}",
                "kinect:=false",
                f"sim_time:={'true' if mode == 'sim' else 'false'}",
            ],
            master.env,
            Path(tmp) / "sim.log",
        )
        try:
            import rosgraph
            import rospy

            # /use_sim_time must be set before init_node (rospy reads it once): all waits then run on /clock
            rosgraph.Master("/bench_pick_place").setParam("/use_sim_time", mode == "sim")
            rospy.init_node("bench_pick_place", disable_signals=True)
            wait_until(lambda: first_message("/robot/state", AssemblyState, 0.5) is not None, 90.0, "/robot/state")
            return _trials(trials, seed)
        finally:
            sim.stop()


def _trials(trials: int, seed: int) -> list[dict]:
    import rospy

    from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program
    from iropro_baxter.core.geometry import top_down
    from iropro_baxter.execution.program_executor import ExecutionError, ProgramExecutor
    from iropro_baxter.robot.io import RosRobotIO
    from iropro_testbed.ground_truth_world import perceived_from_truth
    from iropro_testbed.sim_tools import ground_truth, reset_sim

    q = top_down(0.0)
    program = Program(
        "right",
        (
            GripperStep(False),
            PoseKeyframe("obj", ((0.0, 0.0, 0.0), q)),
            GripperStep(True),
            PoseKeyframe("to", ((0.0, 0.0, 0.005), q)),
            GripperStep(False),
        ),
    )
    from iropro_baxter import compose

    io, motion = compose.motion_service(RosRobotIO())  # every motion planned and checked, as the product
    ex = ProgramExecutor(io, motion=motion)
    start = tuple(ground_truth()["objects"]["cube1"]["position"][:2])
    rows = []
    for i, (x, y) in enumerate(targets(trials, seed, start), 1):  # type: ignore[arg-type]
        scene = perceived_from_truth(ground_truth(), {"dst": (x, y)})
        t0, s0 = time.monotonic(), rospy.get_time()
        err = ""
        try:
            ex.run(program, scene.landmarks, {"obj": "cube1", "to": "dst"})
        except ExecutionError as e:
            err = str(e)
        wall, simt = time.monotonic() - t0, rospy.get_time() - s0
        gt = ground_truth()
        cube = gt["objects"]["cube1"]["position"]
        d = math.dist(cube[:2], (x, y))
        ok = not err and d < 0.02 and abs(cube[2] - (TABLE_Z + 0.025)) < 0.01 and gt["grasped"]["right"] is None
        rows.append({"trial": i, "target": (x, y), "error_m": d, "ok": ok, "wall_s": wall, "sim_s": simt, "why": err})
        print(
            f"{i:3d}  ({x:.3f}, {y:+.3f})  {'ok  ' if ok else 'FAIL'}  {d * 100:5.1f} cm  "
            f"sim {simt:5.1f} s  wall {wall:5.1f} s  {err[:70]}",
            flush=True,
        )
        if not ok:  # start the next trial from a known scene
            reset_sim()
            io.robot.enable()
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--mode", choices=("sim", "wall"), default="sim")
    a = ap.parse_args()
    t0 = time.monotonic()
    rows = run(a.trials, a.seed, a.mode)
    ok = [r for r in rows if r["ok"]]
    rate = 100.0 * len(ok) / max(1, len(rows))
    print(f"\npick-and-place, {a.mode} clock, seed {a.seed}, suction arm, cube1")
    print(f"{'metric':28s} {'value':>12s}")
    print(f"{'success':28s} {len(ok):>5d}/{len(rows):<3d} {rate:5.1f} %  (target >= 95 %)")
    for key, name in (("sim_s", "sim time per action (s)"), ("wall_s", "wall time per action (s)")):
        vals = [r[key] for r in rows]
        print(f"{name:28s} p50 {statistics.median(vals):6.2f}  max {max(vals):6.2f}")
    if ok:
        print(
            f"{'placement error (cm)':28s} p50 {100 * statistics.median(r['error_m'] for r in ok):6.2f}  "
            f"max {100 * max(r['error_m'] for r in ok):6.2f}"
        )
    print(f"{'total wall (s)':28s} {time.monotonic() - t0:12.1f}")
    sys.exit(0 if rate >= 95.0 else 1)


if __name__ == "__main__":
    main()
