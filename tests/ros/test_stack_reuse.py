"""One ROS stack for a sequence of runs (iropro_testbed/scenario/stack.py, issue 18 item 3).

A driver process (no node of its own: plain service calls on the stack's private master) gets
a :class:`RunStack` ready for study task 1, then for Table I task 1 (another scene: three CUBEs,
other marked positions), then study task 1 again, and reads what the simulator and perception
then see. Checked: the stack started once; each reset loads that run's scene (ground truth) and
perception its positions (detection), with no names or objects left from the run before; the
simulator's clock never goes back; the same scene and seed give the same start poses; a bad
scene file is refused by the reset with its reason and the old world stays.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[2]

DRIVER = r"""
import json, sys, time
from pathlib import Path
import rospy
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger
from iropro_msgs.srv import DetectWorld
from iropro_testbed.scenario.format import load_scenario
from iropro_testbed.scenario.runner import _scene_file, machine_env
from iropro_testbed.scenario.stack import RunStack, perception_config

root, work = Path(sys.argv[1]), Path(sys.argv[2])
out = {"runs": []}

def call(name, typ=Trigger, **kw):
    rospy.wait_for_service(name, timeout=30)
    return rospy.ServiceProxy(name, typ)(**kw)

def clock():
    return rospy.wait_for_message("/clock", Clock, timeout=30).clock.to_sec()

with RunStack(root, False, machine_env) as stack:
    for k, name in enumerate(["study1_move_base", "table1_task1_tower3", "study1_move_base"]):
        sc = load_scenario(Path(sys.argv[3]) / f"{name}.yaml")
        d = work / str(k)
        d.mkdir()
        stack.prepare(_scene_file(sc, 1, d / "scene.yaml"), perception_config(sc, d / "p.yaml"), sc, 1)
        if k == 0:  # the stack's master is this process's from now on (RunStack exported its env)
            rospy.init_node("driver", disable_signals=True)
        before = clock()
        truth = json.loads(call("/baxter_sim/ground_truth").message)
        det = call("/iropro/detect", DetectWorld, timeout=20.0, allow_cached=False, forget_names=False)
        out["runs"].append({
            "clock": before,
            "objects": {n: [round(c, 4) for c in o["position"]] for n, o in truth["objects"].items()},
            "detected": sorted((lm.name, lm.type) for lm in det.state.landmarks) if det.success else det.message,
        })
    out["starts"] = stack.starts
    bad = work / "bad.yaml"
    bad.write_text("objects: [{name: x, type: PYRAMID}]\n")
    rospy.set_param("/baxter_sim/scene", str(bad))
    r = call("/baxter_sim/reset")
    out["bad_reset"] = [r.success, r.message]
    out["after_bad"] = sorted(json.loads(call("/baxter_sim/ground_truth").message)["objects"])
print("RESULT " + json.dumps(out), flush=True)
"""


def test_one_stack_serves_a_sequence_of_scenes(tmp_path: Path) -> None:
    import os

    from iropro_testbed.rosproc import ros_env

    (tmp_path / "work").mkdir()
    env = {**ros_env(0, tmp_path / "home"), "PATH": os.environ["PATH"]}
    run = subprocess.run(
        [sys.executable, "-c", DRIVER, str(tmp_path / "stack"), str(tmp_path / "work"), str(ROOT / "scenarios")],
        env=env,
        capture_output=True,
        text=True,
        timeout=400,
    )
    line = [x for x in run.stdout.splitlines() if x.startswith("RESULT ")]
    assert line, run.stdout[-2000:] + run.stderr[-3000:]
    r = json.loads(line[0][len("RESULT ") :])
    first, tower, again = r["runs"]
    assert r["starts"] == 1, r  # started once, reset twice
    assert sorted(first["objects"]) == ["base1"] and sorted(tower["objects"]) == ["c1", "c2", "c3"], r
    # same scene, same seed: the same start poses (z read while the BASE settles: within 1 mm)
    assert again["objects"]["base1"] == pytest.approx(first["objects"]["base1"], abs=0.001), r
    # the clock never went back (it stands while no scenario process holds a lease: lease_await)
    assert first["clock"] <= tower["clock"] <= again["clock"], r
    # perception: each run's positions and objects, nothing of the run before
    assert [t for _, t in first["detected"]].count("base") == 1, r
    assert [t for _, t in tower["detected"]].count("cube") == 3, r
    assert "base" not in [t for _, t in tower["detected"]], r
    assert {n for n, t in tower["detected"] if t == "position"} == {"posA", "posB", "posC", "posM"}, r
    assert again["detected"] == first["detected"], r  # names start afresh: the same as the first run
    ok, message = r["bad_reset"]
    assert not ok and "PYRAMID" in message, r  # refused with the reason
    assert r["after_bad"] == ["base1"], r  # and the old world stayed
    log = (tmp_path / "stack" / "sim.log").read_text(errors="replace")
    assert log.count("reset at sim time") == 2, log[-3000:]
