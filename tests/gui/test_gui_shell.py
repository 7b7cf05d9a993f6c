"""The GUI shell: scene (robot, table, positions), status, STOP, jobs — headless and in a browser."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from browser import chrome_path, open_page, scene_nodes

from iropro_gui.app import GuiApp, GuiConfig
from iropro_gui.jobs import JobRunner


@pytest.fixture(scope="module")
def app():  # type: ignore[no-untyped-def]
    a = GuiApp(GuiConfig(port=0))
    yield a
    a.close()


def test_jobs_run_in_order_report_and_cancel() -> None:
    runner = JobRunner()
    seen: list[tuple[str, str]] = []
    runner.on_change(lambda j: seen.append((j.title, j.state)))
    first = runner.submit("one", lambda job: (job.report(0.5, "halfway"), 1)[1])
    slow_started = []

    def slow(job):  # type: ignore[no-untyped-def]
        slow_started.append(1)
        for _ in range(200):
            job.check()
            time.sleep(0.01)

    second = runner.submit("two", slow)
    assert first.wait(2) and first.state == "done" and first.result == 1
    while not slow_started:
        time.sleep(0.01)
    runner.cancel_all()
    assert second.wait(2) and second.state == "cancelled" and "stopped by the user" in second.error
    failing = runner.submit("three", lambda job: 1 / 0)
    assert failing.wait(2) and failing.state == "failed" and "division" in failing.error
    assert ("one", "running") in seen and ("two", "cancelled") in seen
    runner.shutdown()


def test_scene_follows_joint_states_at_most_30hz(app) -> None:  # type: ignore[no-untyped-def]
    before = app.scene.renders
    t0 = time.monotonic()
    while time.monotonic() - t0 < 1.0:  # 100 Hz producer, like /robot/joint_states
        app.scene.set_joints(["left_s0"], [0.2 * (time.monotonic() - t0)])
        time.sleep(0.01)
    pushed = app.scene.renders - before
    assert 10 <= pushed <= 32, pushed
    assert app.scene.shown_objects() == ["posA", "posB", "posC", "posM"]


def test_stop_cancels_and_calls_handlers(app) -> None:  # type: ignore[no-untyped-def]
    called = []
    app.stop_handlers.append(lambda: called.append(1))
    job = app.jobs.submit("long", lambda job: [job.check() or time.sleep(0.01) for _ in range(500)])
    time.sleep(0.05)
    app.stop()
    assert job.wait(3) and job.state == "cancelled" and called == [1]
    app.stop_handlers.pop()


@pytest.mark.browser
def test_page_shows_robot_table_positions_and_stop(app, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    pw = pytest.importorskip("playwright.sync_api")
    if chrome_path() is None:
        pytest.skip("chromium-headless-shell not installed (make setup)")
    with pw.sync_playwright() as p:
        browser, page = open_page(p, f"http://127.0.0.1:{app.port}")
        try:
            page.get_by_role("button", name="STOP").wait_for(timeout=20_000)
            page.wait_for_function(
                "() => Object.keys((window.__viserMutable||{}).nodeRefFromName||{})"
                ".some(n => n.endsWith('/left_gripper'))",
                timeout=30_000,
            )
            nodes = scene_nodes(page)
            assert "/world/table" in nodes
            assert {f"/world/objects/{p}" for p in ("posA", "posB", "posC", "posM")} <= set(nodes)
            assert page.get_by_text("Robot:").is_visible()
        finally:
            page.screenshot(path=str(tmp_path / "gui.png"))
            browser.close()


def test_a_non_loopback_host_prints_a_warning(capsys) -> None:  # type: ignore[no-untyped-def]
    """``--host 0.0.0.0`` makes the robot movable from the network: say so at start-up."""
    quiet = GuiApp(GuiConfig(host="127.0.0.1", port=0), with_robot_model=False)
    quiet.close()
    assert "WARNING" not in capsys.readouterr().err
    loud = GuiApp(GuiConfig(host="0.0.0.0", port=0), with_robot_model=False)
    try:
        err = capsys.readouterr().err
        assert "WARNING: the GUI is reachable from other machines on 0.0.0.0" in err, err
        assert "--host 127.0.0.1" in err
    finally:
        loud.close()


def test_robot_meshes_light_is_the_collision_model_and_a_bad_choice_names_the_options() -> None:
    """The light model (default) is Baxter's collision meshes: ~20x fewer triangles than the visual
    meshes, which a browser without a GPU draws at well under 1 frame/s (benchmarks/bench_gui.py)."""
    import pytest as _pytest

    from iropro_gui.app import robot_urdf

    app = GuiApp(GuiConfig(port=0))
    try:
        assert app.cfg.robot_meshes == "light"
        urdf = app.scene.urdf
        assert urdf is not None
        assert urdf._collision_root_frame is not None and urdf._visual_root_frame is None  # viser's ViserUrdf
        with _pytest.raises(ValueError, match="light .*full"):
            from iropro_gui.scene_view import SceneView

            SceneView(app.server, robot_urdf(app.cfg), robot_meshes="fancy")
    finally:
        app.close()
