"""Starting the simulator for ROS tests (imported by name: several conftest.py files exist)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from iropro_testbed.rosproc import PrivateMaster, Proc, first_message, wait_until

GRASP_SCENE = Path(__file__).parent.parent / "data" / "grasp_scene.yaml"


def launch_sim(env: dict[str, str], log: Path, **args: str) -> Proc:
    """Start sim.launch with ``args`` on the master in ``env`` and wait for /robot/state."""
    from baxter_core_msgs.msg import AssemblyState

    cmd = ["roslaunch", "--wait", "iropro_baxter", "sim.launch"] + [f"{k}:={v}" for k, v in args.items()]
    proc = Proc(cmd, env, log)
    try:
        wait_until(
            lambda: first_message("/robot/state", AssemblyState, 0.5) is not None or not proc.alive(),
            60.0,
            "baxter_sim /robot/state",
        )
    except TimeoutError:
        proc.stop()
        raise
    if not proc.alive():
        raise RuntimeError(f"sim.launch exited:\n{proc.output()[-3000:]}")
    return proc


def beside_sim_time_sim(tmp_path: Path, *args: str, launch: tuple[str, ...] = ("kinect:=false",)) -> tuple[dict, str]:
    """Run ``python -c args...`` beside a sim-time simulator (``sim.launch`` with ``launch``
    arguments) on a private roscore; its RESULT line (parsed) and the simulator's log."""
    with PrivateMaster(tmp_path / "ros") as master:
        sim = Proc(
            ["roslaunch", "iropro_baxter", "sim.launch", "sim_time:=true", "tf:=false", *launch],
            master.env,
            tmp_path / "sim.log",
        )
        try:
            run = subprocess.run(
                [sys.executable, "-c", *args], env=master.env, capture_output=True, text=True, timeout=240
            )
        finally:
            sim.stop()
        log = (tmp_path / "sim.log").read_text(errors="replace")
    line = [x for x in run.stdout.splitlines() if x.startswith("RESULT ")]
    assert line, run.stdout[-2000:] + run.stderr[-3000:]
    return json.loads(line[0][len("RESULT ") :]), log


def sim_node_prelude(name: str) -> str:
    """The start of a script run beside the simulator: wait until it is up, then ``init_node(name)``."""
    return f"""
import json, time
import rosgraph, rospy
master = rosgraph.Master("/{name}")
end = time.monotonic() + 90
while not (master.hasParam("/use_sim_time") and master.hasParam("/robot_description")):
    assert time.monotonic() < end, "the simulator did not start"
    time.sleep(0.1)
rospy.init_node("{name}", disable_signals=True)
"""
