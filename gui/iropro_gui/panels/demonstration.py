"""2. Demonstration: teach by showing. Choose the arm, start (detects the scene before), drag the
gripper gizmo (on release a job solves IK and the arm follows), save poses relative to the
nearest landmark / the base / a chosen landmark, open/close the gripper, edit the step list,
finish (detects the scene after and infers the conditions), and replay on chosen objects.

On a real Baxter the user can also move the arm by hand (cuff) instead of the gizmo: the
recorder reads the pose from the robot either way.
"""

from __future__ import annotations

from typing import Any

from iropro_baxter.core.errors import IroproError, user_message
from iropro_baxter.core.geometry import top_down, wxyz_to_xyzw, xyzw_to_wxyz

from ..action_editor import NEAREST
from ..controller import Controller, Topic, log
from .common import Section, msg_html, options, set_options


class DemonstrationTab:
    def __init__(self, app: Any, ctl: Controller, tab: Any, owner: Any) -> None:
        self.app, self.ctl, self.ed, self.tab = app, ctl, ctl.actions_ed, tab
        gui = self.gui = app.server.gui
        jobs = app.jobs
        with tab:
            self.msg = gui.add_html("", order=0)
            self.name = gui.add_text("Action name", self.ed.new_name() if ctl.domain else "action1", order=1)
            self.arm = gui.add_dropdown("Arm", ("right", "left"), order=2)
            self.start = gui.add_button(
                "Start demonstration", order=3, color="green", hint="Detects the objects, then records what you show"
            )
            with gui.add_folder("Record", order=4):
                self.point_down = gui.add_button(
                    "Point the gripper straight down",
                    hint="Turns the gripper to point at the table (then only drag the gizmo's arrows)",
                )
                self.reference = gui.add_dropdown("Save pose relative to", (NEAREST,))
                self.save = gui.add_button("Save gripper pose")
                self.open_g = gui.add_button("Open gripper")
                self.close_g = gui.add_button("Close gripper")
            self.finish = gui.add_button(
                "Finish demonstration",
                order=6,
                color="green",
                hint="Detects the objects again and learns the action's conditions",
            )
            self.cancel = gui.add_button("Cancel demonstration", order=6.5)
        self.start.on_click(lambda _: jobs.submit("Starting the demonstration", lambda job: self._start()))
        self.point_down.on_click(lambda _: jobs.submit("Moving the arm", lambda job: self._point_down()))
        self.save.on_click(
            lambda _: jobs.submit("Saving the pose", lambda job: self.ed.save_pose(self.reference.value))
        )
        self.open_g.on_click(lambda _: jobs.submit("Opening the gripper", lambda job: self.ed.gripper(False)))
        self.close_g.on_click(lambda _: jobs.submit("Closing the gripper", lambda job: self.ed.gripper(True)))
        self.finish.on_click(
            lambda _: jobs.submit("Detecting the effects and learning the action", lambda job: self.ed.finish_demo())
        )
        self.cancel.on_click(lambda _: self.ed.cancel_demo())
        self.replay = Section(gui, tab, "Replay the open action", 7, self._build_replay, expand=False)
        self.steps = Section(gui, tab, "Steps", 5, self._build_steps)
        self.gizmo = app.server.scene.add_transform_controls(
            "/world/teleop", scale=0.18, visible=False, depth_test=False, line_width=3.0
        )
        self.gizmo.on_update(
            lambda e: getattr(e, "phase", "end") == "end" and jobs.submit("Moving the arm", lambda job: self._teleop())
        )
        self._binding: dict[str, Any] = {}
        self.refresh()

    # ------------------------------------------------------------ actions (job side)
    def new_action(self) -> None:
        """+ new action: close the open action and offer the next free name here."""
        self.ed.close()
        self.name.value = self.ed.new_name()
        self.ctl.say("demo", "Choose the arm and press 'Start demonstration'")

    def _start(self) -> None:
        if self.ed.start_demo(self.name.value, self.arm.value):
            self.place_gizmo()

    def _teleop(self) -> None:
        pos, q = tuple(self.gizmo.position), wxyz_to_xyzw(tuple(self.gizmo.wxyz))
        if not self.ed.teleop(pos, q):
            self.place_gizmo()

    def _point_down(self) -> None:
        """Rotating with the gizmo's rings to exactly "down" is fiddly for a new user, and a suction
        cup or fingers must meet the table square: one click turns the gripper down, keeping where it is."""
        self.gizmo.wxyz = xyzw_to_wxyz(top_down(0.0))
        self._teleop()

    def place_gizmo(self) -> None:
        """Put the gizmo on the gripper (after start, arm change or a failed move)."""
        try:
            p, q = self.ed.endpoint_pose()
        except Exception as e:  # the robot's error (said as it is), or a bug (said as one, and logged)
            if not isinstance(e, IroproError):
                log.exception("gui: reading the gripper pose failed")
            self.ctl.say("demo", f"Cannot read the gripper pose: {user_message(e)}")
            return
        self.gizmo.position, self.gizmo.wxyz = tuple(p), xyzw_to_wxyz(tuple(q))
        self.gizmo.visible = True

    # ------------------------------------------------------------ builders
    def _build_steps(self) -> None:
        steps = self.ed.demo_steps()
        if not steps:
            self.gui.add_markdown(
                "*No steps yet*" if self.ed.demonstrating else "*Press 'Start demonstration' to record steps*"
            )
        for i, text in enumerate(steps):
            g = self.gui.add_button_group(f"{i + 1}. {text}", ("move up", "delete"))
            g.on_click(
                lambda e, i=i: self.ed.move_step_up(i) if e.target.value == "move up" else self.ed.delete_step(i)
            )

    def _build_replay(self) -> None:
        a = self.ed.action()
        self._binding = {}
        if a is None:
            self.gui.add_markdown("*Open an action to replay it*")
            return
        if self.ctl.detected is None:
            self.gui.add_markdown("*Detect elements (1. Perception) to choose objects*")
        for p in a.schema.parameters:
            self._binding[p.name] = self.gui.add_dropdown(
                f"{p.name} ({p.type.upper()})", options(self.ed.binding_choices(p.name))
            )
        self.gui.add_button("Replay action").on_click(
            lambda _: self.app.jobs.submit(
                f"Replaying action {a.name}", lambda job: self.ed.replay({k: d.value for k, d in self._binding.items()})
            )
        )

    # ------------------------------------------------------------ events
    def refresh(self) -> None:
        demo = self.ed.demonstrating
        self.start.disabled = demo
        for b in (self.point_down, self.save, self.open_g, self.close_g, self.finish, self.cancel):
            b.disabled = not demo
        set_options(self.reference, self.ed.reference_choices())
        if not demo:
            self.gizmo.visible = False
        self.steps.refresh()

    def on_topic(self, topic: Topic) -> None:
        if topic == Topic.DEMO:
            self.refresh()
        if topic in (Topic.EDITOR, Topic.DETECTED):
            self.replay.refresh()
        if topic == Topic.DOMAINS and self.ctl.domain:
            self.name.value = self.ed.new_name()
        if topic == Topic.MESSAGES:
            self.msg.content = msg_html(self.ctl.message("demo"))
