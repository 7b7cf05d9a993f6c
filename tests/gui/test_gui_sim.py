"""The real wiring in the simulator: sim.launch + perception.launch on the private master, the GUI
in this process (RosRobotIO, perception's detect, Planner). The page shows the robot and the
detected objects; an action taught by demonstration (gizmo releases = the panel's teleop job)
is used by a solved plan whose execution moves the BASE in the simulator (ground truth)."""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Iterator

import pytest

from iropro_baxter.core.geometry import top_down
from iropro_baxter.rosproc import Proc, wait_until
from iropro_baxter.teaching.ground_truth_world import DEFAULT_POSITIONS

from browser import chrome_path, open_page

pytestmark = [pytest.mark.ros, pytest.mark.browser, pytest.mark.timeout(900)]
_ROS = Path(__file__).parent.parent / "ros" / "conftest.py"


def _ros_conftest():  # type: ignore[no-untyped-def]
    """tests/ros/simfixtures.py (launch_sim, GRASP_SCENE), imported by path."""
    import sys

    sys.path.insert(0, str(_ROS.parent))
    import simfixtures

    return simfixtures


@pytest.fixture(scope="module")
def stack(ros_node: str, ros_master: dict[str, str], tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """Module-scoped sim + perception, stopped before tests/ros start their own session sim."""
    import rosservice

    ros = _ros_conftest()
    logs = tmp_path_factory.mktemp("gui_sim")
    sim = ros.launch_sim(ros_master, logs / "sim.log", scene=str(ros.GRASP_SCENE))
    per = Proc(["roslaunch", "--wait", "iropro_baxter", "perception.launch"], ros_master, logs / "perception.log")
    try:
        wait_until(lambda: "/iropro/detect" in set(rosservice.get_service_list() or []) or not per.alive(), 60.0,
                   "/iropro/detect")
        yield None
    finally:
        per.stop()
        sim.stop()


def test_teach_plan_execute_in_sim_through_the_gui(stack, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    pw = pytest.importorskip("playwright.sync_api")
    if chrome_path() is None:
        pytest.skip("chromium-headless-shell not installed (make setup)")
    from iropro_baxter.robot.sim_tools import ground_truth

    from iropro_gui.app import GuiApp, GuiConfig, attach_panels, build_controller
    from iropro_gui.ros_link import RosLink

    ctl = build_controller(tmp_path / "library.db")
    app = GuiApp(GuiConfig(port=0))
    RosLink(app)
    panels = attach_panels(app, ctl)
    demo = panels["actions"].demo
    try:
        with pw.sync_playwright() as p:
            browser, page = open_page(p, f"http://127.0.0.1:{app.port}")
            try:
                assert ctl.create_domain("house")
                det = ctl.detect()
                base = next(n for n, t in det.state.objects.items() if t == "base")
                page.wait_for_function(
                    "n => Object.keys((window.__viserMutable||{}).nodeRefFromName||{}).some(k => k.endsWith('/left_gripper'))"
                    " && Object.keys(window.__viserMutable.nodeRefFromName).includes('/world/objects/' + n)",
                    arg=base, timeout=60_000)
                ed = ctl.actions_ed
                assert app.jobs.submit("start", lambda job: demo._start()).wait(60) and ed.demonstrating, ctl.message("demo")
                io, q = ctl.teacher.io, top_down(0.0)
                demo.gizmo.wxyz = (q[3], q[0], q[1], q[2])

                def drag(xyz) -> None:  # type: ignore[no-untyped-def]
                    demo.gizmo.position = xyz
                    assert app.jobs.submit("move", lambda job: demo._teleop()).wait(60), ctl.message("demo")

                o = ground_truth()["objects"]["base1"]
                x, y, z = o["position"]
                top = z + o["dims"][2] / 2
                ed.gripper(False)
                drag((x, y, io.endpoint_pose("right")[0][2]))
                drag((x, y, top + 0.10))
                drag((x, y, top))
                assert ed.save_pose() and ed.gripper(True), ctl.message("demo")
                drag((x, y, top + 0.10))
                dx, dy = DEFAULT_POSITIONS["posB"]
                place = -0.22 + o["dims"][2] + 0.005
                drag((dx, dy, place + 0.10))
                drag((dx, dy, place))
                assert ed.save_pose()
                ed.gripper(False)
                drag((dx, dy, place + 0.10))
                drag((dx, dy - 0.2, 0.25))  # out of the camera's view of the table before detecting again
                assert app.jobs.submit("finish", lambda job: ed.finish_demo()).wait(60) and ed.name, ctl.message("demo")
                page.get_by_role("tab", name="Actions").first.click(force=True, timeout=60_000)
                page.get_by_role("tab", name="3. Conditions").first.click(force=True, timeout=60_000)
                page.get_by_role("button", name="✕  obj is on from").first.wait_for(timeout=20_000)
                pe = ctl.problems_ed
                pe.new()
                assert pe.detect() and pe.add_goal(base, False, "on", "posM") and pe.solve("ff"), ctl.message("plan")
                page.get_by_role("tab", name="Problems").first.click(force=True, timeout=60_000)
                page.get_by_role("tab", name="3. Generated Plan").first.click(force=True, timeout=60_000)
                page.get_by_text(f"{ed.name}({base}, posB, posM)").wait_for(timeout=20_000)
                job = app.jobs.submit("execute", lambda job: pe.execute(job, confirm=False))
                assert job.wait(180) and job.result is True, ctl.message("execution")
                gt = ground_truth()["objects"]["base1"]["position"]
                assert math.dist(gt[:2], DEFAULT_POSITIONS["posM"]) < 0.03, gt
                page.get_by_text("the goal holds").first.wait_for(timeout=20_000)
            except Exception:
                try:
                    page.screenshot(path=str(tmp_path / "failure.png"), timeout=10_000)
                except Exception as e:  # keep the original failure visible
                    print(f"no screenshot: {e}")
                raise
            finally:
                browser.close()
    finally:
        app.close()
        ctl.planner.close()  # type: ignore[attr-defined]
