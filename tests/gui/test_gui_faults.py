"""Faults the GUI must survive (issue 8): the simulator dies with SIGKILL while the arm moves, and
the GUI/library process dies with SIGKILL in the middle of saving.

* Simulator: the page must say "disconnected" (no hanging job, no frozen page), and when the
  simulator is started again the page must say "connected", offer "Enable robot", and after a
  click there the arm must move again: recovery without a terminal.
* Library: after each kill the SQLite file must pass ``integrity_check`` and hold every state the
  killed process had reported as committed, each one whole (nothing half-written).
"""

from __future__ import annotations

import math
import os
import random
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from browser import chrome_path, open_page

from iropro_testbed.rosproc import wait_until

HERE = Path(__file__).resolve().parent


def _node_pid(launcher: int, name: str) -> int:
    """The pid of roslaunch's child ``name`` (roslaunch gives each node its own process group, so
    killing the launcher's group would leave the node running: the fault is the node's death)."""
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            status = (d / "status").read_text()
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        ppid = int(next(l.split()[1] for l in status.splitlines() if l.startswith("PPid:")))
        if ppid == launcher and name in cmd:
            return int(d.name)
    raise AssertionError(f"no {name} process under roslaunch {launcher}")


def _simfixtures():  # type: ignore[no-untyped-def]
    sys.path.insert(0, str(HERE.parent / "ros"))
    import simfixtures

    return simfixtures


@pytest.mark.ros
@pytest.mark.browser
@pytest.mark.timeout(600)
def test_sim_sigkill_shows_disconnected_and_recovers(
    ros_node: str,
    ros_master: dict[str, str],  # type: ignore[no-untyped-def]
    tmp_path: Path,
) -> None:
    pw = pytest.importorskip("playwright.sync_api")
    if chrome_path() is None:
        pytest.skip("chromium-headless-shell not installed (make setup)")
    import rospy  # noqa: F401  (ros_node has initialised the node)

    from iropro_baxter.core.geometry import top_down
    from iropro_baxter.core.moves import teleop_to
    from iropro_baxter.robot.io import RosRobotIO
    from iropro_gui.app import GuiApp, GuiConfig
    from iropro_gui.ros_link import RosLink

    sf = _simfixtures()
    sim = sf.launch_sim(ros_master, tmp_path / "sim1.log", kinect="false", tf="false")
    app = GuiApp(GuiConfig(port=0), with_robot_model=False)
    link = RosLink(app)
    threading.Thread(target=link.spin, daemon=True).start()
    try:
        io = RosRobotIO()
        q = top_down(0.0)
        far = (0.65, -0.30, 0.0)  # above posA: reachable, and a few seconds away from the start pose
        with pw.sync_playwright() as p:
            browser, page = open_page(p, f"http://127.0.0.1:{app.port}")
            try:
                page.get_by_text("connected, enabled").first.wait_for(timeout=30_000)
                move = app.jobs.submit("Moving the arm", lambda job: teleop_to(io, "right", far, q, linear_steps=6))
                time.sleep(1.0)  # the arm is on its way
                os.kill(_node_pid(sim.p.pid, "baxter_sim"), signal.SIGKILL)  # kill -9 of the simulator
                page.get_by_text("disconnected").first.wait_for(timeout=30_000)
                assert move.wait(60), "the move job hangs after the simulator died"
                assert move.state == "failed", (move.state, move.error)
                assert "no IK solution" not in move.error, move.error  # it failed because the robot went away
                page.get_by_text("Moving the arm failed").first.wait_for(
                    timeout=20_000
                )  # said on the page (notification and status)
                page.get_by_role("button", name="STOP").click()  # the page still answers
                # ------------------------------------------------ the simulator comes back
                sim.stop()  # roslaunch ends by itself (the node was required); make sure
                sim = sf.launch_sim(ros_master, tmp_path / "sim2.log", kinect="false", tf="false")
                page.get_by_text("connected, disabled").first.wait_for(timeout=60_000)
                page.get_by_role("button", name="Enable robot").click(timeout=20_000)
                page.get_by_text("connected, enabled").first.wait_for(timeout=30_000)
                wait_until(lambda: not link.enable_button.visible, 10.0, "the Enable button to hide")
                target = (0.65, -0.25, 0.05)
                again = app.jobs.submit("Moving the arm", lambda job: teleop_to(io, "right", target, q, linear_steps=2))
                assert again.wait(60) and again.state == "done", (again.state, again.error)
                assert math.dist(io.endpoint_pose("right")[0], target) < 0.02
            except Exception:
                page.screenshot(path=str(tmp_path / "failure.png"))
                raise
            finally:
                browser.close()
    finally:
        app.close()
        sim.stop()


def _committed(proc: subprocess.Popen, count: int, timeout: float = 60.0) -> list[tuple[str, int]]:
    """Read the child's ``committed <problem> <goals>`` lines until ``count`` more have arrived."""
    out: list[tuple[str, int]] = []
    t0 = time.monotonic()
    while len(out) < count:
        assert time.monotonic() - t0 < timeout, "the save loop stopped committing"
        line = proc.stdout.readline()  # type: ignore[union-attr]
        assert line, f"the save loop died: {proc.stderr.read()}"  # type: ignore[union-attr]
        _, name, goals = line.split()
        out.append((name, int(goals)))
    return out


def test_sigkill_during_a_save_keeps_the_last_committed_state(tmp_path: Path) -> None:
    from iropro_baxter.core.library.store import Library

    db = tmp_path / "library.db"
    rng = random.Random(7)
    reported: dict[str, int] = {}  # problem -> goals, as the killed processes reported them committed
    for round_ in range(4):  # kill at a few different moments
        proc = subprocess.Popen(
            [sys.executable, str(HERE / "save_loop.py"), str(db)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            bufsize=1,
        )
        try:
            seen = _committed(proc, 10)
            time.sleep(rng.uniform(0.0, 0.05))  # land somewhere inside the next commits
        finally:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(10)
        rest = proc.stdout.read().split("\n")  # type: ignore[union-attr]
        seen += [(l.split()[1], int(l.split()[2])) for l in rest if l.startswith("committed ")]
        reported.update(seen)
        in_flight = seen[-1][0]  # the problem whose next goal may have been committed unreported
        con = sqlite3.connect(db)
        assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        con.close()
        with Library(db) as lib:  # opening also replays the WAL the killed process left
            probs = {p.name: p for p in lib.problems("saver")}
        for name, goals in reported.items():
            assert name in probs, f"round {round_}: committed {name} is missing; have {sorted(probs)}"
            have = len(probs[name].goals)
            assert have == goals or (name == in_flight and have == goals + 1), (round_, name, goals, have)
        extra = set(probs) - set(reported)
        assert len(extra) <= 1, f"round {round_}: unreported problems {sorted(extra)}"  # the one being written
        for p in probs.values():  # each one whole
            assert set(p.init.objects) == {"base1", "cube1", "posA", "posB", "posC", "posM"}, p
            assert 1 <= len(p.goals) <= 2, p
        reported.update({n: len(probs[n].goals) for n in extra | {in_flight}})  # committed, now the baseline
    assert len(reported) >= 20
