"""Plan preview: before Execute, the plan played in the 3-D view as a ghost robot and ghost
objects, step by step (issue 16 item 4).

Why ghosts and not the real drawing: the real objects and robot stay where they are (the robot
has not moved); translucent copies show what the plan will do to them. The ghost objects
follow the plan's effects (:func:`iropro_baxter.core.plan_preview.effect_frames`); when the
motion port can plan the programs (:mod:`iropro_gui.preview_motions`), a ghost robot follows the
planned motions and carries the ghost objects in its gripper. Otherwise the preview says why it
has no robot motion, and the ghost objects are carried up, across and down.

Controls (the "Plan preview" tab of the 3D view window): Preview the plan, Play, Step, Close.
"""

from __future__ import annotations

import threading
import time
from typing import Any, Optional

from iropro_baxter.core.geometry import xyzw_to_wxyz
from iropro_baxter.core.plan_preview import GhostFrame, between, effect_frames
from iropro_baxter.core.scene_model import SceneObject

from .controller import Controller
from .preview_motions import SAMPLE_DT, NoMotions, Sample, plan_motions
from .shapes import draw

GHOST = "/world/ghost"
GHOST_OPACITY = 0.45
#: s an effects-only step takes to play; the planned motions play at twice their speed.
STEP_SECONDS = 1.5
PLAYBACK = 2.0


class PlanPreview:
    """The ghosts and the player (see the module docstring); all state under one lock."""

    def __init__(self, app: Any, ctl: Controller, tab: Any) -> None:
        self.app, self.ctl = app, ctl
        gui = app.server.gui
        with tab:
            self.text = gui.add_markdown(self._idle_text())
            self.start_button = gui.add_button("Preview the plan", hint="Play the plan on ghosts before Execute")
            self.play = gui.add_button("Play", disabled=True)
            self.step = gui.add_button("Step", disabled=True)
            self.close_button = gui.add_button("Close preview", disabled=True)
        self.start_button.on_click(lambda _: self.start_job())
        self.play.on_click(lambda _: self._animate(all_steps=True))
        self.step.on_click(lambda _: self._animate(all_steps=False))
        self.close_button.on_click(lambda _: self.close())
        self._lock = threading.RLock()
        self.frames: list[GhostFrame] = []
        self.motions: Optional[list[list[Sample]]] = None
        self.why_no_motion = ""
        self.index = 0  # steps shown so far
        self._handles: dict[str, Any] = {}
        self._ghost_robot: Any = None
        self._cancel = threading.Event()
        self._player: Optional[threading.Thread] = None

    @property
    def active(self) -> bool:
        return bool(self.frames)

    def _idle_text(self) -> str:
        return "*Solve a problem (Problems tab), then press 'Preview the plan' to see it played on ghosts.*"

    # ------------------------------------------------------------ start (a job: it may plan motions)
    def start_job(self) -> None:
        self.app.scene_panel.show()
        self.app.jobs.submit("Planning the preview", lambda job: self.start())

    def start(self) -> bool:
        """Compute the frames (and the motions when the motion port can plan them) and show the
        ghosts before the first step. False (with the reason shown) when there is no plan."""
        ed = self.ctl.problems_ed
        res, sim = ed.result, ed.simulation
        if res is None or not res.ok or sim is None or ed.draft is None:
            self._say("**No plan to preview:** solve the problem first (Problems → 2. Goal State → Solve problem).")
            return False
        steps = list(res.steps)
        if not steps:
            self._say("The goal already holds: the plan has no steps to preview.")
            return False
        objects = [o for o in self.app.scene.objects]
        if not any(o.shape != "mark" for o in objects):
            self._say("**No objects to preview:** press 'Detect world objects' (1. Initial State) first.")
            return False
        states = [ed.draft.problem().init]
        for s in sim.steps:
            states.append(s.state_after if s.state_after is not None else states[-1])
        labels = [f"{s.action}({', '.join(s.args)})" for s in steps]
        frames = effect_frames(objects, states, labels, self.app.scene.table_top_z)
        motions, why = None, ""
        try:
            motions = self._plan_motions(steps, frames)
        except NoMotions as e:
            why = str(e)
        except Exception as e:  # a bug in the planning of the preview must not hide the preview
            why = f"internal error: {type(e).__name__}: {e}"
        with self._lock:
            self._stop_player()
            self.frames, self.motions, self.why_no_motion, self.index = frames, motions, why, 0
            self._show_objects(list(frames[0].objects))
            if motions is not None:
                self._show_robot(motions[0][0] if motions[0] else None)
        self._controls(True)
        self._say(self._frame_text())
        return True

    def _plan_motions(self, steps: list[Any], frames: list[GhostFrame]) -> list[list[Sample]]:
        det = self.ctl.detected
        if det is None:
            raise NoMotions("no detection of the scene yet")
        dn = self.ctl.need_domain()
        actions = {a.name.lower(): a for a in self.ctl.library.actions(dn)}
        return plan_motions(self.ctl.teacher.executor, actions, steps, frames, det.landmarks)

    # ------------------------------------------------------------ playing
    def _animate(self, all_steps: bool) -> None:
        with self._lock:
            if not self.frames:
                return
            if self.index >= len(self.frames) - 1:  # at the end: start again
                self.index = 0
                self._show_objects(list(self.frames[0].objects))
            self._stop_player()
            self._cancel = cancel = threading.Event()
            self._player = threading.Thread(
                target=self._run_guarded, args=(all_steps, cancel), name="gui-preview", daemon=True
            )
            self._player.start()

    def _run_guarded(self, all_steps: bool, cancel: threading.Event) -> None:
        try:
            self._run(all_steps, cancel)
        except Exception as e:  # e.g. the preview closed under it
            if not cancel.is_set():
                self._say(f"**The preview stopped:** internal error: {type(e).__name__}: {e}")

    def _run(self, all_steps: bool, cancel: threading.Event) -> None:
        while not cancel.is_set():
            with self._lock:
                k = self.index + 1
                if k >= len(self.frames):
                    break
                a, b = self.frames[k - 1], self.frames[k]
                samples = self.motions[k - 1] if self.motions is not None else None
            self._say(self.frames[k].text + " (playing)")
            if samples:
                for s in samples:
                    if cancel.is_set():
                        return
                    self._show_robot(s)
                    self._move_ghosts(s.objects)
                    time.sleep(SAMPLE_DT / PLAYBACK)
            else:
                n = 24
                for i in range(1, n + 1):
                    if cancel.is_set():
                        return
                    self._show_objects(between(a, b, i / n))
                    time.sleep(STEP_SECONDS / n)
            with self._lock:
                if cancel.is_set():
                    return
                if not samples:
                    self._show_objects(list(b.objects))
                self.index = k
            self._say(self._frame_text())
            if not all_steps:
                break

    def _frame_text(self) -> str:
        f = self.frames[self.index]
        moved = f", moves {', '.join(f.moved)}" if f.moved else ""
        how = (
            "Ghost robot: the planned motions."
            if self.motions is not None
            else f"Ghost objects moved by the plan's effects (no robot motion: {self.why_no_motion})."
        )
        end = (
            " **End of the plan.** Press Execute in 3. Generated Plan to run it."
            if self.index == len(self.frames) - 1
            else ""
        )
        return f"**{f.text}**{moved}\n\n{how}{end}"

    # ------------------------------------------------------------ ghosts
    def _show_objects(self, objects: list[SceneObject]) -> None:
        scene = self.app.server.scene
        for o in objects:
            if o.shape == "mark":
                continue
            h = self._handles.get(o.name)
            if h is None:
                self._handles[o.name] = draw(scene, f"{GHOST}/objects/{o.name}", o, opacity=GHOST_OPACITY)
            else:
                h.position, h.wxyz = o.center, xyzw_to_wxyz(o.orientation)

    def _move_ghosts(self, poses: Any) -> None:
        for n, (p, q) in poses.items():
            h = self._handles.get(n)
            if h is not None:
                h.position, h.wxyz = tuple(p), xyzw_to_wxyz(q)

    def _show_robot(self, s: Optional[Sample]) -> None:
        if self.app.scene.urdf is None:
            return
        if self._ghost_robot is None:
            from viser.extras import ViserUrdf

            from .app import robot_urdf

            self.app.server.scene.add_frame(f"{GHOST}/baxter", show_axes=False)
            self._ghost_robot = ViserUrdf(
                self.app.server,
                robot_urdf(self.app.cfg),
                root_node_name=f"{GHOST}/baxter",
                load_meshes=False,
                load_collision_meshes=True,
                collision_mesh_color_override=(0.3, 0.6, 1.0, 0.3),
            )
        joints = self.app.scene.joints()
        if s is not None:
            joints.update(s.joints)
        self._ghost_robot.update_cfg([joints.get(n, 0.0) for n in self._ghost_robot.get_actuated_joint_names()])

    # ------------------------------------------------------------ closing
    def _stop_player(self) -> None:
        """Stop the playing thread (it checks its own event between two frames)."""
        self._cancel.set()
        self._player = None

    def close(self) -> None:
        """Remove the ghosts (the real scene was never touched)."""
        with self._lock:
            self._stop_player()
            for h in self._handles.values():
                h.remove()
            self._handles = {}
            if self._ghost_robot is not None:
                self._ghost_robot.remove()
                self._ghost_robot = None
            self.frames, self.motions, self.index = [], None, 0
        self._controls(False)
        self._say(self._idle_text())

    def plan_changed(self) -> None:
        """A new plan (or none): an open preview of the old one closes."""
        if self.active:
            self.close()

    def _controls(self, on: bool) -> None:
        for b in (self.play, self.step, self.close_button):
            b.disabled = not on

    def _say(self, text: str) -> None:
        self.text.content = text
