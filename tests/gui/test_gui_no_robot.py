"""The GUI starts with no robot up, says "disconnected", and connects when the robot appears (issue 17 item 8).

Before, ``gui.launch`` with no robot exited after 2 s with a ``RobotTimeout`` traceback: it built
the robot adapter at start. Here the GUI is the real process (``roslaunch iropro_baxter
gui.launch``) on a private roscore of its own, under sim time (``/use_sim_time`` set, no
``/clock`` yet: the hardest start, ROS time stands at 0); the page is read in headless Chromium.
Then the simulator starts: the page must turn "connected, enabled" by itself (the GUI enables
the robot as it did at start before), and the simulator must log the GUI's clock lease.
"""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

import pytest
from browser import chrome_path, open_page

from iropro_testbed.rosproc import PrivateMaster, Proc, free_port, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.browser, pytest.mark.timeout(400)]


def _log(proc: Proc) -> str:
    return proc.log_path.read_text(errors="replace")


def test_gui_starts_without_robot_and_connects_when_it_appears(tmp_path: Path) -> None:
    pw = pytest.importorskip("playwright.sync_api")
    if chrome_path() is None:
        pytest.skip("chromium-headless-shell not installed (make setup)")
    with PrivateMaster(tmp_path / "ros") as master:
        subprocess.run(["rosparam", "set", "/use_sim_time", "true"], env=master.env, check=True, timeout=30)
        port = free_port()
        gui = Proc(
            ["roslaunch", "iropro_baxter", "gui.launch", f"port:={port}", f"library:={tmp_path / 'library.db'}"],
            master.env,
            tmp_path / "gui.log",
        )
        sim: Proc | None = None
        try:
            wait_until(lambda: "GUI: http" in _log(gui) or not gui.alive(), 120.0, "the GUI to serve its page")
            assert gui.alive(), _log(gui)[-3000:]
            time.sleep(5.0)  # it used to die 2 s after start
            assert gui.alive(), f"the GUI exited without a robot:\n{_log(gui)[-3000:]}"
            assert "Traceback" not in _log(gui), _log(gui)[-3000:]
            assert "iropro_gui: robot disconnected" in _log(gui)
            with pw.sync_playwright() as p:
                browser, page = open_page(p, f"http://127.0.0.1:{port}")
                try:
                    page.get_by_text("disconnected").first.wait_for(timeout=30_000)
                    page.get_by_text("Welcome to Baxter's Programming Interface!").first.wait_for(timeout=30_000)
                    # ------------------------------------------ the robot appears
                    sim = Proc(
                        ["roslaunch", "iropro_baxter", "sim.launch", "sim_time:=true", "tf:=false", "kinect:=false"],
                        master.env,
                        tmp_path / "sim.log",
                    )
                    page.get_by_text("connected, enabled").first.wait_for(timeout=120_000)
                except Exception:
                    page.screenshot(path=str(tmp_path / "failure.png"))
                    raise
                finally:
                    browser.close()
            assert gui.alive()
            # the port connects in the background once the robot's state arrives (the status line
            # shows the robot's own state, which may come first)
            wait_until(lambda: "iropro_gui: robot port connected" in _log(gui), 60.0, "the GUI's robot port")
            wait_until(lambda: "lease taken by /iropro_gui" in _log(sim), 30.0, "the GUI's sim-time lease")
        finally:
            if sim is not None:
                sim.stop()
            gui.stop()
        assert "Traceback" not in _log(gui), _log(gui)[-3000:]
