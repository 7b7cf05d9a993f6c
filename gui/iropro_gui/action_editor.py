"""The action editor's state and operations: demonstration, parameter types, conditions, undo.

Why here and not in the panel: each operation is one call into the Teacher or the edits module,
plus the bookkeeping the GUI needs (which action is open, the undo stack, where to show the
message). Robot work (detect, move, gripper, finish, replay) is slow and is called from jobs;
everything else is quick and runs under the controller's lock.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable, Mapping, Optional, Sequence

from iropro_baxter.core.actions import edits
from iropro_baxter.core.actions.program import BASE, PoseKeyframe, Program, TaughtAction
from iropro_baxter.core.errors import IroproInputError
from iropro_baxter.core.world import Literal, Perceived
from iropro_baxter.teaching.review import Review, action_sentence, ignoring, review, step_words

from .assist import Assist
from .controller import Topic, next_name
from .jobs import note_refusal

if TYPE_CHECKING:
    from .controller import Controller

NEAREST = "nearest landmark"
UNDO_DEPTH = 20
WHERES = ("precondition", "effect")


class ActionEditor:
    """One open action (``name``) or one demonstration in progress, and its undo stack."""

    def __init__(self, ctl: Controller) -> None:
        self.ctl = ctl
        self.name: Optional[str] = None
        self.undo_stack: list[TaughtAction] = []
        self.arm = "right"
        #: The after-detection and its review while the user decides (accept anyway / redo).
        self.pending: Optional[tuple[Perceived, Review]] = None
        self.assist = Assist(ctl)

    # ------------------------------------------------------------ open / close
    def open(self, name: str) -> bool:
        with self.ctl.guard("actions"):
            self.ctl.library.action(self.ctl.need_domain(), name)
            self.name, self.undo_stack = name, []
            self.ctl.say("editor", "")
            self.ctl.emit(Topic.EDITOR)
            return True
        return False

    def close(self) -> None:
        self.name, self.undo_stack = None, []
        self.ctl.emit(Topic.EDITOR)

    def action(self) -> Optional[TaughtAction]:
        if self.name is None or self.ctl.domain is None:
            return None
        try:
            return self.ctl.library.action(self.ctl.domain, self.name)
        except Exception:
            return None

    def types(self) -> list[str]:
        d = self.ctl.domain
        return sorted(self.ctl.library.domain(d).types.parents) if d else []

    def new_name(self) -> str:
        return next_name("action", [a.name for a in self.ctl.actions()])

    # ------------------------------------------------------------ demonstration (jobs)
    @property
    def demonstrating(self) -> bool:
        return self.ctl.teacher.demo is not None

    def start_demo(self, name: str, arm: str) -> bool:
        """Detect the scene before (O1) and start recording. Slow: run in a job."""
        with self.ctl.guard("demo", locked=False):
            before = self.ctl.teacher.begin_demonstration(self.ctl.need_domain(), name.strip() or self.new_name(), arm)
            self.arm = arm
            self.ctl.detected = before
            objs = ", ".join(f"{n} ({t})" for n, t in sorted(before.state.objects.items()))
            self.pending = None
            self.ctl.say(
                "demo",
                f"Recording '{name}' with the {arm} arm. Detected: {objs}. Pick a target (the list, or click "
                "it in the 3D view) and press 'Move above it', 'Go down to grasp height' or 'Place on it' (or drag "
                "the gizmo's arrows), save poses and open/close the gripper, then press Finish.",
            )
            self.ctl.emit(Topic.DETECTED, Topic.DEMO)
            return True
        self.ctl.emit(Topic.DEMO)
        return False

    def demo_steps(self) -> list[str]:
        demo = self.ctl.teacher.demo
        return [s.describe() for s in demo.recorder.program.steps] if demo else []

    def step_words(self) -> list[str]:
        """The steps that will be saved, in words, each pose with the landmark it is relative to."""
        demo = self.ctl.teacher.demo
        return step_words(demo.recorder.program.steps, demo.before.landmarks) if demo else []

    def reference_choices(self) -> list[str]:
        demo = self.ctl.teacher.demo
        return [NEAREST, BASE] + (sorted(demo.recorder.landmarks) if demo else [])

    def endpoint_pose(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Where the demonstrating arm's gripper is (base frame, xyzw): the gizmo starts there."""
        return self.ctl.teacher.io.endpoint_pose(self.arm)  # type: ignore[return-value]

    def teleop(self, position: Sequence[float], orientation_xyzw: Sequence[float]) -> bool:
        """The gizmo was released: IK, then move the arm there (slow: a job)."""
        from iropro_baxter.core.moves import resume_arm, teleop_to

        with self.ctl.guard("demo", locked=False):
            io = self.ctl.teacher.io
            resume_arm(io, self.arm)  # the user moves the arm again: an earlier STOP's halt ends here
            motion = getattr(self.ctl.teacher.executor, "motion", None)  # planned and checked (compose)
            teleop_to(io, self.arm, tuple(position), tuple(orientation_xyzw), linear_steps=3, motion=motion)
            return True
        self.ctl.emit(Topic.DEMO)  # the panel puts the gizmo back where the arm is
        return False

    def save_pose(self, reference: str = NEAREST) -> bool:
        with self.ctl.guard("demo", locked=False):
            self.ctl.teacher.save_pose(None if reference == NEAREST else reference)
            self.ctl.say("demo", f"Saved: {self.step_words()[-1]}")  # the step as stored
            self.ctl.emit(Topic.DEMO)
            return True
        return False

    def gripper(self, close: bool) -> bool:
        with self.ctl.guard("demo", locked=False):
            held = self.ctl.teacher.gripper(close)
            what = (
                (
                    "closed: holding something"
                    if held
                    else "closed: nothing held (go down 1 cm, or to grasp height, and close again)"
                )
                if close
                else "opened"
            )
            self.ctl.say("demo", f"Gripper {what}")
            self.ctl.emit(Topic.DEMO)
            return True
        return False

    def delete_step(self, index: int) -> bool:
        with self.ctl.guard("demo"):
            self.ctl.teacher.delete_step(index)
            self.ctl.emit(Topic.DEMO)
            return True
        return False

    def move_step_up(self, index: int) -> bool:
        """Swap step ``index`` with the one before it (reordering a demonstration)."""
        with self.ctl.guard("demo"):
            demo = self.ctl.teacher.demo
            if demo is None or not 0 < index < len(demo.recorder.program.steps):
                raise IroproInputError(f"step {index + 1} cannot move up")
            steps = list(demo.recorder.program.steps)
            steps[index - 1], steps[index] = steps[index], steps[index - 1]
            demo.recorder.program = Program(demo.recorder.arm, tuple(steps))
            self.ctl.emit(Topic.DEMO)
            return True
        return False

    def set_step_reference(self, index: int, reference: str) -> bool:
        with self.ctl.guard("demo"):
            self.ctl.teacher.set_reference(index, reference)
            self.ctl.emit(Topic.DEMO)
            return True
        return False

    def cancel_demo(self) -> None:
        self.pending = None
        self.ctl.teacher.cancel()
        self.ctl.say("demo", "Demonstration cancelled")
        self.ctl.emit(Topic.DEMO)

    def finish_demo(self, accept: bool = False) -> bool:
        """Detect the scene after (O2), check it against what was carried, infer the conditions,
        store and open the new action (a job).

        When something moved that the program did not carry (or the carried object rests on
        nothing), nothing is stored: the message says which objects and :attr:`pending` holds the
        verdict until the user presses "Accept anyway" (``accept``: learn from what the carried
        objects did, the disturbed ones as they were before) or "Redo from the last pose"."""
        with self.ctl.guard("demo", locked=False):
            demo = self.ctl.teacher.demo
            if demo is None:
                raise IroproInputError("Press 'Start demonstration' first")
            if accept and self.pending is not None:
                after, verdict = self.pending
            else:
                after = self.ctl.teacher.world.detect()
                verdict = review(demo.before, after, demo.recorder.program.steps)
                with self.ctl.lock:
                    self.ctl.detected = after
                self.ctl.emit(Topic.DETECTED)
            if not verdict.ok and not accept:
                self.pending = (after, verdict)
                text = (
                    f"Not saved yet: {verdict.words()} Press 'Redo from the last pose' (put it back by hand first), "
                    "or 'Accept anyway' to learn only what you carried."
                )
                self.ctl.say("demo", text)
                note_refusal(text)  # the status line says it too, not "not done (see the message)"
                self.ctl.emit(Topic.DEMO)
                return False
            if verdict.disturbed:
                after = ignoring(demo.before, after, [d.name for d in verdict.disturbed], verdict.carried)
            self.pending = None
            action = self.ctl.teacher.finish(after=after)
            self.name, self.undo_stack = action.name, []
            self.ctl.say(
                "demo",
                f"Robot learned the action {action.schema.signature()}: {action_sentence(action.schema)}. "
                "Check its conditions in '3. Conditions'.",
            )
            self.ctl.emit(Topic.DEMO, Topic.ACTIONS, Topic.EDITOR)
            return True
        self.ctl.emit(Topic.DEMO)
        return False

    def redo_from_last_pose(self) -> bool:
        """Drop what was recorded after the last saved pose and move the arm back to it (a job):
        the user puts a knocked object back, shows the rest again and presses Finish."""
        from iropro_baxter.core.poses import target_pose

        with self.ctl.guard("demo", locked=False):
            demo = self.ctl.teacher.demo
            poses = self.pose_steps()
            if demo is None or not poses:
                raise IroproInputError("There is no saved pose to go back to: press 'Start demonstration' again")
            last = poses[-1]
            for i in range(len(demo.recorder.program.steps) - 1, last, -1):
                self.ctl.teacher.delete_step(i)
            self.pending = None
            pose = target_pose(demo.recorder.program.steps, last, demo.before.landmarks)
            if not self.assist.to_pose(pose, 3, "going back to the last saved pose"):
                return False  # its message says why
            self.ctl.say(
                "demo",
                f"Back at step {last + 1} ({self.step_words()[last]}). Put anything knocked back where it was, "
                "show the rest again and press Finish.",
            )
            self.ctl.emit(Topic.DEMO)
            return True
        return False

    def replay(self, binding: Mapping[str, str]) -> bool:
        """Run the open action on the chosen objects (a job)."""
        with self.ctl.guard("demo", locked=False):
            if self.name is None:
                raise IroproInputError("Open an action to replay it")
            self.ctl.say("demo", f"Replaying action {self.name}")
            self.ctl.teacher.execute_action(self.ctl.need_domain(), self.name, dict(binding))
            self.ctl.say("demo", f"Replayed {self.name}")
            return True
        return False

    def binding_choices(self, param: str) -> list[str]:
        """Detected objects that fit the parameter's type (for replay)."""
        a, det = self.action(), self.ctl.detected
        if a is None or det is None or self.ctl.domain is None:
            return []
        types = self.ctl.library.domain(self.ctl.domain).types
        want = next((p.type for p in a.schema.parameters if p.name == param), None)
        return [o for o, t in sorted(det.state.objects.items()) if want and types.is_a(t, want)]

    def pose_steps(self) -> list[int]:
        demo = self.ctl.teacher.demo
        return [i for i, s in enumerate(demo.recorder.program.steps) if isinstance(s, PoseKeyframe)] if demo else []

    # ------------------------------------------------------------ edits (quick, undoable)
    def _edit(self, area: str, fn: Callable[[TaughtAction], TaughtAction], done: str) -> bool:
        with self.ctl.guard(area):
            if self.name is None:
                raise IroproInputError("Open an action first")
            before = self.ctl.library.action(self.ctl.need_domain(), self.name)
            after = self.ctl.library.edit_action(self.ctl.domain, self.name, fn)  # type: ignore[arg-type]
            self.undo_stack = (self.undo_stack + [before])[-UNDO_DEPTH:]
            self.name = after.name
            self.ctl.say(area, done)
            self.ctl.emit(Topic.EDITOR, Topic.ACTIONS)
            return True
        return False

    def _domain_model(self):  # type: ignore[no-untyped-def]
        d = self.ctl.library.domain(self.ctl.need_domain())
        return d.types, d.predicates

    def change_type(self, param: str, new_type: str) -> bool:
        types, preds = self._domain_model()
        return self._edit(
            "editor",
            lambda a: edits.change_type(a, param, new_type, types, preds),
            f"{param} is now a {new_type.upper()}",
        )

    def rename(self, new: str) -> bool:
        existing = [a.name for a in self.ctl.actions() if a.name != self.name]
        return self._edit("editor", lambda a: edits.rename_action(a, new.strip(), existing), f"Renamed to {new}")

    def rename_parameter(self, old: str, new: str) -> bool:
        types, preds = self._domain_model()
        return self._edit(
            "editor",
            lambda a: edits.rename_parameter(a, old, new.strip(), types, preds),
            f"Parameter {old} is now {new}",
        )

    def conditions(self, where: str) -> list[Literal]:
        a = self.action()
        if a is None:
            return []
        lits = a.schema.preconditions if where == "precondition" else edits.effect_literals(a.schema)
        return sorted(lits, key=lambda l: (l.atom.predicate != "on", l.english()))

    def add_condition(self, where: str, element1: str, negated: bool, predicate: str, element2: str = "") -> bool:
        """The add-row widget: element · not · predicate · element (validated with iRoPro's texts)."""
        types, preds = self._domain_model()
        a = self.action()
        if a is None:
            self.ctl.say("conditions", "Open an action first")
            return False
        try:
            sig = preds.get(predicate)
            args = [element1] + ([element2] if sig is not None and sig.arity == 2 else [])
            lit = edits.make_literal(predicate, args, not negated, a.schema, preds)
        except edits.EditError as e:
            self.ctl.say("conditions", str(e))
            return False
        return self._edit(
            "conditions", lambda x: edits.add_literal(x, where, lit, types, preds), f"Added {where}: {lit.english()}"
        )

    def remove_condition(self, where: str, index: int) -> bool:
        lits = self.conditions(where)
        if not 0 <= index < len(lits):
            self.ctl.say("conditions", f"There is no {where} {index + 1}")
            return False
        lit = lits[index]
        types, preds = self._domain_model()
        return self._edit(
            "conditions",
            lambda x: edits.remove_literal(x, where, lit, types, preds),
            f"Removed {where}: {lit.english()}",
        )

    def undo(self) -> bool:
        """Put back the version before the last edit (also undoes a rename)."""
        with self.ctl.guard("editor"):
            if not self.undo_stack or self.name is None:
                raise IroproInputError("Nothing to undo")
            prev = self.undo_stack.pop()
            self.ctl.library.edit_action(self.ctl.need_domain(), self.name, lambda _a: prev)
            self.name = prev.name
            self.ctl.say("editor", "Undone")
            self.ctl.emit(Topic.EDITOR, Topic.ACTIONS)
            return True
        return False
