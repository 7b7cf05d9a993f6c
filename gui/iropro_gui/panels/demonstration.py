"""2. Demonstration: teach by showing. Choose the arm, start (detects the scene before), then move
the gripper with the assisted targets (pick an object or position in the list or by clicking it
in the 3D view: "Move above it", "Go down to grasp height", "Place on it"; nudges of 1 cm and
quarter turns) or the gizmo's arrows (world axes, :mod:`..gizmo`), save poses relative to the
nearest landmark / the base / a chosen landmark, open/close the gripper, and finish (detects the
scene after, checks nothing moved by accident, and learns the conditions).

While recording, "What will be saved" lists every step in words, each pose with the landmark
it is relative to; a live line says how far the gripper is from the nearest landmark. On a real
Baxter the user can also move the arm by hand (cuff): the recorder reads the pose either way.
"""

from __future__ import annotations

import html
from typing import Any

from iropro_baxter.core.errors import IroproError, user_message
from iropro_baxter.core.geometry import Pose
from iropro_baxter.teaching import targets as T

from ..action_editor import NEAREST
from ..assist import ABOVE, DOWN, PLACE, pick
from ..controller import Controller, Topic, log
from ..gizmo import TeachGizmo
from .common import Section, msg_html, options, set_options

NUDGES = {"x−": (-T.NUDGE, 0, 0), "x+": (T.NUDGE, 0, 0), "y−": (0, -T.NUDGE, 0), "y+": (0, T.NUDGE, 0)}
UPDOWN = {"down 1 cm": (0, 0, -T.NUDGE), "up 1 cm": (0, 0, T.NUDGE)}
TURNS = {"−90°": -T.TURN, "+90°": T.TURN}


class DemonstrationTab:
    def __init__(self, app: Any, ctl: Controller, tab: Any, owner: Any) -> None:
        self.app, self.ctl, self.ed, self.tab = app, ctl, ctl.actions_ed, tab
        self.assist = self.ed.assist
        gui = self.gui = app.server.gui
        with tab:
            self.msg = gui.add_html("", order=0)
            self.name = gui.add_text("Action name", self.ed.new_name() if ctl.domain else "action1", order=1)
            self.arm = gui.add_dropdown("Arm", ("right", "left"), order=2)
            self.start = gui.add_button(
                "Start demonstration", order=3, color="green", hint="Detects the objects, then records what you show"
            )
            with gui.add_folder("Move the gripper", order=4):
                self.where = gui.add_html("", order=0)
                self.target = gui.add_dropdown(
                    "Target", (options([])), hint="An object or position; or click it in the 3D view"
                )
                self.pick3d = gui.add_button(
                    "Pick it in the 3D view", hint="Then click an object or position in the 3D view (one click)"
                )
                self.above = gui.add_button(ABOVE, hint="10 cm above the target, pointing down")
                self.down = gui.add_button(DOWN, hint="Onto the target where this gripper holds this kind of object")
                self.place = gui.add_button(PLACE, hint="Put what the gripper holds just above the target")
                self.nudge_xy = gui.add_button_group("Nudge 1 cm (table axes)", tuple(NUDGES))
                self.nudge_z = gui.add_button_group("Nudge up/down", tuple(UPDOWN))
                self.turn = gui.add_button_group("Turn about the vertical", tuple(TURNS))
                self.point_down = gui.add_button(
                    "Point the gripper straight down", hint="Turns the gripper to point at the table, where it is"
                )
                self.turning = gui.add_checkbox(
                    "Gizmo turns the gripper", False, hint="Off: the gizmo's arrows move it. On: its ring turns it"
                )
            with gui.add_folder("Record", order=4.5):
                self.reference = gui.add_dropdown("Save pose relative to", (NEAREST,))
                self.save = gui.add_button("Save gripper pose")
                self.open_g = gui.add_button("Open gripper")
                self.close_g = gui.add_button("Close gripper")
            self.finish = gui.add_button(
                "Finish demonstration",
                order=6,
                color="green",
                hint="Detects the objects again, checks nothing moved by accident, and learns the action",
            )
            self.redo = gui.add_button(
                "Redo from the last pose",
                order=6.1,
                visible=False,
                hint="Drops what came after the last saved pose and moves the arm back there",
            )
            self.accept = gui.add_button(
                "Accept anyway",
                order=6.2,
                visible=False,
                color="orange",
                hint="Learns only what the carried object did; the others count as they were before",
            )
            self.cancel = gui.add_button("Cancel demonstration", order=6.5)
        self._wire()
        self.replay = Section(gui, tab, "Replay the open action", 7, self._build_replay, expand=False)
        self.steps = Section(gui, tab, "What will be saved", 5, self._build_steps)
        self.teach = TeachGizmo(app.server.scene, self._released, self._dragged)
        self.teach.surface = self._surface
        self.teach.held_bottom = self._held_bottom
        self.teach.label_spot = app.scene.label_spot  # the drop label kept off the scene's labels
        self.gizmo = self.teach.handle  # the viser handle (tests drag it and read its pose)
        self._binding: dict[str, Any] = {}
        self.refresh()

    def _wire(self) -> None:
        jobs, ed, a = self.app.jobs, self.ed, self.assist
        move = lambda fn: jobs.submit("Moving the arm", lambda job: self._after(fn()))  # noqa: E731
        self.start.on_click(lambda _: jobs.submit("Starting the demonstration", lambda job: self._start()))
        self.target.on_update(lambda e: a.choose(e.target.value))
        self.pick3d.on_click(lambda _: self._arm_pick())
        self.above.on_click(lambda _: move(lambda: a.go(ABOVE)))
        self.down.on_click(lambda _: move(lambda: a.go(DOWN)))
        self.place.on_click(lambda _: move(lambda: a.go(PLACE)))
        self.nudge_xy.on_click(lambda e: move(lambda v=e.target.value: a.nudge(*NUDGES[v])))
        self.nudge_z.on_click(lambda e: move(lambda v=e.target.value: a.nudge(*UPDOWN[v])))
        self.turn.on_click(lambda e: move(lambda v=e.target.value: a.nudge(turn=TURNS[v])))
        self.point_down.on_click(lambda _: move(a.point_down))
        self.turning.on_update(lambda e: self.teach.set_turning(bool(e.target.value)))
        self.save.on_click(lambda _: jobs.submit("Saving the pose", lambda job: ed.save_pose(self.reference.value)))
        self.open_g.on_click(lambda _: jobs.submit("Opening the gripper", lambda job: self._after(ed.gripper(False))))
        self.close_g.on_click(lambda _: jobs.submit("Closing the gripper", lambda job: self._after(ed.gripper(True))))
        self.finish.on_click(
            lambda _: jobs.submit("Detecting the effects and learning the action", lambda job: ed.finish_demo())
        )
        self.accept.on_click(lambda _: jobs.submit("Learning the action", lambda job: ed.finish_demo(accept=True)))
        self.redo.on_click(lambda _: move(ed.redo_from_last_pose))
        self.cancel.on_click(lambda _: ed.cancel_demo())

    # ------------------------------------------------------------ actions (job side)
    def new_action(self) -> None:
        """+ new action: close the open action and offer the next free name here."""
        self.ed.close()
        self.name.value = self.ed.new_name()
        self.ctl.say("demo", "Choose the arm and press 'Start demonstration'")
        self.ctl.say("actions", f"New action '{self.name.value}': open '2. Demonstration' below to teach it")

    def _start(self) -> None:
        if self.ed.start_demo(self.name.value, self.arm.value):
            self.refresh()
            self.place_gizmo()

    def _released(self, pose: Pose) -> None:
        self.app.jobs.submit("Moving the arm", lambda job: self._after(self.ed.teleop(*pose)))

    def _teleop(self) -> object:
        """The move a gizmo release asks for, from the gizmo as it is (a job)."""
        return self._after(self.ed.teleop(*self.teach.target()))

    def _after(self, ok: object) -> object:
        """After any move (done or refused): the gizmo back on the gripper, the distance anew."""
        self.place_gizmo()
        return ok

    def place_gizmo(self) -> None:
        """Put the gizmo on the gripper, where the recorder reads the pose (the endpoint)."""
        if not self.ed.demonstrating:
            return
        try:
            pose = self.ed.endpoint_pose()
        except Exception as e:  # the robot's error (said as it is), or a bug (said as one, and logged)
            if not isinstance(e, IroproError):
                log.exception("gui: reading the gripper pose failed")
            self.ctl.say("demo", f"Cannot read the gripper pose: {user_message(e)}")
            return
        self.teach.place(pose)  # type: ignore[arg-type]
        self._show_where(pose[0])

    def _dragged(self, p: Any) -> None:
        self._show_where(p)

    def _show_where(self, p: Any, text: str = "") -> None:
        text = text or self.assist.where(p)
        self.where.content = f"<div style='font-size:0.85em;color:#23527c'>{html.escape(text)}</div>" if text else ""

    def _surface(self, p: Any) -> tuple[float, Any]:
        held = self.assist.held()
        z, name = T.surface_below(p, self.assist.landmarks(), exclude=(held.name,) if held else ())
        return z, name

    def _held_bottom(self, p: Any) -> Any:
        """(name, bottom z) of what the demonstration holds with the gripper at ``p``, or None."""
        held = self.assist.held()
        return None if held is None else (held.name, held.bottom(float(p[2])))

    def _arm_pick(self) -> None:
        """Listen for one click in the 3D view. Only then: while viser listens for scene clicks
        it takes every press on the canvas, and the gizmo's arrows could not be dragged."""
        self.app.server.scene.on_click()(self._clicked)
        self._show_where(None, "Click an object or position in the 3D view to make it the target.")

    def _clicked(self, e: Any) -> None:
        """A click in the 3D view picks the landmark under it as the target (while recording)."""
        self.app.server.scene.remove_click_callback(self._clicked)
        if not self.ed.demonstrating:
            return
        name = pick(e.ray_origin, e.ray_direction, self.assist.landmarks())
        self._show_where(None, "" if name else "Nothing there: click an object or a position mark (or use the list)")
        if name is not None:
            label = next((c for c in self.assist.choices() if c.split(" (", 1)[0] == name), None)
            if label is not None:
                self.target.value = label
                self.assist.choose(label)

    # ------------------------------------------------------------ builders
    def _build_steps(self) -> None:
        steps = self.ed.step_words()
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
        for b in (self.pick3d, self.above, self.down, self.place, self.point_down):  # not button groups
            b.disabled = not demo
        for b in (self.save, self.open_g, self.close_g, self.finish, self.cancel, self.turning):
            b.disabled = not demo
        pending = demo and self.ed.pending is not None
        self.redo.visible = self.accept.visible = pending
        set_options(self.reference, self.ed.reference_choices())
        set_options(self.target, self.assist.choices())
        self.assist.choose(self.target.value)
        if not demo:
            self.teach.visible = False
            self.where.content = ""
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
