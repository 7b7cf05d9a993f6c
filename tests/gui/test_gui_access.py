"""Safe sharing: the access token off loopback, no Share button, one driver at a time, pinned STOP.

Fast tests check the token rule and the driver seat's decisions without a browser; one browser
test (two browsers on one GUI bound to 0.0.0.0) checks what a person sees: "Access denied"
without the token, no Share icon, STOP where it was after a long status, a watcher's click
refused with a message, and the hand-over.
"""

from __future__ import annotations

import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest
from browser import CHROME_ARGS, chrome_path, field, wait_for

from iropro_gui.access import AccessGate, DriverSeat, is_loopback, seat_html
from iropro_gui.app import GuiApp, GuiConfig, attach_panels, default_library

VIEW = (1024, 680)  # px: small, software WebGL draws every frame of it


def _msg(kind: str, uuid: str = "") -> object:
    """A stand-in for a viser message: the seat looks at its class name and uuid only."""
    return type(kind, (), {"uuid": uuid})()


def test_loopback_needs_no_token_and_other_hosts_get_a_random_one() -> None:
    assert all(is_loopback(h) for h in ("127.0.0.1", "127.0.1.1", "::1", "localhost"))
    assert not any(is_loopback(h) for h in ("0.0.0.0", "192.168.1.20", "::", "robot.lab"))
    local = GuiApp(GuiConfig(port=0), with_robot_model=False)
    shared = GuiApp(GuiConfig(host="0.0.0.0", port=0), with_robot_model=False)
    given = GuiApp(GuiConfig(host="0.0.0.0", port=0, token="lab-42"), with_robot_model=False)
    try:
        assert local.token is None and local.url == f"http://127.0.0.1:{local.port}"
        assert shared.token and len(shared.token) >= 20 and shared.url.endswith(f":{shared.port}/?token={shared.token}")
        assert given.token == "lab-42" and given.url.endswith("/?token=lab-42")
    finally:
        for a in (local, shared, given):
            a.close()


def test_the_gate_answers_403_without_the_token_and_sets_a_cookie_with_it() -> None:
    app = GuiApp(GuiConfig(host="0.0.0.0", port=0, token="s3cret"), with_robot_model=False)
    base = f"http://127.0.0.1:{app.port}"
    try:
        for url in (f"{base}/", f"{base}/?token=wrong", f"{base}/index.html"):
            with pytest.raises(urllib.error.HTTPError) as e:
                urllib.request.urlopen(url, timeout=10)
            assert e.value.code == 403 and b"Access denied" in e.value.read(), url
        ok = urllib.request.urlopen(f"{base}/?token=s3cret", timeout=10)
        assert ok.status == 200 and f"iropro_token_{app.port}=s3cret" in ok.headers["Set-Cookie"]
        again = urllib.request.Request(f"{base}/", headers={"Cookie": f"iropro_token_{app.port}=s3cret"})
        assert urllib.request.urlopen(again, timeout=10).status == 200  # the page's later requests
    finally:
        app.close()


def test_a_token_with_separators_is_refused_with_the_fix() -> None:
    with pytest.raises(ValueError, match="letters, digits"):
        AccessGate("a b;c", 8080)
    gate = AccessGate("tok", 8080)
    assert gate.allows("/?token=tok") and gate.allows("/x.js", "a=1; iropro_token_8080=tok")
    assert not gate.allows("/?token=tok2") and not gate.allows("/", "iropro_token_8081=tok")


def test_one_client_drives_others_watch_and_take_control() -> None:
    seat = DriverSeat()
    server_uuids = {"stop", "create"}
    seat.join(1)
    seat.join(2)
    click = _msg("GuiUpdateMessage", "create")
    assert seat.drives(1) and seat.allows(1, click, ["stop"], server_uuids)
    assert not seat.allows(2, click, ["stop"], server_uuids)  # the watcher's click is dropped
    assert not seat.allows(2, _msg("TransformControlsUpdateMessage"), ["stop"], server_uuids)  # and its drags
    assert not seat.allows(2, _msg("ScenePointerMessage"), ["stop"], server_uuids)
    assert seat.allows(2, _msg("GuiUpdateMessage", "stop"), ["stop"], server_uuids)  # STOP works for all
    assert seat.allows(2, _msg("GuiUpdateMessage", "its-own-take-control"), ["stop"], server_uuids)
    assert seat.allows(2, _msg("ViewerCameraMessage"), ["stop"], server_uuids)  # its own camera
    assert "You are watching" in seat_html(seat, 2) and "You drive" in seat_html(seat, 1)
    assert seat.take(2) == 1 and seat.drives(2) and not seat.drives(1)
    assert seat.allows(2, click, ["stop"], server_uuids) and not seat.allows(1, click, ["stop"], server_uuids)
    seat.join(3)
    seat.leave(2)  # the driver left, two remain: nobody drives until one takes control
    assert seat.driver is None and "nobody drives" in seat_html(seat, 1)
    seat.leave(3)  # one remains (a reloaded page is a new client): it drives
    assert seat.drives(1)


def test_the_library_follows_ros_home(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setenv("ROS_HOME", "/data/ros")
    assert default_library() == Path("/data/ros/iropro/library.db")
    monkeypatch.delenv("ROS_HOME")
    assert default_library() == Path.home() / ".ros" / "iropro" / "library.db"


def test_the_demo_passes_the_library_under_ros_home(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from iropro_testbed.demo import library_arg

    monkeypatch.setenv("ROS_HOME", "/data/ros")
    assert library_arg() == "library:=/data/ros/iropro/library.db"
    monkeypatch.delenv("ROS_HOME")
    assert library_arg() == f"library:={Path.home() / '.ros' / 'iropro' / 'library.db'}"


@pytest.mark.browser
def test_token_share_button_pinned_stop_and_hand_over_in_browser(ctl, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    pw = pytest.importorskip("playwright.sync_api")
    if chrome_path() is None:
        pytest.skip("chromium-headless-shell not installed (make setup)")
    app = GuiApp(GuiConfig(host="0.0.0.0", port=0), with_robot_model=False)
    attach_panels(app, ctl)
    base = f"http://127.0.0.1:{app.port}"
    with pw.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chrome_path(), args=CHROME_ARGS)
        pages = []
        try:
            # ---------------------------------------------- no token: refused, nothing of the robot
            stranger = browser.new_page()
            resp = stranger.goto(base)
            assert resp is not None and resp.status == 403
            stranger.get_by_text("Access denied").wait_for(timeout=30_000)
            assert "STOP" not in stranger.content()
            # ---------------------------------------------- with the token: the GUI, no Share icon
            first = _open(browser.new_context(), f"{base}/?token={app.token}")
            pages.append(first)
            stop = first.get_by_role("button", name="STOP", exact=True)
            stop.wait_for(timeout=20_000)
            first.get_by_text("You drive the robot").wait_for(timeout=30_000)
            first.locator("svg.tabler-icon-adjustments").first.wait_for(timeout=30_000)  # the header is drawn
            assert first.locator("svg.tabler-icon-share").count() == 0
            # ---------------------------------------------- STOP stays put: long status, scrolled tabs
            y0 = stop.bounding_box(timeout=90_000)["y"]  # type: ignore[index]
            app.set_robot_status("connected, enabled " + "and a very long explanation " * 40)
            first.get_by_text("a very long explanation").first.wait_for(timeout=30_000)
            first.mouse.move(VIEW[0] - 150, VIEW[1] - 100)  # over the docked tabs
            first.mouse.wheel(0, 2000)
            time.sleep(0.5)
            box = stop.bounding_box(timeout=90_000)
            assert abs(box["y"] - y0) < 2 and 0 <= box["y"] < VIEW[1], (y0, box)
            # ---------------------------------------------- a second browser watches ...
            second = _open(browser.new_context(), f"{base}/?token={app.token}")
            pages.append(second)
            second.get_by_text("You are watching").wait_for(timeout=30_000)
            field(second, "New user name").fill("bob")
            field(second, "New user name").press("Enter")
            second.get_by_role("button", name="+ Create", exact=True).click()
            second.get_by_text("Press Take control").first.wait_for(timeout=30_000)
            wait_for(lambda: field(second, "New user name").input_value() == "", what="the refused edit put back")
            second.get_by_role("tab", name="Problems").first.click()  # a watcher still looks around
            second.get_by_role("button", name="+ new problem", exact=True).wait_for(timeout=30_000)
            second.get_by_role("tab", name="Home").first.click()
            assert ctl.domains() == [] and app.seat.drives(min(app.server.get_clients()))
            # ---------------------------------------------- ... until it takes control
            second.get_by_role("button", name="Take control", exact=True).click()
            second.get_by_text("You drive the robot").wait_for(timeout=30_000)
            first.get_by_text("Another browser took control").wait_for(timeout=30_000)
            field(second, "New user name").fill("bob")
            field(second, "New user name").press("Enter")
            second.get_by_role("button", name="+ Create", exact=True).click()
            wait_for(lambda: ctl.domains() == ["bob"], what="the new driver's click")
            stops: list[int] = []
            app.stop_handlers.append(lambda: stops.append(1))
            stop.click()  # the first browser watches now: its STOP still works
            wait_for(lambda: stops == [1], what="the watcher's STOP")
        except Exception:
            for i, pg in enumerate(pages):  # best effort: a slow page must not hide the real failure
                try:
                    pg.screenshot(path=str(tmp_path / f"failure{i}.png"), timeout=10_000)
                except Exception as shot:
                    print(f"no screenshot of browser {i}: {shot}")
            print(f"\nscreenshots: {tmp_path}")
            raise
        finally:
            browser.close()
            app.close()


def _open(context, url: str):  # type: ignore[no-untyped-def]
    """A new browser (its own cookies) on ``url``, once viser has connected."""
    page = context.new_page()
    page.set_viewport_size({"width": VIEW[0], "height": VIEW[1]})
    page.goto(url)
    page.wait_for_function("!document.body.innerText.includes('Connecting...')", timeout=60_000)
    return page


def test_gui_launch_puts_the_library_under_ros_home(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    roslaunch = pytest.importorskip("roslaunch.xmlloader")
    from roslaunch.config import ROSLaunchConfig

    launch = Path(__file__).resolve().parents[2] / "launch" / "gui.launch"
    monkeypatch.setenv("ROS_HOME", "/data/ros")
    cfg = ROSLaunchConfig()
    roslaunch.XmlLoader().load(str(launch), cfg, verbose=False)
    assert cfg.params["/iropro_gui/library"].value == "/data/ros/iropro/library.db"
    assert cfg.params["/iropro_gui/token"].value == ""  # none given: random off loopback


def test_stop_and_view_only_buttons_are_open_to_watchers() -> None:
    app = GuiApp(GuiConfig(port=0), with_robot_model=False)
    try:
        view = app.server.gui.add_button("Top view")
        other = app.server.gui.add_button("Detect")
        app.open_to_watchers(view)
        opened = app._open_uuids()
        assert app.stop_button._impl.uuid in opened and view._impl.uuid in opened
        assert other._impl.uuid not in opened
    finally:
        app.close()


def test_a_watchers_refused_gizmo_drag_goes_back_onto_the_gripper(gui, ctl, world, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """A watcher's browser moves its gizmo while it drags, and the server drops the drag: the
    server must send that browser the gizmo's pose (on the gripper) so that it snaps back, and
    nothing moves; the driver's same drag does reach viser (the control)."""
    import asyncio

    import numpy as np
    from viser import _messages

    app, panels = gui
    demo = panels["actions"].demo
    assert ctl.create_domain("watch") and ctl.actions_ed.start_demo("move", "right"), ctl.message("demo")
    demo.place_gizmo()
    grip = world.endpoint_pose("right")[0]
    assert np.allclose(demo.gizmo.position, grip)
    sent: dict[int, list] = {1: [], 2: []}

    class Client:  # what resync and the refusal use of a viser ClientHandle
        def __init__(self, cid: int) -> None:
            self.client_id = cid
            self._websock_connection = type("C", (), {"queue_message": lambda _, m: sent[cid].append(m)})()

        def add_notification(self, **kw: object) -> None:
            sent[self.client_id].append(("notification", kw["title"]))

    clients = {1: Client(1), 2: Client(2)}
    monkeypatch.setattr(app.server, "get_clients", lambda: clients)
    app.seat.join(1)
    app.seat.join(2)  # 1 drives, 2 watches
    guarded = app.server._websock_server._handle_incoming_message
    away = tuple(float(c) for c in np.add(grip, (0.05, 0.02, -0.03)))
    drag = [
        _messages.TransformControlsDragStartMessage("/world/teleop"),
        _messages.TransformControlsUpdateMessage("/world/teleop", (0.92, 0.0, 0.0, 0.38), away),
        _messages.TransformControlsDragEndMessage("/world/teleop"),
    ]
    jobs = len(app.jobs.history)
    for m in drag:
        asyncio.run(guarded(2, m))
    assert np.allclose(demo.gizmo.position, grip) and np.allclose(demo.gizmo.wxyz, (1.0, 0.0, 0.0, 0.0))
    assert ("notification", "You are watching") in sent[2]
    poses = [m for m in sent[2] if isinstance(m, (_messages.SetPositionMessage, _messages.SetOrientationMessage))]
    assert len(poses) == 2 * len(drag) and {m.name for m in poses} == {"/world/teleop"}
    last_p = next(m for m in reversed(poses) if isinstance(m, _messages.SetPositionMessage))
    last_q = next(m for m in reversed(poses) if isinstance(m, _messages.SetOrientationMessage))
    assert np.allclose(last_p.position, grip) and np.allclose(last_q.wxyz, (1.0, 0.0, 0.0, 0.0))
    assert last_p.owner == "" and sent[1] == []  # the shared scene's gizmo, to the watcher only
    assert len(app.jobs.history) == jobs and not app.jobs.busy()  # no "Moving the arm" for a watcher
    asyncio.run(guarded(1, drag[1]))  # the driver's drag reaches viser: the gizmo follows it
    assert np.allclose(demo.gizmo.position, away)
