"""The user study's tasks 1-3 (the paper's Table II) done in the browser against the real stack.

sim.launch + perception.launch on the private master; the GUI as ``rosrun iropro_baxter gui`` wires
it (RosRobotIO, perception's detect, Planner, RosLink) in this process. Everything the "user" does
goes through the page: typing, clicks, dropdowns, and real mouse drags of the gizmo in the 3-D
view (browser.py projects its arrows with the browser's camera). Only the checks read server state
and the simulator's ground truth. Between tasks the "experimenter" puts base2 on posB by hand
(``place_object``), as in the study.

1. teach "move a BASE with suction" (right arm) by showing base1 posA → posM with the assisted
   targets (Target base1 · Go down to grasp height · Save · Close · Target posM · Place on it ·
   Save · Open · Finish), in at most 15 clicks counted from the Actions tab; solve and execute
   base1 → posB;
2. a new problem, base1 → posM, with the same action;
3. swap base1 (posM) and base2 (posB): a 3-step plan through posA, roof1 blocks posC.

Task 1 runs in the default suite (the issue's browser test that execution moves the object in
the simulator); tasks 2 and 3 are ``slow``: every gizmo drag waits for software-GL frames, so
task 1 alone takes minutes here.

The page is opened without Baxter's meshes (``with_robot_model=False``): software WebGL draws
them at well under 1 fps on this 2-core machine, which makes every click crawl;
tests/gui/test_gui_shell.py and benchmarks/bench_gui.py cover the robot model in the browser.
"""

from __future__ import annotations

import math
import re
import sys
import threading
import time
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest
from browser import aim_camera, chrome_path, click, drag_gizmo_world, field, open_page, tab

from iropro_baxter.core.tabletop import TABLE
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS
from iropro_testbed.rosproc import Proc, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.browser, pytest.mark.timeout(2400)]
HERE = Path(__file__).resolve().parent
SCENE = HERE / "study_scene.yaml"
GIZMO = "/world/teleop"
TABLE_Z = TABLE.top_z
MAX_DRAG = 0.12  # m per drag: the released arrow stays inside the 3-D view


@pytest.fixture(scope="module")
def stack(ros_node: str, ros_master: dict[str, str], tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """Module-scoped sim + perception, stopped before tests/ros start their own session sim."""
    import rosservice

    sys.path.insert(0, str(HERE.parent / "ros"))
    import simfixtures

    logs = tmp_path_factory.mktemp("gui_sim")
    sim = simfixtures.launch_sim(ros_master, logs / "sim.log", scene=str(SCENE))
    per = Proc(["roslaunch", "--wait", "iropro_baxter", "perception.launch"], ros_master, logs / "perception.log")
    try:
        wait_until(
            lambda: "/iropro/detect" in set(rosservice.get_service_list() or []) or not per.alive(),
            60.0,
            "/iropro/detect",
        )
        yield None
    finally:
        per.stop()
        sim.stop()


class Walk:
    """The GUI, one browser page on it, and the few moves a user makes, as helpers."""

    def __init__(self, app: Any, ctl: Any, panels: dict, page: Any, shots: Path) -> None:
        self.app, self.ctl, self.panels, self.page, self.shots = app, ctl, panels, page, shots
        self.demo = panels["actions"].demo
        self.taught: str | None = None
        self.releases = 0  # gizmo drags ended, as the server saw them (after the panel's own handler)
        self.demo.gizmo.on_update(lambda e: self._released() if e.phase == "end" else None)

    def _released(self) -> None:
        self.releases += 1

    def idle(self, timeout: float = 180.0) -> None:
        """Wait for the job queue to drain (the status line's progress bar disappears)."""
        wait_until(lambda: not self.app.jobs.busy(), timeout, "the GUI's jobs")

    def failed(self) -> list[tuple[str, str | None]]:
        """The jobs that failed so far (title, error): a refused move is a failed job."""
        return [(j.title, j.error) for j in self.app.jobs.history if str(j.state).endswith("failed")]

    def text(self, text: str | re.Pattern[str], timeout: float = 60_000) -> None:
        try:
            self.page.get_by_text(text).first.wait_for(timeout=timeout)
        except Exception as e:  # say what the GUI showed instead
            raise AssertionError(f"{text!r} never shown; the GUI's messages: {self.ctl.messages!r}") from e

    def move_gizmo_to(self, target: tuple[float, float, float], tol: float = 0.002) -> None:
        print(f"gizmo -> {tuple(round(c, 3) for c in target)}", flush=True)
        """Drag the gizmo to ``target`` with the mouse, correcting like a user until within ``tol``."""
        client = next(iter(self.app.server.get_clients().values()))
        for _ in range(12):
            pos = np.array(self.demo.gizmo.position, float)
            delta = np.asarray(target, float) - pos
            if np.linalg.norm(delta) < tol:
                break
            if np.linalg.norm(delta) > MAX_DRAG:  # a long way: several drags, the arrows stay on screen
                delta *= MAX_DRAG / np.linalg.norm(delta)
            aim_camera(client, pos)
            self.page.wait_for_timeout(800)  # the camera message and a frame
            ends, jobs = self.releases, len(self.app.jobs.history)
            n = drag_gizmo_world(self.page, GIZMO, self.demo.gizmo.wxyz, delta, scale=0.18)
            wait_until(lambda: self.releases >= ends + n, 30.0, "the server to see the drags end")
            self.idle()  # each release queued a "Moving the arm" job (IK, then the arm follows)
            failed = [j for j in self.app.jobs.history[jobs:] if j.state != "done"]
            assert not failed, [(j.title, j.error) for j in failed]
        err = np.linalg.norm(np.asarray(target) - np.array(self.demo.gizmo.position, float))
        assert err < 2 * tol, (
            f"gizmo {err * 1000:.1f} mm from {target} after 12 drags; the GUI said: {self.ctl.message('demo')!r}"
        )

    def perceived(self, sim_name: str) -> str:
        """The perception's name for a simulated object (nearest detected landmark)."""
        from iropro_testbed.sim_tools import ground_truth

        at = ground_truth()["objects"][sim_name]["position"]
        lms = [lm for lm in self.ctl.detected.landmarks.values() if lm.type != "position"]
        best = min(lms, key=lambda lm: math.dist(lm.position, at))
        assert math.dist(best.position, at) < 0.05, (sim_name, at, best)
        return best.name

    def solve_and_execute(self, goals: list[tuple[str, str]], length: int, planner: str = "FF (fast)") -> list[str]:
        """Problems tab: + new problem, detect, the goals with the row editor, solve, execute (all clicks)."""
        page, pe = self.page, self.ctl.problems_ed
        pick = Clicks(page)  # dropdowns with the long timeout (the page is slow under load)
        tab(page, "Problems")
        click(page, "+ new problem")
        tab(page, "1. Initial State")
        click(page, "Detect world objects")
        self.text(re.compile(r"Detected \d+ elements"))
        self.idle()
        tab(page, "2. Goal State")
        for obj, where in goals:
            name = self.perceived(obj)
            pick.choose("Goal: element 1", name)
            pick.choose("element 2", where)
            click(page, "Add goal")
            page.get_by_role("button", name=f"✕  {name} is on {where}").wait_for(timeout=20_000)
        pick.choose("Planner", planner)
        click(page, "Solve problem")
        tab(page, "3. Generated Plan")
        self.text("Baxter has found the following plan to reach your goal:")
        lines = pe.plan_lines()
        assert len(lines) == length, lines
        for line in lines:
            self.text(line.split(": ", 1)[1])
        pick.choose("Execution", "Autonomous")
        click(page, "Execute")
        wait_until(lambda: self.app.jobs.busy(), 20.0, "the execution to start")
        self.idle(timeout=600)
        self.text("the goal holds", timeout=30_000)
        return lines


class Clicks:
    """The user's clicks, counted as a user makes them: a button or a tab is one, a dropdown two
    (open it, pick the option) unless it already shows the option."""

    def __init__(self, page: Any) -> None:
        self.page, self.n, self.log = page, 0, []  # type: ignore[var-annotated]

    def _count(self, k: int, what: str) -> None:
        self.n += k
        self.log.append(what)

    def click(self, name: str) -> None:
        click(self.page, name, timeout=90_000)
        self._count(1, name)

    def tab(self, name: str) -> None:
        self.page.get_by_role("tab", name=name).locator("visible=true").first.click(timeout=90_000)
        self._count(1, f"tab {name}")

    def choose(self, label: str, option: str, timeout: float = 90_000) -> None:
        """As browser.choose, with a timeout for a page that software GL keeps busy under load."""
        box = field(self.page, label)
        if box.input_value() == option:
            self._count(0, f"{label}: {option} (already)")
            return
        box.click(timeout=timeout)
        self.page.get_by_role("option", name=option, exact=True).locator("visible=true").first.click(timeout=timeout)
        self.page.wait_for_function("([el, v]) => el.value === v", arg=[box.element_handle(), option], timeout=timeout)
        self._count(2, f"{label}: {option}")


@pytest.fixture(scope="module")
def walk(stack, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Walk]:  # type: ignore[no-untyped-def]
    pw = pytest.importorskip("playwright.sync_api")
    if chrome_path() is None:
        pytest.skip("chromium-headless-shell not installed (make setup)")
    from iropro_gui.app import GuiApp, GuiConfig, attach_panels, build_controller
    from iropro_gui.ros_link import RosLink

    shots = tmp_path_factory.mktemp("gui_walk")
    ctl = build_controller(shots / "library.db")
    app = GuiApp(GuiConfig(port=0), with_robot_model=False)
    link = RosLink(app)
    threading.Thread(target=link.spin, daemon=True).start()
    panels = attach_panels(app, ctl)
    p = pw.sync_playwright().start()
    browser, page = open_page(p, f"http://127.0.0.1:{app.port}", viewport=(1100, 760))  # software GL: fewer pixels
    wait_until(lambda: len(app.server.get_clients()) == 1, 30.0, "the browser to register")
    try:
        yield Walk(app, ctl, panels, page, shots)
    finally:
        try:
            page.screenshot(path=str(shots / "last.png"), timeout=10_000)
            print(f"\nlast screenshot: {shots / 'last.png'}")
        except Exception as e:  # keep the test's own failure visible
            print(f"no screenshot: {e}")
        browser.close()
        p.stop()
        app.close()
        ctl.planner.close()  # type: ignore[attr-defined]


@pytest.fixture(scope="module")
def task1(walk: Walk) -> Walk:
    """Task 1 once per module: the taught action and base1 executed to posB (later tasks build on it)."""
    from iropro_testbed.sim_tools import ground_truth

    page, w = walk.page, walk
    ed = w.ctl.actions_ed
    # ------------------------------------------------ a new user
    w.text("Welcome to Baxter's Programming Interface!")
    field(page, "New user name").fill("study")
    field(page, "New user name").press("Enter", timeout=120_000)  # the first frames are slow under load
    wait_until(lambda: w.panels["home"].new_name.value == "study", 10.0, "the name to reach the server")
    click(page, "+ Create")
    w.text("Current user: study")
    w.text("connected, enabled", timeout=60_000)  # RosRobotIO enabled the robot at start-up
    # ------------------------------------------------ teach by demonstration (right arm = suction), assisted
    clicks = Clicks(page)
    clicks.tab("Actions")
    clicks.click("+ new action")
    clicks.tab("2. Demonstration")
    clicks.choose("Arm", "right")
    clicks.click("Start demonstration")
    w.text("Recording", timeout=120_000)
    w.idle()
    assert ed.demonstrating and w.demo.gizmo.visible
    # not needed for the task (the targets point the gripper down), so not counted: it must work from
    # the start pose, where the arm is stretched out (issue 16: "no IK solution" at yaw 0)
    click(page, "Point the gripper straight down", timeout=90_000)
    w.idle()
    assert not w.failed(), w.failed()
    base1 = w.perceived("base1")
    clicks.choose("Target", f"{base1} (BASE)")
    clicks.click("Go down to grasp height")  # comes in from 10 cm above, as 'Move above it' would go
    w.idle()
    assert not w.failed(), w.failed()
    clicks.click("Save gripper pose")
    w.text("Saved:")
    clicks.click("Close gripper")
    w.text("Gripper closed: holding something")
    clicks.choose("Target", "posM (position)")
    clicks.click("Place on it")
    w.idle()
    assert not w.failed(), w.failed()
    w.text(re.compile(rf"Holding {base1}: its bottom is \d+\.\d cm above posM"))  # the live distance
    clicks.click("Save gripper pose")
    w.text(re.compile(rf"Saved: relative to posM \(position\): gripper .* holding {base1}"))
    clicks.click("Open gripper")
    w.text("Gripper opened")
    w.text(f"open the gripper: let go of {base1}")  # 'What will be saved', in words
    assert sum("relative to" in s for s in ed.demo_steps()) == 2, ed.demo_steps()  # the two saved poses
    clicks.click("Finish demonstration")
    w.text("Robot learned the action", timeout=180_000)
    w.idle()
    w.text("take a BASE from one position and put it on another position")
    assert clicks.n <= 15, clicks.log  # the target for study task 1
    print(f"study task 1 taught in {clicks.n} clicks: {clicks.log}", flush=True)
    w.taught = ed.name
    gt = ground_truth()["objects"]["base1"]["position"]
    assert math.dist(gt[:2], DEFAULT_POSITIONS["posM"]) < 0.03, gt  # the demonstration itself moved it
    tab(page, "3. Conditions")
    page.get_by_role("button", name="✕  obj is on from").first.wait_for(timeout=20_000)
    # ------------------------------------------------ use it: base1 onto posB
    lines = w.solve_and_execute([("base1", "posB")], 1)
    assert lines[0].startswith(f"Action 1: {w.taught}(")
    gt = ground_truth()["objects"]["base1"]["position"]
    assert math.dist(gt[:2], DEFAULT_POSITIONS["posB"]) < 0.03, gt
    page.screenshot(path=str(w.shots / "task1.png"))
    return w


def test_study_task1_teach_move_base_then_move_it_to_posB(task1: Walk) -> None:
    a = task1.ctl.library.action("study", task1.taught)
    assert a.schema.signature().endswith("(BASE, POSITION, POSITION)"), a.schema.signature()
    assert a.program.arm == "right"


@pytest.mark.slow
def test_study_task2_new_problem_with_the_same_action(task1: Walk) -> None:
    from iropro_testbed.sim_tools import ground_truth

    lines = task1.solve_and_execute([("base1", "posM")], 1)
    assert lines[0].startswith(f"Action 1: {task1.taught}(") and lines[0].endswith(", posB, posM)"), lines
    gt = ground_truth()["objects"]["base1"]["position"]
    assert math.dist(gt[:2], DEFAULT_POSITIONS["posM"]) < 0.03, gt
    assert len(task1.ctl.actions()) == 1  # no new teaching: the same action


@pytest.mark.slow
def test_study_task3_swap_two_bases(task1: Walk) -> None:
    from iropro_testbed.sim_tools import ground_truth, place_object

    if math.dist(ground_truth()["objects"]["base1"]["position"][:2], DEFAULT_POSITIONS["posM"]) > 0.03:
        task1.solve_and_execute([("base1", "posM")], 1)  # task 2 did not run: put base1 on posM first
    place_object("base2", *DEFAULT_POSITIONS["posB"])  # the experimenter sets up task 3
    time.sleep(1.0)
    lines = task1.solve_and_execute([("base1", "posB"), ("base2", "posM")], 3, planner="Optimal (shortest plan)")
    assert all(l.split(": ", 1)[1].startswith(f"{task1.taught}(") for l in lines), lines
    objs = ground_truth()["objects"]
    assert math.dist(objs["base1"]["position"][:2], DEFAULT_POSITIONS["posB"]) < 0.03, objs["base1"]
    assert math.dist(objs["base2"]["position"][:2], DEFAULT_POSITIONS["posM"]) < 0.03, objs["base2"]
    task1.page.screenshot(path=str(task1.shots / "task3.png"))
