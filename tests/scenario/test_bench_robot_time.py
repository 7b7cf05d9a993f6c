"""benchmarks/bench_robot_time.py: the physical floor from known joint distances, and which
detections and configurations a plan step's log gives it (no robot, no timing asserted)."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

SPEED = 0.6  # the product's RosRobotIO speed ratio


def _bench() -> ModuleType:
    path = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_robot_time.py"
    spec = importlib.util.spec_from_file_location("bench_robot_time", path)
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench


def q(**joints: float) -> list[float]:
    """7 angles in SDK order (s0 s1 e0 e1 w0 w1 w2), 0 unless given."""
    return [joints.get(n, 0.0) for n in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]


def test_floor_is_rest_to_rest_at_the_speed_ratio_per_move() -> None:
    bench = _bench()
    # s0 0.9 rad: 1.5 rad/s x 0.6 = 0.9 rad/s, 2 rad/s²: 0.45 s up, 0.45 s down (0.405 rad), 0.495 rad cruising
    trapezoid = 2 * 0.45 + (0.9 - 0.405) / 0.9
    # w0 0.9 rad: 4 x 0.6 = 2.4 rad/s is never reached at 5 rad/s² (a triangle); s0 0.1 rad: a triangle at 2 rad/s²
    wrist, short = 2 * math.sqrt(0.9 / 5.0), 2 * math.sqrt(0.1 / 2.0)
    moves = bench.floor_moves([q(), q(s0=0.9), q(s0=0.9, w0=0.9), q(s0=0.8, w0=0.9)], SPEED)
    assert moves == pytest.approx([trapezoid, wrist, short], rel=0.01)
    # synchronised: a shoulder and a wrist moving together take the shoulder's time; the ratio scales it
    assert bench.floor_moves([q(), q(s0=0.9, w0=0.9)], SPEED) == pytest.approx([trapezoid], rel=0.01)
    slow = bench.floor_moves([q(), q(s0=0.9)], 0.3)[0]  # 0.45 rad/s: 0.225 s up and down, 0.7875 rad cruising
    assert slow == pytest.approx(2 * 0.225 + (0.9 - 0.10125) / 0.45, rel=0.01)


def _ev(kind: str, t0: float, t1: float, depth: int = 0, **extra: Any) -> dict[str, Any]:
    return {
        "kind": kind,
        "label": extra.pop("label", ""),
        "depth": depth,
        "t0": t0,
        "t1": t1,
        "w0": t0,
        "w1": t1,
        **extra,
    }


def test_a_steps_detections_and_floor_configurations_come_from_its_log() -> None:
    bench = _bench()
    neutral, above, grasp, lift = q(e1=0.75), q(s0=0.5), q(s0=0.5, s1=0.2), q(s0=0.5, s1=0.01)
    place_above, place, off = q(s0=-0.4), q(s0=-0.4, s1=0.2), q(s0=-0.4, s1=0.02)
    joints = {"left": dict(zip(["left_" + n for n in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")], neutral))}
    names = list(joints["left"])
    targets = [
        {"keyframe": 2, "joints": q(s0=2.0), "above": above, "close": True},  # its own IK: another configuration
        {"keyframe": 4, "joints": place, "above": place_above, "close": False},
    ]

    def move(label: str, a: list[float], b: list[float], t0: float, t1: float) -> dict[str, Any]:
        return _ev("motion", t0, t1, 1, label=label, names=names, planned=t1 - t0 - 0.1, start=a, final=b)

    log = {
        "info": {"speed_ratio": SPEED},
        "events": [
            _ev("detection", 0.0, 1.0, joints=joints),  # the solve's
            _ev("task_planning", 1.0, 1.2),
            _ev("detection", 1.2, 2.0, joints=joints),  # step 1, before
            _ev("program", 2.0, 12.0, arm="left", joints=joints),
            _ev("planning", 2.0, 3.0, 1, label="keyframe IK", targets=targets),
            _ev("ik", 2.1, 2.3, 2),
            move("the approach to obj1", neutral, above, 3.0, 5.0),
            move("obj1", above, grasp, 5.0, 6.0),
            _ev("settle", 6.0, 6.2, 1),
            _ev("gripper", 6.2, 6.5, 1, label="close"),
            move("the retreat from keyframe 2", grasp, lift, 6.5, 7.5),
            move("the approach to posB", lift, place_above, 7.5, 9.0),
            move("posB", place_above, place, 9.0, 10.0),
            _ev("gripper", 10.0, 10.5, 1, label="open"),
            move("the retreat from keyframe 4", place, off, 10.5, 11.5),
            _ev("detection", 12.0, 14.0, joints=joints),  # step 1, after: parks the arm
            move("the neutral pose (out of the camera's view)", off, neutral, 12.0, 13.5),
            _ev("perception", 13.5, 14.0, 1),
            _ev("detection", 14.0, 14.5, joints=joints),  # step 2, before
            _ev("program", 14.5, 16.0, arm="left", joints=joints),
            move("the approach to obj2", neutral, above, 14.5, 16.0),
        ],
    }
    one, two = bench.steps_of(log)
    assert one["t"]["total"] == pytest.approx(14.0 - 1.2)  # its own detections, not the solve's
    assert (one["detections"], one["parks"], one["motions"]) == (2, 1, 6)
    assert one["t"]["detection"] == pytest.approx(0.8 + 2.0) and one["t"]["park"] == pytest.approx(1.5)
    assert one["t"]["planning"] == pytest.approx(1.0) and one["t"]["gripper"] == pytest.approx(0.8)
    assert one["t"]["other"] == pytest.approx(14.0 - 1.2 - 2.8 - 1.0 - 0.2 - 0.8 - 7.5)
    # the keyframe as the line in reaches it, not its own IK answer; the retreats' ends
    assert one["floor_configs"] == [neutral, above, grasp, lift, place_above, place, off]
    assert one["floor"] == pytest.approx(sum(bench.floor_moves(one["floor_configs"], SPEED)))
    # step 2 starts where step 1's last motion left the arm (not at the park pose); one detection before it
    assert two["detections"] == 1 and two["floor_configs"][0] == off
    assert two["t"]["total"] == pytest.approx(16.0 - 14.0)
