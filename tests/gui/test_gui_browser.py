"""End to end in headless Chromium, over the fake robot world (no ROS): create a user, teach an
action by demonstration (gizmo releases are the panel's teleop job), see the inferred conditions,
make a problem, solve, see the plan, execute; then an unsolvable goal shows the diagnosis.
Screenshots: tmp_path on every run; docs/gui.png is refreshed only with IROPRO_UPDATE_DOCS=1."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from browser import chrome_path, open_page, wait_for

from iropro_baxter.core.geometry import top_down
from iropro_baxter.core.world import Atom
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS

pytestmark = pytest.mark.browser
DOCS = Path(__file__).resolve().parents[2] / "docs" / "gui.png"


def _click(page, name: str) -> None:  # type: ignore[no-untyped-def]
    page.get_by_role("button", name=name, exact=True).first.click()


def _input(page, label: str):  # type: ignore[no-untyped-def]
    """viser's text input next to ``label`` (its <label for> does not match the input's id)."""
    return (
        page.locator("label", has_text=label)
        .first.locator("xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]")
        .locator("input")
        .first
    )


def _tab(page, name: str) -> None:  # type: ignore[no-untyped-def]
    page.get_by_role("tab", name=name).first.click()


def test_teach_solve_execute_and_diagnose_in_browser(gui, ctl, world, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    pw = pytest.importorskip("playwright.sync_api")
    if chrome_path() is None:
        pytest.skip("chromium-headless-shell not installed (make setup)")
    app, panels = gui
    demo = panels["actions"].demo
    with pw.sync_playwright() as p:
        browser, page = open_page(p, f"http://127.0.0.1:{app.port}", viewport=(1400, 1000))
        try:
            page.get_by_text("Welcome to Baxter's Programming Interface!").wait_for(timeout=20_000)
            _input(page, "New user name").fill("alice")
            _input(page, "New user name").press("Enter")
            wait_for(lambda: panels["home"].new_name.value == "alice")
            _click(page, "+ Create")
            page.get_by_text("Current user: alice").first.wait_for(timeout=10_000)
            # ------------------------------------------------ teach by demonstration
            _tab(page, "Actions")
            page.get_by_text("Baxter hasn't learned any actions yet").wait_for(timeout=10_000)
            _click(page, "+ new action")
            _tab(page, "2. Demonstration")
            _click(page, "Start demonstration")
            wait_for(lambda: ctl.actions_ed.demonstrating and demo.gizmo.visible)
            _click(page, "Open gripper")
            page.get_by_text("Gripper opened").first.wait_for(timeout=10_000)
            x, y = DEFAULT_POSITIONS["posA"]
            q = top_down()

            def drag_to(xyz) -> None:  # type: ignore[no-untyped-def]
                """What a gizmo release does: the panel's teleop job from the gizmo's pose. The
                jobs before it (a click's) end first: each puts the gizmo back on the gripper."""
                wait_for(lambda: not app.jobs.busy(), what="the jobs before the drag")
                demo.gizmo.position = xyz
                job = app.jobs.submit("Moving the arm", lambda job: demo._teleop())
                assert job.wait(60), "the teleop job did not end in 60 s"
                assert job.state == "done" and job.result is True, (job.state, job.error)
                reached = world.endpoint_pose("right")[0]
                assert max(abs(a - b) for a, b in zip(reached, xyz)) < 0.01, (reached, xyz)

            demo.gizmo.wxyz = (q[3], q[0], q[1], q[2])
            drag_to((x, y, -0.10))
            drag_to((x, y, -0.18))
            _click(page, "Save gripper pose")
            page.get_by_text("relative to base1").first.wait_for(timeout=10_000)
            _click(page, "Close gripper")
            page.get_by_text("Gripper closed: holding something").wait_for(timeout=10_000)
            drag_to((x, y, -0.05))
            bx, by = DEFAULT_POSITIONS["posB"]
            drag_to((bx, by, -0.175))
            _click(page, "Save gripper pose")
            page.get_by_text("relative to posB").first.wait_for(timeout=10_000)
            _click(page, "Open gripper")
            _click(page, "Finish demonstration")
            page.get_by_text("Robot learned the action action1(BASE, POSITION, POSITION)").wait_for(timeout=15_000)
            _tab(page, "3. Conditions")
            for text in ("obj is on from", "to is clear", "obj is on to"):
                page.get_by_role("button", name=f"✕  {text}").first.wait_for(timeout=10_000)
            _click(page, "Add precondition")  # the default row: obj is on obj
            page.get_by_text("An element can't be set on himself").wait_for(timeout=10_000)
            # ------------------------------------------------ problem, solve, plan, execute
            _tab(page, "Problems")
            _click(page, "+ new problem")
            _tab(page, "1. Initial State")
            _click(page, "Detect world objects")
            page.get_by_role("button", name="✕  base1 is on posB").wait_for(timeout=15_000)
            ed = ctl.problems_ed
            _tab(page, "2. Goal State")
            ed.add_goal("base1", False, "on", "posM")  # the row widget is exercised above
            page.get_by_role("button", name="✕  base1 is on posM").wait_for(timeout=10_000)
            _click(page, "Solve problem")
            _tab(page, "3. Generated Plan")
            page.get_by_text("Baxter has found the following plan to reach your goal:").wait_for(timeout=20_000)
            page.get_by_text("action1(base1, posB, posM)").wait_for(timeout=10_000)
            page.get_by_role("combobox").last.wait_for(timeout=5_000)
            panels["problems"].exec_mode.value = "Autonomous"
            _click(page, "Execute")
            page.get_by_text("the goal holds").first.wait_for(timeout=30_000)
            assert Atom("on", ("base1", "posM")) in world.detect().state.atoms
            page.screenshot(path=str(tmp_path / "plan.png"))
            # ------------------------------------------------ failing case → diagnosis
            _click(page, "+ new problem")
            ed.detect()
            ed.add_goal("cube1", False, "on", "posA")
            _tab(page, "2. Goal State")
            _click(page, "Solve problem")
            _tab(page, "3. Generated Plan")
            page.get_by_text("Baxter couldn't find a way").first.wait_for(timeout=20_000)
            _tab(page, "Debug")
            page.get_by_text("No plan exists for this goal").wait_for(timeout=10_000)
            from iropro_gui.wording import unique_fixes

            texts = [t for _, _, t in unique_fixes(ed.diagnosis().findings)]
            k = texts.index("change ?obj of action1 from BASE to OBJECT") + 1
            page.get_by_text(f"Fix {k}: change obj of action1 from BASE to OBJECT").wait_for(timeout=10_000)
            fix = page.get_by_role("button", name=f"Apply fix {k}", exact=True)
            fix.wait_for(timeout=10_000)
            page.screenshot(path=str(tmp_path / "gui.png"))
            fix.click()
            page.get_by_text("Step 1 of 1").first.wait_for(timeout=20_000)  # solved after the fix: simulation
            assert ed.plan_lines() == ["Action 1: action1(cube1, posC, posA)"]
            if os.environ.get("IROPRO_UPDATE_DOCS") == "1":  # never touch the checkout in CI
                DOCS.parent.mkdir(exist_ok=True)
                shutil.copy(tmp_path / "plan.png", DOCS)
        except Exception:
            page.screenshot(path=str(tmp_path / "failure.png"))
            (tmp_path / "failure.html").write_text(page.content())
            print(f"\nscreenshot: {tmp_path / 'failure.png'}")
            raise
        finally:
            browser.close()
