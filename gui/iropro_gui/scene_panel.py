"""The "3D view" window floating over the scene: standard views, "Look at the table", the plan
preview's controls and the goal arrangement's; and what keeps the scene live.

Why a window of its own over the 3-D view: its controls act on what the user is looking at
(the camera, the ghosts, the proxies being dragged), so they sit next to it rather than in a
tab of the side panel. View buttons move only the clicking browser's camera (viser's
per-client camera); the labels are laid out again for that view.

Live: a thread (4 Hz) asks the GUI's motion port for its planning scene (the latest detection
with what each gripper carries, and where the arm put things since), and the endpoint pose of
an arm carrying something; the scene draws a held object in its gripper. While a demonstration
runs, the teaching arm's gripper frame is shown.
"""

from __future__ import annotations

import logging
import threading
from typing import Any, Optional

from iropro_baxter.core.label_layout import VIEWS, View

from .arrange import GoalArranger
from .controller import Controller, Topic
from .preview import PlanPreview

log = logging.getLogger("iropro_gui")

LIVE_HZ = 4.0
VIEW_BUTTONS = {"Front": "front", "Top": "top", "Robot's view": "robot"}


def aim(client: Any, view: View) -> None:
    """Put one browser's camera at ``view``."""
    with client.atomic():
        client.camera.up_direction = view.up
        client.camera.position = view.position
        client.camera.look_at = view.look_at


class ScenePanel:
    """The floating "3D view" window and the live-scene thread (see the module docstring)."""

    def __init__(self, app: Any, ctl: Controller) -> None:
        self.app, self.ctl = app, ctl
        gui = app.server.gui
        self.window = gui.add_panel()
        self.t_view = self.window.add_tab("3D view")
        self.t_preview = self.window.add_tab("Plan preview")
        self.t_arrange = self.window.add_tab("Goal from the scene")
        with self.t_view:
            self.views = gui.add_button_group("View", tuple(VIEW_BUTTONS))
            self.look = gui.add_button(
                "Look at the table", hint="Detect the objects now (an arm over the table moves out of view first)"
            )
            self.view_msg = gui.add_markdown(
                "Objects in their type's colour: BASE blue, CUBE orange, ROOF magenta; positions white."
            )
        self.views.on_click(lambda e: self.choose_view(e.client, VIEW_BUTTONS[e.target.value]))
        self.look.on_click(lambda _: app.jobs.submit("Looking at the table", lambda job: self._look()))
        self.preview = PlanPreview(app, ctl, self.t_preview)
        self.arranger = GoalArranger(app, ctl, self.t_arrange)
        self.window.float(x=12, y=-12, width=300)  # bottom left: viser notifies at the top left
        ctl.on_change(self.on_topic)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._live_loop, name="gui-live-scene", daemon=True)
        self._thread.start()

    # ------------------------------------------------------------ views
    def choose_view(self, client: Any, name: str) -> None:
        view = VIEWS[name]
        if client is not None:
            aim(client, view)
        self.app.scene.set_label_view(view)

    def show(self) -> None:
        """Bring the window up (the user may have minimised it)."""
        self.window.expand()

    def _look(self) -> None:
        with self.ctl.guard("scene", locked=False):
            p = self.ctl.detect()
            n = sum(1 for lm in p.landmarks.values() if lm.type != "position")
            self.view_msg.content = f"Seen: {n} object{'s' * (n != 1)} on the table."
        if self.ctl.message("scene"):
            self.view_msg.content = f"**Could not look at the table:** {self.ctl.message('scene')}"

    # ------------------------------------------------------------ live world
    def on_topic(self, topic: Topic) -> None:
        if topic == Topic.DEMO:
            demo = getattr(self.ctl.teacher, "demo", None)
            arm: Optional[str] = getattr(getattr(demo, "recorder", None), "arm", None) if demo else None
            self.app.scene.show_gripper_frame(arm)
        if topic == Topic.PLAN:
            self.preview.plan_changed()
        if topic in (Topic.PROBLEM, Topic.PROBLEMS):
            self.arranger.problem_changed()

    def live_once(self) -> bool:
        """One refresh of the live scene; False when the motion port has no scene (yet)."""
        ex = getattr(self.ctl.teacher, "executor", None)
        motion, io = getattr(ex, "motion", None), getattr(ex, "io", None)
        if motion is None or io is None:
            return False
        if getattr(io, "connected", True) is False:
            return False  # drawing must not connect (and enable) the robot: the ROS link does that
        try:
            sc = motion.scene()
        except Exception:  # no robot yet, or it went away: draw the detection as it is
            return False
        if sc is None:
            return False
        ee = {}
        for arm in sorted({a.arm for a in sc.attached.values()}):
            try:
                ee[arm] = io.endpoint_pose(arm)
            except Exception:
                pass
        self.app.scene.set_live(sc, ee)
        return True

    def _live_loop(self) -> None:
        while not self._stop.wait(1.0 / LIVE_HZ) and self.app.running:
            try:
                self.live_once()
            except Exception:
                log.exception("gui: the live scene could not be refreshed")

    def close(self) -> None:
        self._stop.set()
