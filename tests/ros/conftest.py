"""Fixtures for tests against a running simulator: ``roslaunch iropro_baxter sim.launch`` on the
session's private master, reset to its scene before every test."""

from __future__ import annotations

from pathlib import Path
from typing import Iterator

import pytest

from iropro_baxter.robot.sim_tools import reset_sim
from iropro_baxter.rosproc import Proc, first_message, wait_until

GRASP_SCENE = Path(__file__).parent.parent / "data" / "grasp_scene.yaml"


def launch_sim(env: dict[str, str], log: Path, **args: str) -> Proc:
    """Start sim.launch with ``args`` on the master in ``env`` and wait for /robot/state."""
    from baxter_core_msgs.msg import AssemblyState

    cmd = ["roslaunch", "--wait", "iropro_baxter", "sim.launch"] + [f"{k}:={v}" for k, v in args.items()]
    proc = Proc(cmd, env, log)
    try:
        wait_until(lambda: first_message("/robot/state", AssemblyState, 0.5) is not None or not proc.alive(),
                   60.0, "baxter_sim /robot/state")
    except TimeoutError:
        proc.stop()
        raise
    if not proc.alive():
        raise RuntimeError(f"sim.launch exited:\n{proc.output()[-3000:]}")
    return proc


@pytest.fixture(scope="session")
def sim(ros_node: str, ros_master: dict[str, str], tmp_path_factory: pytest.TempPathFactory) -> Iterator[Proc]:
    """One wall-clock simulator for the session (like a real robot), with the grasp test scene."""
    log = tmp_path_factory.mktemp("sim") / "sim.log"
    proc = launch_sim(ros_master, log, scene=str(GRASP_SCENE))
    yield proc
    proc.stop()


@pytest.fixture
def fresh_sim(sim: Proc) -> Proc:
    """The simulator back at its scene's start (robot disabled, arms at neutral)."""
    assert sim.alive(), sim.output()[-3000:]
    reset_sim()
    return sim
