"""The iropro-baxter Viser app as a ROS node: ``rosrun iropro_baxter gui [_host:=...] [_port:=...]``.

Threads: rospy subscriber threads only store the newest message; one render thread pushes the
scene at ≤ 30 Hz; GUI callbacks enqueue work on the :class:`JobRunner` and return. The server
binds 127.0.0.1 unless told otherwise (a warning is printed for any other address).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from iropro_baxter.core.tabletop import TABLE, position_xy

from .jobs import Job, JobRunner
from .scene_view import SceneView, apply_default_camera, landmarks_from_positions

RENDER_HZ = 30.0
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


def robot_urdf(cfg: GuiConfig) -> Path:
    """The Baxter URDF with this robot's grippers, written where yourdfpy can load it."""
    from iropro_baxter.core.baxter import RobotConfig, write_urdf

    out = Path(tempfile.gettempdir()) / "iropro_gui" / f"baxter_{cfg.left_gripper}_{cfg.right_gripper}.urdf"
    return write_urdf(out, RobotConfig(left=cfg.left_gripper, right=cfg.right_gripper))  # type: ignore[arg-type]


class GuiApp:
    """Server, scene, status bar, stop button and the job runner; panels attach to it."""

    def __init__(self, cfg: GuiConfig, *, with_robot_model: bool = True) -> None:
        import viser

        self.cfg = cfg
        if cfg.host not in ("127.0.0.1", "localhost", "::1"):
            print(
                f"WARNING: the GUI is reachable from other machines on {cfg.host}:{cfg.port}; anyone who can "
                "reach it can move the robot. Use --host 127.0.0.1 unless you mean it.",
                file=sys.stderr,
            )
        self.server = viser.ViserServer(host=cfg.host, port=cfg.port, verbose=False)
        self.port = self.server.get_port()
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
        gui = self.server.gui
        self.status = gui.add_html(self._status_html(), order=0)
        self.progress = gui.add_progress_bar(0.0, visible=False, order=1)
        self.stop_button = gui.add_button("STOP", color="red", order=2, hint="Stop the robot and any running job")
        self.stop_button.on_click(lambda _: self.stop())
        self.tabs = gui.add_tab_group(order=3)
        self.jobs.on_change(self._on_job)
        self._running = True
        self._render_thread = threading.Thread(target=self._render_loop, name="gui-render", daemon=True)
        self._render_thread.start()

    # ----------------------------------------------------------------- status
    def _status_html(self, job: Job | None = None) -> str:
        line = f"<b>Robot:</b> {self.robot_status}"
        if job is not None and job.state in ("queued", "running"):
            line += f"<br><b>{job.title}</b>: {job.message or job.state}"
        elif job is not None and job.state == "failed":
            line += f"<br><span style='color:#b00'><b>{job.title} failed:</b> {job.error}</span>"
        elif job is not None and job.state == "done":
            line += f"<br><b>{job.title}</b>: done"
        elif job is not None and job.state == "cancelled":
            line += f"<br><b>{job.title}</b>: stopped"
        return f"<div style='font-size:0.9em'>{line}</div>"

    def set_robot_status(self, text: str) -> None:
        if text != self.robot_status:
            self.robot_status = text
            self.status.content = self._status_html(self.jobs.current)

    def _on_job(self, job: Job) -> None:
        self.status.content = self._status_html(job)
        active = job.state in ("queued", "running")
        self.progress.visible = active
        self.progress.value = 100.0 * job.progress
        if job.state in ("failed", "done") and job.state == "failed":
            for client in self.server.get_clients().values():
                client.add_notification(
                    title=f"{job.title} failed", body=job.error, color="red", auto_close_seconds=8.0
                )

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
    ap.add_argument("--library", default=None, help="library file (default ~/.ros/iropro/library.db)")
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
    )
    app = GuiApp(cfg)
    robot = RobotWhenUp(compose.ros_robot_io)  # connected by the link once /robot/state arrives
    link = RosLink(app, robot)
    ctl = build_controller(args.library or rospy.get_param("~library", "~/.ros/iropro/library.db"), io=robot)
    attach_panels(app, ctl)
    rospy.loginfo(f"iropro_gui: open http://{cfg.host}:{app.port}")
    print(f"GUI: http://{cfg.host}:{app.port}", flush=True)
    rospy.on_shutdown(app.close)
    link.spin()
