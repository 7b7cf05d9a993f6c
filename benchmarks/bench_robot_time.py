#!/usr/bin/env python3
"""Benchmark (issue 18 item 2): robot time per pick-and-place step of a plan vs the physical floor.

Each scenario is run with `iropro run` (its own roscore, simulator, perception; wall-clock mode
with ``--realtime``, else sim-time mode), with the stack's parts wrapped in timing proxies
(benchmarks/robot_time_probe.py, through the runner's ``IROPRO_RUN_INSTRUMENT`` hook; the product
does what it always does). For every executed plan step (one keyframe program, between the plan
executor's detection before it and the one after it) it prints the robot time (ROS time: the
simulator's clock under sim time, the wall clock with ``--realtime``) and its breakdown:

* motion: trajectories streamed by the program (and their planned duration);
* detection: the step's detections, including the clear-view park moves inside them;
* settle, gripper: the waits for a still arm and for the gripper;
* planning: the program executor's keyframe IK and motion planning (IK calls included);
* other: the rest of the step (binding, effect checks, the test bed's ground-truth watch).

The floor (:func:`floor_moves`) is what the same arm needs with the same kinematics at the same
speed ratio: rest-to-rest moves along straight joint segments, timed by
:func:`iropro_baxter.core.trajectory.time_parameterize` (all joints synchronised, Baxter's
velocity limits times the IO's speed ratio, its acceleration bounds), through the step's IK
configurations: where the arm was when the step began (for a later step: where the previous
step's last motion left it), then for each grasp point its approach point, the keyframe as the
arm reaches it (the end of the executor's line in from the approach point: IK seeded along that
line) and the end of the retreat after the gripper step (all configurations the executor itself
solved), for a pose without a gripper step the keyframe. So for a pick-and-place: approach,
grasp, lift, carry, place, retreat: 6 moves, each from rest to rest. No waits: no detection, settle, gripper or
planning time.

Usage: python benchmarks/bench_robot_time.py [--realtime | --sim] [--seed 1] [--keep] [SCENARIO.yaml ...]
(default: both modes, Table I task 1 and study task 1).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any, Sequence

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from iropro_baxter.core.trajectory import time_parameterize  # noqa: E402

PROBE = Path(__file__).resolve().parent / "robot_time_probe.py"
SCENARIOS = ("scenarios/table1_task1_tower3.yaml", "scenarios/study1_move_base.yaml")
CATEGORIES = ("motion", "detection", "settle", "gripper", "planning", "other")


def floor_moves(configs: Sequence[Sequence[float]], speed_ratio: float) -> list[float]:
    """Seconds of each rest-to-rest straight joint move between consecutive ``configs`` at
    ``speed_ratio`` (the physical floor of going through them; see the module docstring)."""
    return [time_parameterize([list(a), list(b)], speed_ratio).duration for a, b in zip(configs, configs[1:])]


def _span(e: dict[str, Any], clock: str) -> float:
    return float(e[clock + "1"] - e[clock + "0"])


def _descendants(ev: list[dict[str, Any]], i: int) -> list[dict[str, Any]]:
    out = []
    for e in ev[i + 1 :]:
        if e["depth"] <= ev[i]["depth"]:
            break
        out.append(e)
    return out


def _under(ev: list[dict[str, Any]], i: int, kind: str, depth: int | None = None) -> list[dict[str, Any]]:
    return [e for e in _descendants(ev, i) if e["kind"] == kind and (depth is None or e["depth"] == depth)]


def steps_of(log: dict[str, Any], paths: bool = False) -> list[dict[str, Any]]:
    """The executed plan steps of one run's probe log, each with its phases in both clocks (and
    with ``paths`` the gripper's path lengths and carry height, by forward kinematics)."""
    ev = log["events"]
    top = [i for i, e in enumerate(ev) if e["depth"] == 0 and "t1" in e]
    progs = [k for k, i in enumerate(top) if ev[i]["kind"] == "program"]
    out: list[dict[str, Any]] = []
    prev_final: dict[str, list[float]] = {}
    for n, k in enumerate(progs):
        back = []  # detections since the previous program or task planning, in order
        j = k - 1
        while j >= 0 and ev[top[j]]["kind"] == "detection":
            back.insert(0, top[j])
            j -= 1
        after_program = j >= 0 and ev[top[j]]["kind"] == "program"
        pre = back[-1] if back and (len(back) > 1 or not after_program) else None
        nxt = top[k + 1] if k + 1 < len(top) else None
        post = nxt if nxt is not None and ev[nxt]["kind"] == "detection" else None
        p = top[k]
        out.append(_step(ev, p, pre, post, prev_final, float(log["info"].get("speed_ratio", 0.3)), n + 1, paths))
    return out


def _step(
    ev: list[dict[str, Any]],
    p: int,
    pre: int | None,
    post: int | None,
    prev_final: dict[str, list[float]],
    speed_ratio: float,
    number: int,
    paths: bool,
) -> dict[str, Any]:
    prog = ev[p]
    arm = prog["arm"]
    first, last = ev[pre] if pre is not None else prog, ev[post] if post is not None else prog
    dets = [i for i in (pre, post) if i is not None]
    moves = _under(ev, p, "motion")
    plans = _under(ev, p, "planning")
    row: dict[str, Any] = {"step": number, "arm": arm, "ok": "error" not in prog, "detections": len(dets)}
    for c in ("t", "w"):
        total = float(last[c + "1"] - first[c + "0"])
        ph = {
            "motion": sum(_span(e, c) for e in moves),
            "detection": sum(_span(ev[i], c) for i in dets),
            "settle": sum(_span(e, c) for e in _under(ev, p, "settle")),
            "gripper": sum(_span(e, c) for e in _under(ev, p, "gripper")),
            "planning": sum(_span(e, c) for e in plans)
            + sum(_span(e, c) for e in _under(ev, p, "ik", prog["depth"] + 1))
            + sum(_span(e, c) for e in _under(ev, p, "task_planning")),
        }
        ph["other"] = total - sum(ph.values())
        ph["park"] = sum(_span(e, c) for i in dets for e in _under(ev, i, "motion"))
        ph["perception"] = sum(_span(e, c) for i in dets for e in _under(ev, i, "perception"))
        ph["ik"] = sum(_span(e, c) for e in _under(ev, p, "ik"))
        row[c] = {"total": total, **ph}
    row["planned_motion"] = sum(float(e.get("planned", 0.0)) for e in moves)
    row["motions"] = len(moves)
    row["parks"] = sum(len(_under(ev, i, "motion")) for i in dets)
    row["floor_configs"] = configs = _floor_configs(ev, p, prog, first, moves, plans, prev_final)
    row["floor_moves"] = floor_moves(configs, speed_ratio) if len(configs) > 1 else []
    row["floor"] = sum(row["floor_moves"])
    if paths:
        row["path_m"] = sum(_travel(arm, e.get("path", []))[0] for e in moves)
        row["floor_path_m"] = sum(
            _travel(arm, [[x + (y - x) * k / 20 for x, y in zip(a, b)] for k in range(21)])[0]
            for a, b in zip(configs, configs[1:])
        )
        row["carry_top_cm"] = _carry_top(ev, p, arm)
    if moves:
        prev_final[arm] = moves[-1]["final"] if "final" in moves[-1] else prev_final.get(arm, [])
    return row


def _floor_configs(
    ev: list[dict[str, Any]],
    p: int,
    prog: dict[str, Any],
    first: dict[str, Any],
    moves: list[dict[str, Any]],
    plans: list[dict[str, Any]],
    prev_final: dict[str, list[float]],
) -> list[list[float]]:
    arm = prog["arm"]
    targets = next((e["targets"] for e in plans if "targets" in e), [])
    names = next((e["names"] for e in moves if "names" in e), None)
    if arm in prev_final and prev_final[arm]:
        start = prev_final[arm]
    elif names is not None:
        start = [first["joints"][arm][n] for n in names]
    else:
        return []
    configs = [start]
    for t in targets:
        if t["above"] is None:
            configs.append(t["joints"])
            continue
        # the keyframe as the arm reaches it: the end of the line in from the approach point (IK
        # seeded along that line; the keyframe's own IK answer may lie on another arm configuration)
        lines = [e["final"] for e in moves if "start" in e and _near(e["start"], t["above"])]
        label = f"the retreat from keyframe {t['keyframe']}"
        retreats = [e["final"] for e in moves if e["label"] == label and "final" in e]
        at = lines[0] if lines else t["joints"]
        configs += [t["above"], at, retreats[-1] if retreats else at]
    return configs


_FK: list[Any] = []


def _travel(arm: str, configs: Sequence[Sequence[float]]) -> tuple[float, float]:
    """The gripper endpoint's path length (m) through ``configs`` and its highest z (base frame),
    by the motion layer's forward kinematics (the simulator's URDF)."""
    if len(configs) < 1:
        return 0.0, float("-inf")
    if not _FK:
        from iropro_baxter.core.baxter import RobotConfig
        from iropro_baxter.motion.planner import planner_for

        sys.stdout.flush()
        saved, quiet = os.dup(1), os.open(os.devnull, os.O_WRONLY)
        os.dup2(quiet, 1)  # pybullet prints its argv on stdout: keep the table clean
        try:
            _FK.append(planner_for(RobotConfig(left="electric", right="suction")))
        finally:
            os.dup2(saved, 1)
            os.close(saved)
            os.close(quiet)
    pts = [_FK[0].fk(arm, q)[0] for q in configs]
    length = sum(math.dist(a, b) for a, b in zip(pts, pts[1:]))
    return length, max(p[2] for p in pts)


def _carry_top(ev: list[dict[str, Any]], p: int, arm: str) -> float:
    """cm between the table top and the highest endpoint while the gripper holds something."""
    from iropro_baxter.core.tabletop import TABLE

    top, holding = float("-inf"), False
    for e in _descendants(ev, p):
        if e["kind"] == "gripper":
            holding = e["label"] == "close" and bool(e.get("held"))
        elif e["kind"] == "motion" and holding:
            top = max(top, _travel(arm, e.get("path", []))[1])
    return (top - TABLE.top_z) * 100 if top > float("-inf") else float("nan")


def _near(a: Sequence[float], b: Sequence[float], tol: float = 1e-3) -> bool:
    return len(a) == len(b) and max(abs(x - y) for x, y in zip(a, b)) <= tol


def run(scenario: Path, realtime: bool, seed: int, keep: bool) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """One `iropro run` with the probe; returns its result and its steps."""
    env = dict(os.environ, IROPRO_RUN_INSTRUMENT=f"{PROBE}:instrument")
    cmd = [sys.executable, "-m", "iropro_testbed.cli", "run", str(scenario), "--seed", str(seed), "--json"]
    out = subprocess.run(cmd + (["--realtime"] if realtime else []), env=env, capture_output=True, text=True, cwd=ROOT)
    try:
        res = json.loads(out.stdout)[0]
    except (json.JSONDecodeError, IndexError) as e:
        raise SystemExit(f"{scenario}: `iropro run` printed no result ({e}):\n{out.stderr[-2000:]}") from None
    work = Path(res.get("workdir", ""))
    probe = work / "robot_time.json"
    if not probe.is_file():
        raise SystemExit(f"{scenario}: no probe log in {work} (error: {res.get('error')})")
    steps = steps_of(json.loads(probe.read_text()), paths=True)
    if not keep:
        shutil.rmtree(work, ignore_errors=True)
    return res, steps


def table(rows: list[tuple[str, str, dict[str, Any]]]) -> str:
    """Markdown: one row per step, robot clock; the floor and the breakdown."""
    lines = [
        "| mode | scenario | step | robot time (s) | floor (s) | ratio | motion (planned) | detection (park; "
        "perception) | settle | gripper | planning (IK) | other | wall (s) | gripper path m (floor) | carried to (cm) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for mode, name, s in rows:
        t = s["t"]
        ratio = t["total"] / s["floor"] if s["floor"] > 0 else float("nan")
        lines.append(
            f"| {mode} | {name} | {s['step']}{'' if s['ok'] else ' (failed)'} | {t['total']:.1f} | {s['floor']:.2f} "
            f"| {ratio:.1f}x | {t['motion']:.1f} ({s['planned_motion']:.1f}; {s['motions']} moves) "
            f"| {t['detection']:.1f} ({t['park']:.1f}, {s['parks']} moves; {t['perception']:.1f}) "
            f"| {t['settle']:.1f} | {t['gripper']:.1f} | {t['planning']:.1f} ({t['ik']:.1f}) | {t['other']:.1f} "
            f"| {s['w']['total']:.1f} | {s['path_m']:.2f} ({s['floor_path_m']:.2f}) | {s['carry_top_cm']:.0f} |"
        )
    return "\n".join(lines)


def summary(rows: list[tuple[str, str, dict[str, Any]]]) -> str:
    """Per mode: total robot time over all steps, the floor, and each phase's share."""
    out = []
    for mode in dict.fromkeys(m for m, _, _ in rows):
        steps = [s for m, _, s in rows if m == mode]
        total = sum(s["t"]["total"] for s in steps)
        floor = sum(s["floor"] for s in steps)
        shares = ", ".join(f"{c} {sum(s['t'][c] for s in steps) / total:.0%}" for c in CATEGORIES)
        target = " (target <= 1.5x)" if mode == "wall" else ""
        ratios = [s["t"]["total"] / s["floor"] for s in steps if s["floor"] > 0]
        out.append(
            f"{mode}: {len(steps)} steps, robot time {total:.1f} s vs floor {floor:.1f} s = {total / floor:.1f}x"
            f"{target}, per step {min(ratios):.1f}-{max(ratios):.1f}x; shares: {shares}"
        )
    return "\n".join(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenarios", nargs="*", type=Path)
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--realtime", action="store_true", help="wall-clock mode only")
    g.add_argument("--sim", action="store_true", help="sim-time mode only")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--keep", action="store_true", help="keep each run's folder (logs, robot_time.json)")
    ap.add_argument("--json", type=Path, help="also write the steps (with the floor's configurations) here")
    a = ap.parse_args()
    files = a.scenarios or [ROOT / s for s in SCENARIOS]
    modes = [("wall", True)] if a.realtime else [("sim", False)] if a.sim else [("wall", True), ("sim", False)]
    rows: list[tuple[str, str, dict[str, Any]]] = []
    for mode, realtime in modes:
        for f in files:
            res, steps = run(f, realtime, a.seed, a.keep)
            print(f"{mode} {res['scenario']}: {'PASS' if res['ok'] else 'FAIL'}, {len(steps)} steps", file=sys.stderr)
            if not res["ok"]:
                failed = [f"{c['what']}: {c['detail']}" for c in res.get("checks", []) if not c.get("ok")]
                print(f"  {res.get('error') or ''} {'; '.join(failed)}"[:1500], file=sys.stderr)
            rows += [(mode, res["scenario"], s) for s in steps]
    print(table(rows))
    print()
    print(summary(rows))
    if a.json:
        a.json.write_text(json.dumps([{"mode": m, "scenario": n, **s} for m, n, s in rows], indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
