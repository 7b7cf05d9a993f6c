"""The 3-D scene (issue 16 items 1, 3, 4) over the fake robot world: typed shapes from the first
look at the table, a held object drawn in the gripper, the goal set by arranging the scene and
the plan preview on ghosts; headless, then once in headless Chromium with real clicks and a
real mouse drag of a proxy. Screenshots go to tmp_path, and to docs/gui/ with IROPRO_UPDATE_DOCS=1."""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
from browser import aim_camera, chrome_path, drag_gizmo_axis, open_page, scene_nodes, wait_camera, wait_for
from teachkit_fakes import FakeRobotWorld
from test_controller import teach_move

from iropro_baxter.core.geometry import top_down
from iropro_baxter.core.planning_scene import from_perceived, grasp_transform
from iropro_baxter.core.world import Atom
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS

DOCS = Path(__file__).resolve().parents[2] / "docs" / "gui"
#: ms a page step may take (software WebGL draws a frame in ~0.1 s; a loaded machine far slower).
PAGE_MS = 90_000


def click(page, name: str) -> None:  # type: ignore[no-untyped-def]
    """Click the visible button ``name`` without waiting for navigations (viser never navigates;
    under load that wait alone can take the whole timeout)."""
    page.get_by_role("button", name=name, exact=True).locator("visible=true").first.click(
        timeout=PAGE_MS, no_wait_after=True
    )


def _tab(page, name: str) -> None:  # type: ignore[no-untyped-def]
    """Open the visible tab ``name`` (as :func:`click`: a long timeout, no navigation wait)."""
    page.get_by_role("tab", name=name).locator("visible=true").first.click(timeout=PAGE_MS, no_wait_after=True)


@pytest.fixture
def world() -> FakeRobotWorld:
    """The GUI study's scene (base1 on posA, roof1 on posC) and a CUBE on posM."""
    return FakeRobotWorld(
        {
            "base1": ("base", DEFAULT_POSITIONS["posA"]),
            "roof1": ("roof", DEFAULT_POSITIONS["posC"]),
            "cube1": ("cube", DEFAULT_POSITIONS["posM"]),
        }
    )


def _drawn(app) -> dict:  # type: ignore[no-untyped-def]
    return {o.name: o for o in app.scene.objects}


def _at(app, name: str, pos: str) -> bool:  # type: ignore[no-untyped-def]
    """Whether ``name`` is drawn on position ``pos`` (within 1 mm)."""
    o = _drawn(app).get(name)
    return o is not None and bool(np.allclose(o.center[:2], DEFAULT_POSITIONS[pos], atol=1e-3))


def _settle(app, what: str, pred) -> None:  # type: ignore[no-untyped-def]
    wait_for(pred, timeout=10.0, what=what)


def test_look_at_the_table_draws_typed_shapes_and_labels_before_any_demonstration(gui, ctl) -> None:  # type: ignore[no-untyped-def]
    app, panels = gui
    sp = panels["scene"]
    assert ctl.teacher.demo is None
    sp._look()
    _settle(app, "the detection drawn", lambda: "roof1" in _drawn(app))
    d = _drawn(app)
    assert (d["roof1"].shape, d["base1"].shape, d["posA"].shape) == ("roof", "box", "mark")
    assert d["cube1"].dims == (0.066, 0.066, 0.05)
    assert set(app.scene.placements) == set(d) and app.scene.placements["roof1"].text == "roof1 (ROOF)"
    assert "Seen: 3 objects" in sp.view_msg.content


def test_a_held_object_is_drawn_in_the_gripper(gui, ctl, world) -> None:  # type: ignore[no-untyped-def]
    app, panels = gui
    p = ctl.detect()
    sc = from_perceived(p)
    ee = world.endpoint_pose("right")
    lm = p.landmarks["cube1"]
    sc = sc.attach("cube1", "right", grasp_transform(ee, (lm.position, lm.orientation)))

    class Port:  # the motion port's scene as the motion layer tracks it
        def scene(self, landmarks=None):  # type: ignore[no-untyped-def]
            return sc

    ctl.teacher.executor.motion = Port()
    world.pose["right"] = ((0.7, 0.2, 0.0), top_down())
    assert panels["scene"].live_once()
    _settle(app, "the held cube drawn", lambda: getattr(_drawn(app).get("cube1"), "held_by", None) == "right")
    c = _drawn(app)["cube1"].center
    assert np.allclose(c, (0.7, 0.2, 0.0) + (np.asarray(lm.position) - ee[0]), atol=1e-6)
    assert app.scene.placements["cube1"].text == "cube1 (CUBE) held"


def test_goal_from_the_scene_then_preview_on_ghosts(gui, ctl) -> None:  # type: ignore[no-untyped-def]
    app, panels = gui
    sp = panels["scene"]
    ctl.create_domain("house")
    teach_move(ctl, "posA", "posB")  # base1 now on posB
    pe = ctl.problems_ed
    pe.new()
    assert not sp.arranger.start() and "detect" in sp.arranger.text.content.lower()
    assert pe.detect()
    _settle(app, "base1 drawn on posB", lambda: _at(app, "base1", "posB"))
    assert pe.add_fact("base1", False, "stackable", "posA")  # perception adds these; the fake world does not
    assert sp.arranger.start()
    # the browser clamps a drag's offset from where its control was made: limits relative to it
    (lx, ly, _) = sp.arranger._controls["base1"].translation_limits
    assert lx[0] < -0.3 and lx[1] > 0.3 and ly[0] < -0.7 and ly[1] > 0.7, (lx, ly)
    assert (
        sp.arranger.dropped("base1", (5.0, -0.33))
        == "base1 is on the table, on no position: the goal says nothing about it"
    )
    assert tuple(sp.arranger._controls["base1"].position)[0] < 1.11  # kept on the table
    assert sp.arranger.dropped("base1", (0.70, 0.21)) == "base1 (BASE) cannot be stacked on roof1 (ROOF): put back"
    assert sp.arranger.dropped("base1", (0.66, -0.30)) == "base1 is on posA"
    assert "base1 is on posA" in sp.arranger.facts.content
    assert sp.arranger.use_as_goal() and not sp.arranger.active
    assert [g.english() for g in pe.goals()] == ["base1 is on posA"]
    assert pe.solve("ff"), ctl.message("plan")
    assert sp.preview.start(), sp.preview.text.content
    assert "no robot motion: this robot has no motion planner" in sp.preview.text.content
    ghost = sp.preview._handles["base1"]
    assert tuple(ghost.position)[:2] == pytest.approx(DEFAULT_POSITIONS["posB"])
    sp.preview._animate(all_steps=False)
    wait_for(lambda: sp.preview.index == 1, timeout=10, what="the preview's step")
    assert tuple(ghost.position)[:2] == pytest.approx(DEFAULT_POSITIONS["posA"])
    assert "Step 1 of 1: action1(base1, posB, posA)" in sp.preview.text.content
    assert _at(app, "base1", "posB")  # the real one did not move
    sp.preview.close()
    assert not sp.preview.active and sp.preview._handles == {}


@pytest.mark.browser
# In `make test-all`, not `make test`, for its time: it passes, but every mouse move waits for a
# software-GL frame (212-230 s at load 6-11 on the 2-core machine).
@pytest.mark.slow
def test_scene_views_arrange_and_preview_in_the_browser(gui, ctl, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """Typed shapes before any demonstration, a standard view, a real drag of a proxy onto posA
    that becomes the goal, and the plan preview's Step, as a user clicks them.

    The drag never passed while the proxies had absolute table limits: drei's PivotControls
    clamps the drag's offset from where the control was made, so the first x drag jumped by at
    least the table's near edge (0.4 m) off the table."""
    pw = pytest.importorskip("playwright.sync_api")
    if chrome_path() is None:
        pytest.skip("chromium-headless-shell not installed (make setup)")
    app, panels = gui
    sp = panels["scene"]
    shots: list[Path] = []

    docs = os.environ.get("IROPRO_UPDATE_DOCS") == "1"

    def shot(name: str) -> None:
        if not docs:  # a 1400x900 screenshot of software GL takes seconds; on failure "last.png" is kept
            return
        page.wait_for_timeout(600)
        shots.append(tmp_path / f"{len(shots) + 1}-{name}.png")
        page.screenshot(path=str(shots[-1]), timeout=PAGE_MS)

    t0 = time.monotonic()
    with pw.sync_playwright() as p:
        browser, page = open_page(p, f"http://127.0.0.1:{app.port}", viewport=(1400, 900))
        try:
            click(page, "Look at the table")
            page.wait_for_function(
                "() => '/world/objects/roof1' in ((window.__viserMutable || {}).nodeRefFromName || {})",
                timeout=PAGE_MS,
            )
            assert ctl.teacher.demo is None  # no demonstration: the table shows what is there
            assert {"/world/objects/base1", "/world/objects/cube1", "/world/objects/posA"} <= set(scene_nodes(page))
            shot("default-view")
            client = next(iter(app.server.get_clients().values()))
            click(page, "Top")
            wait_for(lambda: client.camera.position[2] > 0.9, timeout=PAGE_MS / 1000, what="the top view")
            shot("top-view")
            click(page, "Front")
            # ------------------------------------------------ goal from the scene: a real drag
            ctl.create_domain("house")
            teach_move(ctl, "posA", "posB")  # taught headless (the teaching tests click it)
            pe = ctl.problems_ed
            pe.new()
            assert pe.detect()
            _settle(app, "base1 on posB", lambda: _at(app, "base1", "posB"))
            _tab(page, "Goal from the scene")
            click(page, "Arrange the goal")
            wait_for(lambda: sp.arranger.active, what="the proxies")
            node = "/world/arrange/base1"
            page.wait_for_function(f"() => '{node}' in window.__viserMutable.nodeRefFromName", timeout=PAGE_MS)
            start = np.array(sp.arranger._controls["base1"].position, float)
            aim_camera(client, start, offset=(0.35, 0.0, 0.45))
            wait_camera(page, node, float(np.hypot(0.35, 0.45)), timeout=PAGE_MS / 1000)
            target = np.array([*DEFAULT_POSITIONS["posA"], start[2]])  # posM has cube1 on it
            phases: list[str] = []
            sp.arranger._controls["base1"].on_update(lambda e: phases.append(e.phase))
            # across the table first (no position within reach there), then towards the robot onto posA
            drag_gizmo_axis(page, node, 1, float(target[1] - start[1]), scale=0.1, steps=3)
            wait_for(lambda: "end" in phases, timeout=PAGE_MS / 1000, what="the first drag's release")
            assert "on no position" in sp.arranger.text.content, sp.arranger.text.content
            assert float(sp.arranger._controls["base1"].position[0]) == pytest.approx(start[0], abs=0.01)
            drag_gizmo_axis(page, node, 0, float(target[0] - start[0]), scale=0.1, steps=3)
            wait_for(lambda: phases.count("end") == 2, timeout=PAGE_MS / 1000, what="the second drag's release")
            wait_for(lambda: "base1 is on posA" in sp.arranger.facts.content, what="the drop on posA")
            assert tuple(sp.arranger._controls["base1"].position)[:2] == pytest.approx(DEFAULT_POSITIONS["posA"])
            shot("arranged")
            click(page, "Use as goal")
            wait_for(lambda: [g.english() for g in pe.goals()] == ["base1 is on posA"], what="the goal")
            # ------------------------------------------------ the plan preview
            assert pe.solve("ff"), ctl.message("plan")
            client.camera.position, client.camera.look_at = (1.95, 0.0, 0.4), (0.7, 0.0, -0.24)
            _tab(page, "Plan preview")
            click(page, "Preview the plan")
            wait_for(lambda: sp.preview.active, what="the preview")
            page.wait_for_function("() => '/world/ghost/objects/base1' in window.__viserMutable.nodeRefFromName")
            shot("preview-before")
            click(page, "Step")
            wait_for(lambda: sp.preview.index == 1, timeout=30, what="the preview's step")
            page.get_by_text("Step 1 of 1").first.wait_for(timeout=PAGE_MS)
            ghost = page.evaluate(  # in /world's frame: three.js's own world is y-up under viser's root
                "() => { const n = window.__viserMutable.nodeRefFromName, get = (k) => n[k].isObject3D ? n[k] : n[k].current;"
                " const o = get('/world/ghost/objects/base1'), w = get('/world'); o.updateWorldMatrix(true, false);"
                " const v = w.worldToLocal(o.getWorldPosition(o.position.clone())); return [v.x, v.y]; }"
            )
            assert np.allclose(ghost, DEFAULT_POSITIONS["posA"], atol=0.005), ghost
            shot("preview-after-step")
            click(page, "Close preview")
            wait_for(lambda: not sp.preview.active, what="the preview to close")
            assert Atom("on", ("base1", "posB")) in ctl.detect().state.atoms  # the preview moved nothing
        finally:
            try:  # what the page showed last (a failure's own error must not be hidden by this)
                page.screenshot(path=str(tmp_path / "last.png"), timeout=10_000)
            except Exception:
                pass
            browser.close()
    print(f"scene browser test: {time.monotonic() - t0:.1f} s")  # ~30 s on a quiet 2-core machine
    if docs:
        DOCS.mkdir(parents=True, exist_ok=True)
        for s in shots:
            shutil.copy(s, DOCS / f"scene-{s.name}")


def test_the_teaching_arms_gripper_frame_is_drawn_where_the_motion_layer_puts_the_gripper() -> None:
    """The frame comes from the drawn robot's joints (yourdfpy); it must agree with the motion
    layer's forward kinematics (pybullet) on the same joints, and hide when teaching ends."""
    import viser

    from iropro_baxter.core import baxter as rm
    from iropro_baxter.motion.planner import planner_for
    from iropro_gui.app import GuiConfig, robot_urdf
    from iropro_gui.scene_view import SceneView

    server = viser.ViserServer(port=0, verbose=False)
    try:
        view = SceneView(server, robot_urdf(GuiConfig()))
        q = [0.3, -0.4, 0.1, 1.2, -0.2, 0.9, 0.4]
        view.set_joints(rm.arm_joint_names("right"), q)
        view.show_gripper_frame("right")
        assert view.render() and view.gripper_frame.visible
        want = planner_for(rm.RobotConfig()).fk("right", q)
        assert np.allclose(view.gripper_frame.position, want[0], atol=2e-3), (view.gripper_frame.position, want[0])
        w, x, y, z = view.gripper_frame.wxyz
        assert abs(abs(np.dot((x, y, z, w), want[1])) - 1.0) < 1e-3
        view.show_gripper_frame(None)
        view.render()
        assert not view.gripper_frame.visible
    finally:
        server.stop()


def test_the_drop_label_goes_up_its_line_off_the_other_labels(gui) -> None:  # type: ignore[no-untyped-def]
    """Placing on posM, the drop label at posM's surface covered posB's label (the walkthrough's
    screenshot): it must sit where its box overlaps no laid-out label in the layout's view."""
    from iropro_baxter.core.label_layout import DEFAULT_VIEW, label_size, overlaps

    app, _ = gui
    _settle(app, "the position marks' labels", lambda: {"posB", "posM"} <= set(app.scene.label_places()))
    text = "4.5 cm down to posM"
    w, h = label_size(text)

    def box(p):  # type: ignore[no-untyped-def]
        u, v, _ = DEFAULT_VIEW.project(p)
        return (u - w / 2, v - h, u + w / 2, v)

    boxes = [pl.box for pl in app.scene.label_places().values()]
    pb = app.scene.label_places()["posB"].position  # a drop line ending just above posB's label's foot
    bottom = (pb[0], pb[1], pb[2] + 0.01)
    top = (bottom[0], bottom[1], bottom[2] + 0.15)
    assert any(overlaps(box(bottom), b) for b in boxes)  # where it used to hang: over posB's label
    spot = app.scene.label_spot(bottom, top, text)
    assert spot is not None and spot[2] > bottom[2] and spot[:2] == pytest.approx(bottom[:2])
    assert not any(overlaps(box(spot), b) for b in boxes)
    assert app.scene.label_spot(bottom, bottom, text) is None  # no room on a line of no length: no label


def test_holding_something_the_drop_line_starts_at_its_bottom_and_says_its_height() -> None:
    """A claw holds a CUBE 2 cm below its top: the line and its label measure the CUBE's bottom
    (what the tab says: "its bottom is 0.4 cm above posB"), not the gripper's 3.4 cm."""
    import viser

    from iropro_gui.gizmo import TeachGizmo

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        g = TeachGizmo(server.scene, lambda pose: None, lambda p: None)
        g.surface = lambda p: (0.10, "posB")
        p = (0.76, -0.01, 0.134)  # the endpoint 3.4 cm above posB's top
        assert g.show_drop(p) == "3.4 cm down to posB"
        assert g.drop.points[0, :, 2] == pytest.approx([0.134, 0.10])
        assert g.show_drop((0.76, -0.01, 0.079)) == "2.1 cm below the top of posB"  # a claw round a CUBE's top
        g.held_bottom = lambda q: ("obj2", q[2] - 0.03)  # the CUBE's bottom 3 cm below the endpoint
        assert g.show_drop(p) == "obj2 0.4 cm above posB"
        assert g.drop.points[0, :, 2] == pytest.approx([0.104, 0.10])
        assert g.show_drop((0.76, -0.01, 0.128)) == "obj2 0.2 cm below the top of posB"
    finally:
        server.stop()
