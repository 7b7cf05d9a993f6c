"""A real mouse drag on the demonstration gizmo in headless Chromium (fake robot, no ROS).

Why this test: the other GUI tests set the gizmo's pose from Python, so nothing proved that a
user's drag in the 3-D canvas reaches the server and moves the arm. Here the camera is put at a
known pose through viser's per-client camera API, the gizmo's arrows are projected to pixels
with the browser's own three.js camera, and playwright's mouse presses, moves and releases on
them. The server must see the drag (start/update/end), the gizmo must have moved along the
dragged axes (the table's: x away from the robot, z up), and the release's IK job must have moved
the fake arm to the gizmo without turning the gripper.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from browser import aim_camera, chrome_path, drag_gizmo_axis, drag_gizmo_world, open_page, project, wait_for

pytestmark = pytest.mark.browser
GIZMO = "/world/teleop"


def _idle(app) -> bool:  # type: ignore[no-untyped-def]
    return not app.jobs.busy()


def test_mouse_drag_on_the_gizmo_moves_the_arm(gui, ctl, world) -> None:  # type: ignore[no-untyped-def]
    pw = pytest.importorskip("playwright.sync_api")
    if chrome_path() is None:
        pytest.skip("chromium-headless-shell not installed (make setup)")
    app, panels = gui
    demo = panels["actions"].demo
    phases: list[str] = []
    demo.gizmo.on_update(lambda e: phases.append(e.phase))
    with pw.sync_playwright() as p:
        browser, page = open_page(p, f"http://127.0.0.1:{app.port}", viewport=(1280, 800))
        try:
            assert ctl.create_domain("dragger")
            page.get_by_role("tab", name="Actions").first.click(timeout=120_000)  # the first frame is slow under load
            page.get_by_role("button", name="+ new action", exact=True).click()
            page.get_by_role("tab", name="2. Demonstration").first.click()
            page.get_by_role("button", name="Start demonstration", exact=True).click()
            wait_for(lambda: ctl.actions_ed.demonstrating and demo.gizmo.visible, what="the demonstration to start")
            wait_for(lambda: len(app.server.get_clients()) == 1, what="the browser to register")
            client = next(iter(app.server.get_clients().values()))
            start = np.array(demo.gizmo.position, float)
            assert math.dist(start, world.endpoint_pose("right")[0]) < 1e-6  # the gizmo sits on the gripper
            # in the table's axes (not the gripper's diagonal frame), arrows only: no ring to turn it by accident
            assert np.allclose(demo.gizmo.wxyz, (1.0, 0.0, 0.0, 0.0)) and demo.gizmo.disable_rotations
            assert demo.gizmo.disable_sliders and demo.teach.drop.visible
            aim_camera(client, start)
            page.wait_for_timeout(1500)  # the camera message and a few frames
            # one drag along the gizmo's x arrow (3 cm, away from the robot) ...
            drag_gizmo_axis(page, GIZMO, 0, 0.03, scale=0.18)
            wait_for(lambda: "end" in phases, what="the end of the drag on the server")
            assert phases[0] == "start" and "update" in phases, phases
            wait_for(lambda: _idle(app), what="the IK job")
            moved = np.array(demo.gizmo.position, float) - start
            x_axis = _axis(demo.gizmo.wxyz, 0)
            assert abs(float(moved @ x_axis) - 0.03) < 0.01, moved  # along the arrow, about as far as dragged
            assert np.linalg.norm(moved - (moved @ x_axis) * x_axis) < 0.003, moved  # and only along it
            # ... then a move in world coordinates (down 4 cm, +y 5 cm) made of one drag per axis
            before = np.array(demo.gizmo.position, float)
            drag_gizmo_world(page, GIZMO, demo.gizmo.wxyz, (0.0, 0.05, -0.04), scale=0.18)
            wait_for(lambda: phases.count("end") >= 3, what="the drags to end")
            wait_for(lambda: _idle(app), what="the IK jobs")
            after = np.array(demo.gizmo.position, float)
            assert np.allclose(after - before, (0.0, 0.05, -0.04), atol=0.012), after - before
            # the release ran the teleop job: the (fake) arm is where the gizmo is
            done = [j for j in app.jobs.history if j.title == "Moving the arm"]
            assert len(done) >= 3 and all(j.state == "done" for j in done), [(j.state, j.error) for j in done]
            assert math.dist(world.endpoint_pose("right")[0], after) < 1e-3
            assert ctl.message("demo").startswith("Recording")  # no error replaced the demo hint
            assert world.endpoint_pose("right")[1] == demo.teach.grip_q  # moving never turned the gripper
            assert "cm off its centre" in demo.where.content  # the live distance to the nearest landmark
            # a click in the 3D view picks the target (armed for one click: it would block the arrows)
            page.get_by_role("button", name="Pick it in the 3D view", exact=True).click()
            wait_for(lambda: "Click an object" in demo.where.content, what="the pick to be armed")
            base1 = world.detect().landmarks["base1"].position
            local = np.asarray(base1) - np.array(demo.gizmo.position, float)
            ((px, py),) = project(page, GIZMO, [local])
            page.mouse.click(px, py)
            wait_for(lambda: demo.target.value == "base1 (BASE)", what="base1 to become the target")
            assert ctl.actions_ed.assist.target == "base1"
        finally:
            browser.close()


def _axis(wxyz, i: int) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Column ``i`` of the rotation of quaternion ``wxyz`` (the gizmo's i-th arrow in the world)."""
    w, x, y, z = (float(c) for c in wxyz)
    r = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    return r[:, i]
