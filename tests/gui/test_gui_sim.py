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

The page is opened without Baxter's meshes (``with_robot_model=False``) except when the
walkthrough's pictures are made (IROPRO_UPDATE_DOCS=1): software WebGL draws them slowly on this
2-core machine, which makes every click crawl;
tests/gui/test_gui_shell.py and benchmarks/bench_gui.py cover the robot model in the browser.
"""

from __future__ import annotations

import math
import os
import re
import sys
import threading
import time
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest
from browser import (
    aim_camera,
    chrome_path,
    click,
    drag_gizmo_world,
    field,
    label_boxes,
    open_page,
    overlapping_labels,
    tab,
)

from iropro_baxter.core.tabletop import TABLE
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS
from iropro_testbed.rosproc import Proc, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.browser, pytest.mark.timeout(2400)]
HERE = Path(__file__).resolve().parent
SCENE = HERE / "study_scene.yaml"
GIZMO = "/world/teleop"
TABLE_Z = TABLE.top_z
MAX_DRAG = 0.12  # m per drag: the released arrow stays inside the 3-D view
#: The walkthrough's screenshots of task 1 (IROPRO_UPDATE_DOCS=1): at most this wide, palette PNG.
WALKTHROUGH = HERE.parents[1] / "docs" / "gui" / "walkthrough"
SHOT_WIDTH = 800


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
        #: the walkthrough's screenshots and captions; taken only when the docs are refreshed
        self.record = os.environ.get("IROPRO_UPDATE_DOCS") == "1"
        self.steps: list[tuple[Path, str]] = []

    def shot(self, name: str, caption: str) -> None:
        """A walkthrough screenshot of what the page shows now, with its one-line caption."""
        if not self.record:
            return
        self.page.wait_for_timeout(800)  # a frame or two of software GL after the last change
        path = self.shots / f"{len(self.steps) + 1:02d}-{name}.png"
        self.page.screenshot(path=str(path), timeout=90_000)
        self.steps.append((path, caption))

    def write_walkthrough(self) -> None:
        """docs/gui/walkthrough/: the screenshots, small (palette PNG, at most SHOT_WIDTH px wide),
        and a README captioning each in one line."""
        from PIL import Image

        if not self.steps:
            return
        WALKTHROUGH.mkdir(parents=True, exist_ok=True)
        for old in WALKTHROUGH.glob("*.png"):
            old.unlink()
        lines = [
            "# Study task 1 in the web GUI, from a new user's first click",
            "",
            "Headless Chromium (software WebGL, Baxter drawn with its light meshes) against `baxter_sim`",
            "and perception, the page driven by clicks only; the object names are perception's (the",
            "simulator's base1 and roof1). Re-made by `IROPRO_UPDATE_DOCS=1 .venv/bin/python -m pytest -q",
            "tests/gui/test_gui_sim.py -k task1` (`tests/gui/test_gui_sim.py`, fixture `task1`).",
            "",
        ]
        for path, caption in self.steps:
            img = Image.open(path).convert("RGB")
            if img.width > SHOT_WIDTH:
                img = img.resize((SHOT_WIDTH, round(img.height * SHOT_WIDTH / img.width)), Image.LANCZOS)
            img.quantize(colors=96, method=Image.Quantize.MEDIANCUT).save(WALKTHROUGH / path.name, optimize=True)
            lines.append(f"{len(lines) - 6}. [{path.name}]({path.name}): {caption}")
        (WALKTHROUGH / "README.md").write_text("\n".join(lines) + "\n")

    def labels_apart(self, drop: bool = False) -> int:
        """No two labels of the 3-D view overlap as the browser draws them (its camera, its font);
        ``drop``: the teaching gizmo's drop label too (when shown). Returns how many were checked."""
        texts = {f"/world/labels/{n}": pl.text for n, pl in self.app.scene.label_places().items()}
        lab = self.demo.teach.drop_label
        hanging = {"/world/teach_drop/label": lab.text} if drop and lab.visible else {}
        self.page.wait_for_function(
            "(ns) => ns.every(n => n in window.__viserMutable.nodePoseData)", arg=[*texts, *hanging], timeout=60_000
        )
        self.page.wait_for_timeout(500)  # the last pose update drawn
        boxes = label_boxes(self.page, texts, hanging)
        bad = overlapping_labels(boxes)
        assert not bad, f"labels overlap on the page: {bad}; boxes {boxes}"
        return len(boxes)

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

    def solve_and_execute(
        self, goals: list[tuple[str, str]], length: int, planner: str = "FF (fast)", shots: bool = False
    ) -> list[str]:
        """Problems tab: + new problem, detect, the goals with the row editor, solve, execute (all
        clicks); ``shots``: the walkthrough's screenshots of it."""
        shot = self.shot if shots else (lambda name, caption: None)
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
        goal_words = "; ".join(f"{self.perceived(o)} is on {w}" for o, w in goals)
        shot(
            "goal",
            "Problems → + new problem → 1. Initial State → Detect world objects; 2. Goal State: pick the object "
            f"and the position, Add goal ({goal_words}).",
        )
        click(page, "Solve problem")
        tab(page, "3. Generated Plan")
        self.text("Baxter has found the following plan to reach your goal:")
        lines = pe.plan_lines()
        assert len(lines) == length, lines
        for line in lines:
            self.text(line.split(": ", 1)[1])
        shot("plan", "Solve problem, then 3. Generated Plan: the plan in words; choose Autonomous and press Execute.")
        pick.choose("Execution", "Autonomous")
        click(page, "Execute")
        wait_until(lambda: self.app.jobs.busy(), 20.0, "the execution to start")
        self.idle(timeout=600)
        self.text("the goal holds", timeout=30_000)
        shot("executed", f"Executed in the simulator: {goal_words}, and the status says the goal holds.")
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
    docs = os.environ.get("IROPRO_UPDATE_DOCS") == "1"  # the walkthrough's pictures show Baxter (light meshes)
    app = GuiApp(GuiConfig(port=0), with_robot_model=docs)
    link = RosLink(app)
    threading.Thread(target=link.spin, daemon=True).start()
    panels = attach_panels(app, ctl)
    p = pw.sync_playwright().start()
    browser, page = open_page(p, f"http://127.0.0.1:{app.port}", viewport=(1100, 760))  # software GL: fewer pixels
    wait_until(lambda: len(app.server.get_clients()) == 1, 30.0, "the browser to register")
    try:  # a user closes viser's "Software WebGL rendering detected" note (it covers the view's corner)
        note = page.locator(".mantine-Notification-root", has_text="Software WebGL").locator("button").first
        note.click(timeout=15_000, no_wait_after=True)
    except Exception:
        pass  # not shown (a GPU), or already gone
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
    field(page, "New user name").fill("study", timeout=120_000)  # the first frames are slow (meshes)
    field(page, "New user name").press("Enter", timeout=120_000)  # the first frames are slow under load
    wait_until(lambda: w.panels["home"].new_name.value == "study", 10.0, "the name to reach the server")
    click(page, "+ Create")
    w.text("Current user: study")
    w.text("connected, enabled", timeout=60_000)  # RosRobotIO enabled the robot at start-up
    w.shot("new-user", "Home: type a user name in 'New user name' and press + Create.")
    # ------------------------------------------------ what is on the table (before the counted clicks)
    click(page, "Look at the table", timeout=90_000)  # the 3D view window, bottom left
    w.text(re.compile(r"Seen: \d+ objects? on the table"), timeout=120_000)
    wait_until(lambda: len(w.app.scene.label_places()) >= 6, 30.0, "the labels of 2 objects and 4 positions")
    assert w.labels_apart() >= 6, w.app.scene.label_places()  # the default view, as the browser draws it
    w.shot(
        "look-at-the-table",
        f"3D view window → Look at the table: {w.perceived('base1')} (BASE) on posA, {w.perceived('roof1')} "
        "(ROOF) on posC; no label overlaps another (moved ones have a leader line).",
    )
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
    w.shot(
        "recording",
        "Actions → + new action → 2. Demonstration → Arm: right → Start demonstration: Baxter detects the "
        "table and records.",
    )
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
    w.shot("at-grasp-height", f"Target: {base1} (BASE) → Go down to grasp height: the suction cup on its top.")
    clicks.click("Save gripper pose")
    w.text("Saved:")
    clicks.click("Close gripper")
    w.text("Gripper closed: holding something")
    w.shot("holding", f"Save gripper pose, then Close gripper: Baxter holds {base1}.")
    clicks.choose("Target", "posM (position)")
    clicks.click("Place on it")
    w.idle()
    assert not w.failed(), w.failed()
    w.text(re.compile(rf"Holding {base1}: its bottom is \d+\.\d cm above posM"))  # the live distance
    assert w.labels_apart(drop=True) >= 6  # the drop label ("... down to posM") covers no other label
    w.shot("placed", f"Target: posM (position) → Place on it: {base1}'s bottom just above posM, said live.")
    clicks.click("Save gripper pose")
    w.text(re.compile(rf"Saved: relative to posM \(position\): gripper .* holding {base1}"))
    clicks.click("Open gripper")
    w.text("Gripper opened")
    w.text(f"open the gripper: let go of {base1}")  # 'What will be saved', in words
    assert sum("relative to" in s for s in ed.demo_steps()) == 2, ed.demo_steps()  # the two saved poses
    w.shot("released", "Save gripper pose, then Open gripper: 'What will be saved' lists the four steps in words.")
    clicks.click("Finish demonstration")
    w.text("Robot learned the action", timeout=180_000)
    w.idle()
    w.text("take a BASE from one position and put it on another position")
    w.shot("learned", "Finish demonstration: nothing else moved, so the action is learned and said as a sentence.")
    assert clicks.n <= 15, clicks.log  # the target for study task 1
    print(f"study task 1 taught in {clicks.n} clicks: {clicks.log}", flush=True)
    w.taught = ed.name
    gt = ground_truth()["objects"]["base1"]["position"]
    assert math.dist(gt[:2], DEFAULT_POSITIONS["posM"]) < 0.03, gt  # the demonstration itself moved it
    tab(page, "3. Conditions")
    page.get_by_role("button", name="✕  obj is on from").first.wait_for(timeout=20_000)
    # ------------------------------------------------ use it: base1 onto posB
    lines = w.solve_and_execute([("base1", "posB")], 1, shots=True)
    assert lines[0].startswith(f"Action 1: {w.taught}(")
    gt = ground_truth()["objects"]["base1"]["position"]
    assert math.dist(gt[:2], DEFAULT_POSITIONS["posB"]) < 0.03, gt
    page.screenshot(path=str(w.shots / "task1.png"))
    w.write_walkthrough()
    w.record = False  # the walkthrough is task 1's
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


@pytest.mark.slow
def test_a_knocked_object_is_reported_and_left_out_of_the_action(task1: Walk) -> None:
    """A demonstration during which roof1 is pushed 5 cm (the "experimenter" moves it, as an arm
    brushing it would): Finish names it on the page and stores nothing; Accept anyway learns only
    what the carried object did (no ROOF parameter)."""
    from iropro_testbed.sim_tools import ground_truth, place_object

    page, w = task1.page, task1
    ed = w.ctl.actions_ed
    objs = ground_truth()["objects"]
    assert math.dist(objs["base1"]["position"][:2], DEFAULT_POSITIONS["posB"]) < 0.03, objs["base1"]  # task 1's end
    clicks = Clicks(page)
    clicks.tab("Actions")
    clicks.click("+ new action")
    clicks.tab("2. Demonstration")
    clicks.choose("Arm", "right")
    clicks.click("Start demonstration")
    w.text("Recording", timeout=120_000)
    w.idle()
    base1 = w.perceived("base1")
    clicks.choose("Target", f"{base1} (BASE)")
    clicks.click("Go down to grasp height")
    w.idle()
    clicks.click("Save gripper pose")
    w.text("Saved:")
    clicks.click("Close gripper")
    w.text("Gripper closed: holding something")
    roof = objs["roof1"]["position"]
    place_object("roof1", roof[0] + 0.05, roof[1])  # knocked while the arm carries base1
    clicks.choose("Target", "posA (position)")
    clicks.click("Place on it")
    w.idle()
    clicks.click("Save gripper pose")
    w.text(re.compile(r"Saved: relative to posA"))
    clicks.click("Open gripper")
    w.text("Gripper opened")
    clicks.click("Finish demonstration")
    w.text(re.compile(r"\(ROOF\) moved \d+\.\d cm but was not carried"), timeout=180_000)
    w.idle()
    assert ed.demonstrating, "nothing may be stored while a knocked object is unexplained"
    page.get_by_role("button", name="Redo from the last pose", exact=True).wait_for(timeout=30_000)
    page.screenshot(path=str(w.shots / "knocked.png"))
    clicks.click("Accept anyway")
    w.text("Robot learned the action", timeout=180_000)
    w.idle()
    a = w.ctl.library.action("study", ed.name)
    assert a.schema.signature().endswith("(BASE, POSITION, POSITION)"), a.schema.signature()  # no ROOF
    place_object("roof1", *DEFAULT_POSITIONS["posC"])  # the experimenter puts it back
