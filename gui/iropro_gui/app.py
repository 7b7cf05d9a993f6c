"""The iropro-baxter Viser app as a ROS node: ``rosrun iropro_baxter gui [_host:=...] [_port:=...]``.

Threads: rospy subscriber threads only store the newest message; one render thread pushes the
scene at ≤ 30 Hz; GUI callbacks enqueue work on the :class:`JobRunner` and return. The server
binds 127.0.0.1 unless told otherwise; on any other address the page needs an access token
(:mod:`iropro_gui.access`) and the URL with it is printed at start. One browser drives, the
others watch (the seat line and "Take control" under STOP).

Layout: the tabs are docked to the right edge; STOP, the progress bar, the seat line and the
status line sit in their own small window at the top right of the 3D view, so they never scroll away
with the tabs and a long status (which scrolls inside that window) cannot push STOP down.
"""

from __future__ import annotations

import argparse
import html
import os
import socket
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from iropro_baxter.core.tabletop import TABLE, position_xy

from .access import AccessGate, DriverSeat, is_loopback, new_token, seat_html
from .jobs import Job, JobRunner, JobState
from .panels.common import plain
from .scene_view import SceneView, apply_default_camera, landmarks_from_positions

RENDER_HZ = 30.0
PINNED_HEIGHT = 190  # px: STOP, the progress bar, two status lines and the seat line
#: The marked positions drawn before the first detection: the tabletop model's defaults.
DEFAULT_POSITIONS: dict[str, tuple[float, float]] = position_xy()


@dataclass(frozen=True)
class GuiConfig:
    host: str = "127.0.0.1"
    port: int = 8080
    left_gripper: str = "electric"
    right_gripper: str = "suction"
    table_top_z: float = TABLE.top_z
    robot_meshes: str = "light"  # light (collision meshes: fast without a GPU) | full (visual meshes)
    token: str | None = None  # access token; None: a random one off loopback, none on loopback


def default_library() -> Path:
    """Where the library lives unless told: ``$ROS_HOME/iropro/library.db``, else ``~/.ros/...``
    (ROS keeps its own files under ROS_HOME; the library follows them)."""
    return Path(os.environ.get("ROS_HOME") or Path.home() / ".ros") / "iropro" / "library.db"


#: What to do after a failed job, by the job's first word (the error itself says what went wrong).
NEXT_STEPS = {
    "Detecting": "Check that the robot is connected and the table is in the camera's view, then detect again.",
    "Solving": "Change the goal or the actions (the Debug tab says why), then press Solve problem again.",
    "Executing": "Press Detect world objects to see the table as it is now, then Solve problem and Execute again.",
    "Moving": "Move the gizmo somewhere the arm can reach (nearer the robot, above the table) and let go again.",
    "Applying": "Try another fix, or change the goal, then solve again.",
    "Saving": "Move the arm again, then save the pose.",
    "Enabling": "Check the robot (or the simulator) is running, then press Enable robot again.",
}
#: Words that show a message already says what to do next.
_IMPERATIVES = ("press ", "first", "try ", "open ", "choose ", "add ", "use ", "check ", "move ", "pick ", "type ")


def next_step(title: str, error: str) -> str:
    """A failed job's error plus what to do next, unless the error already says it."""
    low = error.lower()
    if "internal error" in low:
        return f"{error} Try again; if it happens again, report it with the log."
    if any(w in low for w in _IMPERATIVES):
        return error
    hint = NEXT_STEPS.get(title.split(" ", 1)[0], "Try again; press STOP if the robot does something unexpected.")
    return f"{error.rstrip('.')}. {hint}"


def status_html(robot_status: str, job: Job | None = None) -> str:
    """The status line: the robot, then what the last job did (running / done / failed / stopped)."""
    line = f"<b>Robot:</b> {robot_status}"
    if job is not None:
        title = html.escape(job.title)
        if job.state.active:
            line += f"<br>&#8987; <b>{title}</b>: {html.escape(plain(job.message) or 'working…')}"
        elif job.state is JobState.FAILED:
            text = html.escape(plain(next_step(job.title, job.error or "it did not work")))
            line += f"<br><span style='color:#b00'>&#10008; <b>{title} failed:</b> {text}</span>"
        elif job.state is JobState.CANCELLED:
            line += f"<br><span style='color:#8a5a00'>&#9632; <b>{title}</b>: stopped</span>"
        else:
            line += f"<br><span style='color:#1a7a1a'>&#10004; <b>{title}</b>: done</span>"
    return f"<div style='font-size:0.9em;overflow-wrap:anywhere'>{line}</div>"


def robot_urdf(cfg: GuiConfig) -> Path:
    """The Baxter URDF with this robot's grippers, written where yourdfpy can load it."""
    from iropro_baxter.core.baxter import RobotConfig, write_urdf

    out = Path(tempfile.gettempdir()) / "iropro_gui" / f"baxter_{cfg.left_gripper}_{cfg.right_gripper}.urdf"
    return write_urdf(out, RobotConfig(left=cfg.left_gripper, right=cfg.right_gripper))  # type: ignore[arg-type]


class GuiApp:
    """Server, scene, status bar, stop button and the job runner; panels attach to it."""

    def __init__(self, cfg: GuiConfig, *, with_robot_model: bool = True) -> None:
        import viser

        from .access import disable_share, install_gate, install_seat, resync

        self.cfg = cfg
        self.token = cfg.token or (None if is_loopback(cfg.host) else new_token())
        self.server = viser.ViserServer(host=cfg.host, port=cfg.port, verbose=False)
        self.port = self.server.get_port()
        self.gate = AccessGate(self.token, self.port) if self.token else None
        if self.gate is not None:
            install_gate(self.server, self.gate)
        shown = socket.gethostname() if cfg.host in ("0.0.0.0", "::") else cfg.host
        base = f"http://{shown}:{self.port}"
        self.url = self.gate.url(base) if self.gate is not None else base
        if not is_loopback(cfg.host):
            print(
                f"WARNING: the GUI is reachable from other machines on {cfg.host}:{self.port}; whoever has the "
                "access token in this URL can move the robot. Use --host 127.0.0.1 unless you mean it.",
                file=sys.stderr,
            )
        disable_share(self.server)
        self.server.scene.set_up_direction("+z")
        apply_default_camera(self.server)  # the table from the user's side (scene_view.py)
        self.server.scene.world_axes.visible = False
        self.jobs = JobRunner()
        self.scene = SceneView(
            self.server,
            robot_urdf(cfg) if with_robot_model else None,
            table_top_z=cfg.table_top_z,
            robot_meshes=cfg.robot_meshes,
        )
        self.scene.set_landmarks(landmarks_from_positions(DEFAULT_POSITIONS, cfg.table_top_z))
        self.stop_handlers: list[Callable[[], None]] = []
        self.robot_status = "no robot yet"
        self.last_job: Job | None = None
        gui = self.server.gui
        main = gui.main_panel
        main.dock_right()
        self.pinned_panel = gui.add_panel()
        self.pinned = self.pinned_panel.add_tab("Robot")
        with self.pinned:
            self.stop_button = gui.add_button(
                "STOP", color="red", order=0, hint="Stop the robot and any running job (works for every browser)"
            )
            self.progress = gui.add_progress_bar(0.0, visible=False, animated=True, order=1)
            self.status = gui.add_html(status_html(self.robot_status), order=2)
            self.dismiss = gui.add_button("Dismiss this message", color="gray", order=3, visible=False)
        self.pinned_panel.float(x=-12, y=12, width=320, height=PINNED_HEIGHT)  # next to the docked tabs
        self.stop_button.on_click(lambda _: self.stop())
        self.dismiss.on_click(lambda _: self.dismiss_status())
        self.tabs = gui.add_tab_group(order=3)
        self.seat = DriverSeat()
        self._open: set[str] = set()
        self._seat_ui: dict[int, tuple[object, object]] = {}
        self._refused_at: dict[int, float] = {}
        install_seat(self.server, self.seat, self._open_uuids, self._refuse)
        self._resync = resync
        self.server.on_client_connect(self._on_connect)
        self.server.on_client_disconnect(self._on_disconnect)
        self.jobs.on_change(self._on_job)
        self._running = True
        self._render_thread = threading.Thread(target=self._render_loop, name="gui-render", daemon=True)
        self._render_thread.start()

    # ----------------------------------------------------------------- driver seat
    def _open_uuids(self) -> set[str]:
        """GUI elements every browser may press: STOP, and those :meth:`open_to_watchers` lists."""
        return self._open | {self.stop_button._impl.uuid}

    def open_to_watchers(self, *handles: object) -> None:
        """Let watching browsers use these GUI elements too: ones that change nothing shared
        (e.g. a camera-view button, which moves only that browser's camera)."""
        self._open |= {h._impl.uuid for h in handles}  # type: ignore[attr-defined]

    def _on_connect(self, client: object) -> None:
        cid = client.client_id  # type: ignore[attr-defined]
        self.seat.join(cid)
        with self.pinned:
            line = client.gui.add_html(seat_html(self.seat, cid), order=1.5)  # type: ignore[attr-defined]
            take = client.gui.add_button(  # type: ignore[attr-defined]
                "Take control", order=1.6, visible=not self.seat.drives(cid), hint="Drive the robot from this browser"
            )
        take.on_click(lambda _, cid=cid: self.take_control(cid))
        self._seat_ui[cid] = (line, take)
        self._show_seats()

    def _on_disconnect(self, client: object) -> None:
        cid = client.client_id  # type: ignore[attr-defined]
        self.seat.leave(cid)
        self._seat_ui.pop(cid, None)
        self._show_seats()

    def take_control(self, cid: int) -> None:
        """The hand-over button: ``cid`` drives; the browser that drove before is told."""
        before = self.seat.take(cid)
        self._show_seats()
        old = self.server.get_clients().get(before) if before not in (None, cid) else None
        if old is not None:
            old.add_notification(
                title="Another browser took control",
                body="You are watching now; press Take control to drive again. STOP still works.",
                color="yellow",
                auto_close_seconds=8.0,
            )

    def _show_seats(self) -> None:
        for cid, (line, take) in list(self._seat_ui.items()):
            try:
                line.content = seat_html(self.seat, cid)  # type: ignore[attr-defined]
                take.visible = not self.seat.drives(cid)  # type: ignore[attr-defined]
            except Exception:  # the client went away meanwhile
                pass

    def _refuse(self, cid: int, message: object) -> None:
        """A watcher's click or edit: put its widget back, say why (at most every 3 s)."""
        self._resync(self.server, cid, message)
        now = time.monotonic()
        if now - self._refused_at.get(cid, -10.0) < 3.0:
            return
        self._refused_at[cid] = now
        client = self.server.get_clients().get(cid)
        if client is not None:
            client.add_notification(
                title="You are watching",
                body="Another browser drives the robot. Press Take control (under STOP) to drive from here.",
                color="yellow",
                auto_close_seconds=6.0,
            )

    # ----------------------------------------------------------------- status
    def _status_html(self, job: Job | None = None) -> str:
        return status_html(self.robot_status, job)

    def set_robot_status(self, text: str) -> None:
        if text != self.robot_status:
            self.robot_status = text
            self.status.content = self._status_html(self.jobs.current or self.last_job)

    def _on_job(self, job: Job) -> None:
        """Show the job in the status line once (no pop-up repeating it); the next job replaces
        it, so an old failure goes away with the next success; Dismiss clears it by hand."""
        self.last_job = job
        self.status.content = self._status_html(job)
        active = job.state.active
        self.progress.visible = active
        self.progress.value = 100.0 * job.progress if job.progress > 0 else 100.0  # no progress known: striped
        self.dismiss.visible = job.state is JobState.FAILED

    def dismiss_status(self) -> None:
        """The Dismiss button: the failure line goes, the robot's status stays."""
        self.last_job = None
        self.status.content = self._status_html(self.jobs.current)
        self.dismiss.visible = False

    def stop(self) -> None:
        """The STOP button: cancel jobs, then every registered stop handler (e.g. hold the arms)."""
        self.jobs.cancel_all()
        for fn in self.stop_handlers:
            try:
                fn()
            except Exception as e:
                print(f"gui: stop handler failed: {e}", file=sys.stderr)

    # ----------------------------------------------------------------- render
    def _render_loop(self) -> None:
        period = 1.0 / RENDER_HZ
        while self._running:
            t0 = time.monotonic()
            try:
                self.scene.render()
            except Exception as e:  # a broken frame must not kill the GUI
                print(f"gui: render failed: {e}", file=sys.stderr)
            time.sleep(max(0.0, period - (time.monotonic() - t0)))

    @property
    def running(self) -> bool:
        """False once :meth:`close` was called (loops feeding the app stop)."""
        return self._running

    def close(self) -> None:
        self._running = False
        self.jobs.shutdown()
        self.server.stop()


def attach_panels(app: GuiApp, ctl: object) -> dict[str, object]:
    """Build every panel on ``app`` for controller ``ctl``; detections are drawn in the scene."""
    from .panels.actions import ActionsPanel
    from .panels.debug import DebugPanel
    from .panels.home import HomePanel
    from .panels.problems import ProblemsPanel

    app.ctl = ctl  # type: ignore[attr-defined]
    app.stop_handlers.append(ctl.stop)  # type: ignore[attr-defined]

    def draw(topic: str) -> None:
        det = ctl.detected  # type: ignore[attr-defined]
        if topic == "detected" and det is not None:
            app.scene.set_landmarks(list(det.landmarks.values()))

    ctl.on_change(draw)  # type: ignore[attr-defined]
    panels: dict[str, object] = {"home": HomePanel(app, ctl), "actions": ActionsPanel(app, ctl)}  # type: ignore[arg-type]
    panels["problems"] = ProblemsPanel(app, ctl)  # type: ignore[arg-type]
    panels["debug"] = DebugPanel(app, ctl, panels["problems"])  # type: ignore[arg-type]
    from .scene_panel import ScenePanel  # the 3D view window: views, plan preview, goal from the scene

    app.scene_panel = panels["scene"] = ScenePanel(app, ctl)  # type: ignore[attr-defined, arg-type]
    return panels


def build_controller(library_path: str | Path, io: object = None) -> object:
    """The real wiring (needs ``rospy.init_node``): the library file behind a per-thread proxy, and
    the robot, perception (behind a clear-view move), planner and executors from the composition
    root. The GUI plans and executes in its own process: it needs the planner's full diagnosis
    objects and a STOP that halts the arm at once (see launch/iropro.launch).

    The robot is ``io``, by default the composition root's adapter (which waits for the robot and
    enables it); :func:`main` passes a :class:`~iropro_gui.lazy_robot.RobotWhenUp`, which waits
    for nothing, so that the GUI starts without a robot."""
    from iropro_baxter import compose

    from .controller import Controller
    from .library_proxy import ThreadLocalLibrary

    path = Path(library_path).expanduser()
    path.parent.mkdir(parents=True, exist_ok=True)
    library = ThreadLocalLibrary(path)
    stack = compose.ros_stack(library, io=io)  # type: ignore[arg-type]
    return Controller(library, stack.teacher, stack.planner)  # type: ignore[arg-type]


def main(argv: list[str] | None = None) -> None:
    """ROS entry point (``scripts/gui``)."""
    import rospy

    from iropro_baxter import compose
    from iropro_baxter.robot.sim_lease import hold_sim_lease

    from .lazy_robot import RobotWhenUp
    from .ros_link import RosLink

    argv = list(sys.argv if argv is None else argv)
    ap = argparse.ArgumentParser(description="iropro-baxter GUI")
    ap.add_argument("--host", default=None)
    ap.add_argument("--port", type=int, default=None)
    ap.add_argument("--library", default=None, help="library file (default $ROS_HOME/iropro/library.db or ~/.ros/...)")
    ap.add_argument("--token", default=None, help="access token (default: a random one when --host is not loopback)")
    ap.add_argument(
        "--robot-meshes",
        default=None,
        choices=("light", "full"),
        help="light: collision meshes, fast without a GPU (default); full: visual meshes",
    )
    args, _ = ap.parse_known_args(rospy.myargv(argv)[1:])
    rospy.init_node("iropro_gui")
    hold_sim_lease()  # sim time: the simulator does not run ahead of the GUI (None on a robot)
    cfg = GuiConfig(
        host=args.host or rospy.get_param("~host", "127.0.0.1"),
        port=args.port if args.port is not None else int(rospy.get_param("~port", 8080)),
        left_gripper=rospy.get_param("~left_gripper", "electric"),
        right_gripper=rospy.get_param("~right_gripper", "suction"),
        robot_meshes=args.robot_meshes or rospy.get_param("~robot_meshes", "light"),
        token=args.token or rospy.get_param("~token", "") or None,
    )
    app = GuiApp(cfg)
    robot = RobotWhenUp(compose.ros_robot_io)  # connected by the link once /robot/state arrives
    link = RosLink(app, robot)
    ctl = build_controller(args.library or rospy.get_param("~library", "") or default_library(), io=robot)
    attach_panels(app, ctl)
    rospy.loginfo(f"iropro_gui: open {app.url}")
    print(f"GUI: {app.url}", flush=True)
    rospy.on_shutdown(app.close)
    link.spin()
