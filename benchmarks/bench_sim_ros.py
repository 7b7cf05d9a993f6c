#!/usr/bin/env python3
"""Benchmark of baxter_sim over ROS: real-time factor, joint_states rate, IK service latency.

Targets (issue: Baxter substrate): >= 10x real time in sim-time mode with both arms moving and six
objects; >= 99 Hz /robot/joint_states in wall-clock mode; IK service <= 5 ms p50.
Each phase starts its own private roscore and `roslaunch iropro_baxter sim.launch`.

Usage: python benchmarks/bench_sim_ros.py [--seconds 10]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from iropro_testbed.rosproc import PrivateMaster, Proc, first_message, wait_until  # noqa: E402

SIX = ROOT / "baxter_sim" / "scenes" / "six_objects.yaml"


def _launch(master: PrivateMaster, **args: str) -> Proc:
    cmd = ["roslaunch", "iropro_baxter", "sim.launch"] + [f"{k}:={v}" for k, v in args.items()]
    return Proc(cmd, master.env, master.home / "sim.log")


def phase_sim_time(seconds: float) -> dict[str, float]:
    """Drive both arms in sim-time mode with a helper process; measure /clock against wall time."""
    import subprocess

    with tempfile.TemporaryDirectory() as tmp, PrivateMaster(Path(tmp)) as master:
        sim = _launch(master, sim_time="true", scene=str(SIX), tf="false")
        drive = subprocess.Popen(
            [sys.executable, __file__, "--drive"], env=master.env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
        )
        try:
            import rospy
            from rosgraph_msgs.msg import Clock

            master.export()
            rospy.init_node("bench_probe", anonymous=True, disable_signals=True)
            wait_until(lambda: first_message("/clock", Clock, 0.5) is not None, 60.0, "/clock")
            wait_until(_node_up, 30.0, "the driving node")
            time.sleep(2.0)  # let the drive loop start moving the arms
            c0, w0 = first_message("/clock", Clock, 2.0).clock.to_sec(), time.monotonic()
            time.sleep(seconds)
            c1, w1 = first_message("/clock", Clock, 2.0).clock.to_sec(), time.monotonic()
            return {"rtf": (c1 - c0) / (w1 - w0), "sim_s": c1 - c0}
        finally:
            drive.terminate()
            sim.stop()


def _node_up() -> bool:
    import rosnode

    try:
        return "/bench_drive" in rosnode.get_node_names()
    except Exception:
        return False


def drive() -> None:
    """Helper process (sim time): enable, then swing both arms between two poses forever."""
    import rospy

    from iropro_baxter.robot import Limb, Robot

    rospy.init_node("bench_drive")
    Robot().enable(timeout=30.0)
    limbs = [Limb("left", timeout=30.0), Limb("right", timeout=30.0)]
    for limb in limbs:
        limb.set_speed_ratio(1.0)
    k = 0
    rate = rospy.Rate(20)
    while not rospy.is_shutdown():
        k += 1
        a = 0.5 * math.sin(k / 20.0)
        for limb in limbs:
            sgn = 1 if limb.side == "left" else -1
            limb.set_joint_positions(
                {f"{limb.side}_s0": sgn * a, f"{limb.side}_e1": 1.0 + a, f"{limb.side}_w1": 0.8 - a}
            )
        rate.sleep()


def phase_wall(seconds: float, ik_calls: int) -> dict[str, float]:
    """Wall-clock mode: joint_states rate and IK service latency."""
    with tempfile.TemporaryDirectory() as tmp, PrivateMaster(Path(tmp)) as master:
        sim = _launch(master, scene=str(SIX))
        try:
            import rospy
            from sensor_msgs.msg import JointState

            from iropro_baxter.robot import IK

            master.export()
            rospy.init_node("bench_probe", anonymous=True, disable_signals=True)
            wait_until(
                lambda: first_message("/robot/joint_states", JointState, 0.5) is not None, 60.0, "/robot/joint_states"
            )
            stamps: list[float] = []
            sub = rospy.Subscriber(
                "/robot/joint_states",
                JointState,
                lambda m: stamps.append(time.monotonic()),
                queue_size=100,
                tcp_nodelay=True,
            )
            time.sleep(seconds)
            sub.unregister()
            rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
            ik = IK()
            lat: list[float] = []
            ok = 0
            for i in range(ik_calls):
                pos = (0.6 + 0.1 * math.sin(i), 0.3 + 0.15 * math.cos(i * 0.7), 0.0 + 0.1 * math.sin(i * 0.3))
                t0 = time.perf_counter()
                ok += ik.solve("left", pos, (0.0, 1.0, 0.0, 0.0)) is not None
                lat.append((time.perf_counter() - t0) * 1000)
            lat.sort()
            return {
                "hz": rate,
                "ik_p50": statistics.median(lat),
                "ik_p95": lat[int(0.95 * len(lat))],
                "ik_ok": ok / ik_calls,
            }
        finally:
            sim.stop()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--ik-calls", type=int, default=200)
    ap.add_argument("--drive", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--phase", choices=["sim", "wall"], help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.drive:
        return drive()
    import json
    import subprocess

    results: dict[str, float] = {}
    for phase in ("sim", "wall"):  # each phase in its own process: rospy inits once per process
        out = subprocess.run(
            [sys.executable, __file__, "--phase", phase, "--seconds", str(a.seconds), "--ik-calls", str(a.ik_calls)],
            capture_output=True,
            text=True,
        )
        lines = [l for l in out.stdout.splitlines() if l.startswith("{")]
        if out.returncode or not lines:
            print(out.stdout[-2000:], out.stderr[-2000:], file=sys.stderr)
            raise SystemExit(f"phase {phase} failed")
        results.update(json.loads(lines[-1]))
    rows = [
        ("sim real-time factor (sim-time mode, 2 arms moving, 6 objects)", f"{results['rtf']:.1f}x", ">= 10x"),
        ("/robot/joint_states rate (wall mode)", f"{results['hz']:.1f} Hz", ">= 99 Hz"),
        ("IK service latency p50", f"{results['ik_p50']:.2f} ms", "<= 5 ms"),
        ("IK service latency p95", f"{results['ik_p95']:.2f} ms", "-"),
        ("IK success on the sweep", f"{100 * results['ik_ok']:.0f} %", "-"),
    ]
    print("| metric | measured | target |\n|---|---|---|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]} |")


if __name__ == "__main__":
    args = sys.argv[1:]
    if "--phase" in args:
        import json

        ph = args[args.index("--phase") + 1]
        secs = float(args[args.index("--seconds") + 1])
        calls = int(args[args.index("--ik-calls") + 1])
        res = phase_sim_time(secs) if ph == "sim" else phase_wall(secs, calls)
        print(json.dumps(res))
    else:
        main()
