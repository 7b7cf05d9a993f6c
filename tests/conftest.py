"""Session fixtures: a private roscore, one rospy probe node, and the simulator as a subprocess."""

from __future__ import annotations

import os
import shutil
from typing import Iterator

import pytest

from iropro_testbed.rosproc import PrivateMaster


@pytest.fixture(scope="session")
def ros_master(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, str]]:
    """Start ``roscore -p <free port>``; export its environment into this process."""
    if shutil.which("roscore") is None:
        pytest.skip("roscore not installed (run `make setup`)")
    saved = dict(os.environ)
    with PrivateMaster(tmp_path_factory.mktemp("ros_home")) as master:
        master.export()
        try:
            yield master.env
        finally:
            os.environ.clear()
            os.environ.update(saved)


@pytest.fixture(scope="session")
def ros_node(ros_master: dict[str, str]) -> str:
    """The test process's one rospy node (init_node may only be called once per process)."""
    import rospy

    rospy.init_node("pytest_probe", anonymous=True, disable_signals=True)
    return rospy.get_name()
