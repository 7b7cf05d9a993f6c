"""Fixtures for tests against a running simulator: ``roslaunch iropro_baxter sim.launch`` on the
session's private master, reset to its scene before every test."""

from __future__ import annotations

from typing import Iterator

import pytest
from simfixtures import GRASP_SCENE, launch_sim  # noqa: F401  (re-exported for tests)

from iropro_testbed.rosproc import Proc
from iropro_testbed.sim_tools import reset_sim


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
