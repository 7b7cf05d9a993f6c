"""Soak: N plan executions back to back on one sim-time stack, then M `iropro run` start/stop cycles.

Part 1 starts a private roscore, ``sim.launch sim_time:=true`` (one BASE on posA), the perception
node and the executor node (perceived world, a taught suction 'move' in its library), then sends N
ExecutePlan goals moving the BASE posA -> posB -> posA ... (the executor plans each one itself).
It samples the resident memory of every process of the stack at the start, after the warm-up
and at the end, and after teardown checks that no process seen during the run is still alive
and that none of the TCP ports they listened on is still open. Part 2 runs M sessions of the
scenario runner (``iropro run``: its own roscore, simulator, perception and scenario child per
session) on a one-step scenario and checks the same after each session.

    .venv/bin/python benchmarks/bench_soak.py [--n 100] [--warmup 10] [--sessions 10]

Exit status 0 iff every execution and session succeeded, the RSS of every stack process grew < 10 %
after the warm-up (the benchmark's own client is shown, not judged), and nothing leaked.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests" / "ros")]

from faultkit import move_action  # noqa: E402  (the suction 'move' the fault tests use)

from iropro_testbed.proctree import cmdline, descendants, is_zombie, listening_ports, rss_kb  # noqa: E402
from iropro_testbed.rosproc import PrivateMaster, Proc, wait_until  # noqa: E402

SCENE = "objects:\n  - {name: base1, type: BASE, at: posA}\nseed: 0\n"
SCENARIO = """name: soak-cycle
description: one planned move of a BASE; the soak benchmark's start/stop cycle of `iropro run`
world:
  scene:
    objects:
      - {name: base1, type: BASE, at: posA}
  seed: 0
operations:
  - demonstrate:
      name: move-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: base1, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: posM, offset: [0, 0, 0.05]}
        - gripper: open
  - solve:
      name: to-posB
      goals: [on base1 posB]
      expect_length: 1
expect:
  demonstrations: 1
"""
#: (label, command-line pattern) of the stack's processes whose memory is sampled.
ROLES = (
    ("roscore", "rosmaster"),
    ("sim", "scripts/baxter_sim"),
    ("perception", "scripts/perception"),
    ("executor", "scripts/executor"),
    ("planner worker", "iropro_baxter.core.planning.worker"),
)


class Watcher:
    """Remembers every descendant of this process (and what it listened on) while it runs."""

    def __init__(self, period: float = 0.5) -> None:
        self.seen: dict[int, str] = {}
        self.ports: set[int] = set()
        self._stop = threading.Event()
        self._t = threading.Thread(target=self._run, args=(period,), daemon=True)
        self._t.start()

    def _run(self, period: float) -> None:
        while not self._stop.is_set():
            self.sample()
            self._stop.wait(period)

    def sample(self) -> None:
        pids = [p for p in descendants(os.getpid()) if not is_zombie(p)]
        for p in pids:
            self.seen.setdefault(p, cmdline(p)[:100])
        self.ports |= listening_ports(pids)

    def stop(self) -> None:
        self._stop.set()
        self._t.join()

    def leftovers(self) -> tuple[list[str], set[int]]:
        """Processes seen during the run that are still alive, and their ports still listening."""
        alive = [
            f"{p} {c}"
            for p, c in self.seen.items()
            if Path(f"/proc/{p}").exists() and not is_zombie(p) and cmdline(p)[:100] == c
        ]
        return alive, self.ports & listening_ports()


def stack_rss(launches: list[Proc], master: PrivateMaster) -> dict[str, int]:
    """RSS (KiB) per role, summed over its processes; plus this benchmark process."""
    pids = [master.proc.p.pid] + descendants(master.proc.p.pid) if master.proc else []
    for lp in launches:
        pids += [lp.p.pid] + descendants(lp.p.pid)
    out = {label: sum(rss_kb(p) for p in pids if pat in cmdline(p)) for label, pat in ROLES}
    out["roslaunch x3"] = sum(rss_kb(lp.p.pid) for lp in launches)
    out["client (this)"] = rss_kb(os.getpid())
    return out


def soak_executions(n: int, warmup: int, work: Path) -> dict[str, Any]:
    import actionlib
    import rospy
    from actionlib_msgs.msg import GoalStatus
    from iropro_msgs.msg import ExecutePlanAction, ExecutePlanGoal

    from iropro_baxter.core.library import Library
    from iropro_baxter.robot.perception import detect_world

    watcher = Watcher()
    res: dict[str, Any] = {"times": [], "failures": []}
    with PrivateMaster(work / "ros") as master:
        master.export()
        rospy.init_node("soak_client", disable_signals=True)  # wall clock: /use_sim_time is set below
        lib = Library(work / "library.db")
        lib.create_domain("house")
        lib.save_action("house", move_action())
        lib.close()
        (work / "scene.yaml").write_text(SCENE)
        launches: list[Proc] = []
        try:
            launches.append(
                Proc(
                    [
                        "roslaunch",
                        "iropro_baxter",
                        "sim.launch",
                        f"scene:={work / 'scene.yaml'}",
                        "sim_time:=true",
                        "tf:=false",
                        "kinect_rate:=0",
                    ],
                    master.env,
                    work / "sim.log",
                )
            )
            wait_until(lambda: _has_service("/ExternalTools/right/PositionKinematicsNode/IKService"), 120, "the sim")
            launches.append(Proc(["roslaunch", "iropro_baxter", "perception.launch"], master.env, work / "perc.log"))
            wait_until(lambda: _has_service("/iropro/detect"), 120, "perception")
            launches.append(
                Proc(
                    ["roslaunch", "iropro_baxter", "executor.launch", f"library:={work / 'library.db'}"],
                    master.env,
                    work / "executor.log",
                )
            )
            client = actionlib.SimpleActionClient("/executor/execute_plan", ExecutePlanAction)
            if not client.wait_for_server(rospy.Duration(120.0)):
                raise RuntimeError("executor did not start:\n" + launches[-1].output()[-2000:])
            seen = detect_world(timeout=30.0)
            name = next(n for n, lm in seen.landmarks.items() if lm.type == "base")
            res["rss"] = {"start": stack_rss(launches, master)}
            for i in range(n):
                dest = "posB" if i % 2 == 0 else "posA"
                t0 = time.monotonic()
                client.send_goal(ExecutePlanGoal(domain="house", goals=[f"(on {name} {dest})"]))
                done = client.wait_for_result(rospy.Duration(300.0))
                r = client.get_result()
                res["times"].append(time.monotonic() - t0)
                if not (done and client.get_state() == GoalStatus.SUCCEEDED and r and r.success):
                    res["failures"].append(f"#{i + 1} to {dest}: {r.message if r else 'no result'}")
                if i + 1 == warmup:
                    res["rss"]["warm"] = stack_rss(launches, master)
                if i + 1 == (warmup + n) // 2:
                    res["rss"]["mid"] = stack_rss(launches, master)
                failed = bool(res["failures"]) and res["failures"][-1].startswith(f"#{i + 1} ")
                print(f"  execution {i + 1}/{n}: {res['times'][-1]:.1f} s {'FAILED' if failed else 'ok'}", flush=True)
            res["rss"]["end"] = stack_rss(launches, master)
            watcher.sample()
            res["children_running"] = len([p for p in descendants(os.getpid()) if not is_zombie(p)])
            res["ports_running"] = len(watcher.ports)
        finally:
            for lp in reversed(launches):
                lp.stop()
    rospy.signal_shutdown("soak done")
    time.sleep(1.0)
    watcher.stop()
    alive, ports = watcher.leftovers()
    res["leaked_processes"], res["leaked_ports"] = alive, sorted(ports)
    res["children_after"] = len([p for p in descendants(os.getpid()) if not is_zombie(p)])
    return res


def _has_service(name: str) -> bool:
    import rosservice

    try:
        return name in rosservice.get_service_list()
    except Exception:
        return False


def runner_cycles(m: int, work: Path) -> list[dict[str, Any]]:
    from iropro_testbed.scenario.runner import run_scenario

    path = work / "soak_cycle.yaml"
    path.write_text(SCENARIO)
    rows = []
    for i in range(m):
        watcher = Watcher(0.25)
        r = run_scenario(path)
        time.sleep(0.5)
        watcher.stop()
        alive, ports = watcher.leftovers()
        why = r.get("error") or "; ".join(f"{c['what']}: {c['detail']}" for c in r.get("checks", []) if not c["ok"])
        rows.append(
            {
                "ok": r.get("ok"),
                "error": why,
                "wall_s": r["wall_s"],
                "processes": len(watcher.seen),
                "ports": len(watcher.ports),
                "leaked": alive,
                "leaked_ports": sorted(ports),
            }
        )
        print(
            f"  session {i + 1}/{m}: ok={r.get('ok')} {r['wall_s']:.1f} s, {len(watcher.seen)} processes, "
            f"{len(watcher.ports)} ports seen; leaked {len(alive)} processes, {len(ports)} ports",
            flush=True,
        )
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=100, help="plan executions (default 100)")
    ap.add_argument("--warmup", type=int, default=10, help="executions before the warm RSS sample (default 10)")
    ap.add_argument("--sessions", type=int, default=10, help="iropro run start/stop cycles (default 10; 0: none)")
    a = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="iropro_soak_"))
    ok = True
    if a.n > 0:
        print(f"part 1: {a.n} plan executions (sim-time mode, perception, executor node); logs in {work}", flush=True)
        warm = min(a.warmup, a.n)
        r = soak_executions(a.n, warm, work)
        t = sorted(r["times"])
        print(
            f"\nexecutions: {a.n}, failed: {len(r['failures'])}, wall s per execution: median "
            f"{t[len(t) // 2]:.1f}, max {t[-1]:.1f}, total {sum(t) / 60:.1f} min"
        )
        for f in r["failures"][:10]:
            print("  failure:", f)
        mid = (warm + a.n) // 2
        print(f"\n| process | RSS start (MiB) | after {warm} | after {mid} | after {a.n} | growth after warm-up |")
        print("|---|---:|---:|---:|---:|---:|")
        for label in r["rss"]["start"]:
            s, w, m, e = (r["rss"].get(k, r["rss"]["end"])[label] / 1024 for k in ("start", "warm", "mid", "end"))
            g = (e - w) / w * 100 if w else 0.0
            ok &= g < 10.0 or label == "client (this)"  # the benchmark's own actionlib client: shown, not judged
            print(f"| {label} | {s:.1f} | {w:.1f} | {m:.1f} | {e:.1f} | {g:+.1f} % |")
        print(
            f"\nwhile running: {r['children_running']} child processes, {r['ports_running']} listening ports; "
            f"after teardown: {r['children_after']} child processes, leaked processes {r['leaked_processes'] or 'none'}, "
            f"ports still open {r['leaked_ports'] or 'none'}"
        )
        ok &= not r["failures"] and not r["leaked_processes"] and not r["leaked_ports"] and r["children_after"] == 0
    if a.sessions > 0:
        print(f"\npart 2: {a.sessions} `iropro run` sessions (own roscore, sim, perception, child each)", flush=True)
        rows = runner_cycles(a.sessions, work)
        print("\n| session | ok | wall s | processes | ports | leaked processes | ports still open |")
        print("|---:|---|---:|---:|---:|---:|---:|")
        for i, row in enumerate(rows):
            print(
                f"| {i + 1} | {row['ok']} | {row['wall_s']:.1f} | {row['processes']} | {row['ports']} | "
                f"{len(row['leaked'])} | {len(row['leaked_ports'])} |"
            )
            if row["error"]:
                print("  why:", row["error"][:600])
            ok &= bool(row["ok"]) and not row["leaked"] and not row["leaked_ports"]
    print("\nsoak:", "PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
