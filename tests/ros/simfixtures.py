"""Starting the simulator for ROS tests (imported by name: several conftest.py files exist)."""

from __future__ import annotations

from pathlib import Path

from iropro_testbed.rosproc import Proc, first_message, wait_until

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
