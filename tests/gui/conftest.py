"""GUI test fixtures: a controller over a fake robot/world (headless) and shared helpers.

The fake robot world is the project's kinematic test fake (tests/actions/teachkit_fakes.py), so
controller tests exercise the real Teacher, library, edits, planner, simulation and plan executor.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Iterator

import pytest

sys.path.insert(0, str(Path(__file__).parent.parent / "actions"))

from teachkit_fakes import FakeRobotWorld  # noqa: E402

from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS  # noqa: E402


@pytest.fixture(scope="session")
def planner() -> Iterator[object]:
    from iropro_baxter.core.planning.planner import Planner

    p = Planner()
    yield p
    p.close()


@pytest.fixture
def world() -> FakeRobotWorld:
    """A BASE on posA and a CUBE on posC; posB and posM free."""
    return FakeRobotWorld({"base1": ("base", DEFAULT_POSITIONS["posA"]), "cube1": ("cube", DEFAULT_POSITIONS["posC"])})


@pytest.fixture
def ctl(tmp_path: Path, world: FakeRobotWorld, planner: object):  # type: ignore[no-untyped-def]
    from iropro_baxter.api import Teacher
    from iropro_gui.controller import Controller
    from iropro_gui.library_proxy import ThreadLocalLibrary

    lib = ThreadLocalLibrary(tmp_path / "library.db")
    c = Controller(lib, Teacher(lib, world, world), planner)
    yield c
    lib.close()


@pytest.fixture
def gui(ctl):  # type: ignore[no-untyped-def]
    """A GUI app (no Baxter meshes: software WebGL is slow) with every panel, on a free port."""
    from iropro_gui.app import GuiApp, GuiConfig, attach_panels

    app = GuiApp(GuiConfig(port=0), with_robot_model=False)
    panels = attach_panels(app, ctl)
    yield app, panels
    app.close()
