"""Session fixtures: a private roscore, one rospy probe node, and the simulator as a subprocess."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Iterator

import pytest

from rosutil import Proc, free_port, ros_env, wait_until


@pytest.fixture(scope="session")
def ros_master(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, str]]:
    """Start ``roscore -p <free port>``; export its environment into this process."""
    if shutil.which("roscore") is None:
        pytest.skip("roscore not installed (run `make setup`)")
    import rosgraph

    home = tmp_path_factory.mktemp("ros_home")
    port = free_port()
    env = ros_env(port, home)
    core = Proc(["roscore", "-p", str(port)], env, home / "roscore.log")
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        wait_until(lambda: rosgraph.Master("/probe").is_online(), 20.0, f"roscore on port {port}")
        yield env
    finally:
        core.stop()
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@pytest.fixture(scope="session")
def ros_node(ros_master: dict[str, str]) -> str:
    """The test process's one rospy node (init_node may only be called once per process)."""
    import rospy

    rospy.init_node("pytest_probe", anonymous=True, disable_signals=True)
    return rospy.get_name()
