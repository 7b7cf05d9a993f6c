"""The teaching API used by the GUI, a CLI and the tests.

One :class:`Teacher` ties the library, the robot and a world source together. On a robot or in
the simulator, :mod:`iropro_baxter.compose` builds it (and the planner, the executors and the
perception client) with the ROS parts plugged in:

>>> stack = compose.ros_stack("iropro.db")                     # needs rospy.init_node first
>>> t = stack.teacher                                          # or Teacher(library, robot_io, world)
>>> t.begin_demonstration("house", "move-base", arm="right")   # detects O1
>>> t.gripper(close=False); ...move the arm...; t.save_pose(); t.gripper(close=True)
>>> ...move...; t.save_pose(); t.gripper(close=False)
>>> action = t.finish()                                        # detects O2, infers, stores
>>> t.execute_action("house", "move-base", {"obj": "base1", "from": "posB", "to": "posM"})

Why ports (:mod:`iropro_baxter.core.ports`): the robot (:class:`RobotIO`) and the world source
(:class:`WorldSource`: perception on a robot, the test bed's ground truth or a fake in tests) are
interchangeable, so the teaching code path is the same in tests, in the simulator and on the robot.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Callable, Mapping, Optional

from .core.actions.inference import infer_action
from .core.actions.program import PoseKeyframe, ProgramError, TaughtAction
from .core.errors import IroproError, IroproInputError
from .core.library.recordings import new_recording_path
from .core.library.store import Library, LibraryError
from .core.names import NameError_, check_name
from .core.ports import DemoRecorder, DemoRecording, RobotIO, WorldSource
from .core.world import Perceived, WorldError
from .execution.program_executor import ExecutionError, ProgramExecutor
from .teaching.recorder import Recorder
from .teaching.review import review

log = logging.getLogger(__name__)


class TeachingError(IroproInputError, RuntimeError):
    """A teaching request is not possible now; the message says what to do instead."""


@dataclass
class Demonstration:
    """A demonstration in progress: its target domain and name, O1, the keyframe recorder and
    the recording of the robot side (a rosbag on ROS; None without a :class:`DemoRecorder`)."""

    domain: str
    name: str
    before: Perceived
    recorder: Recorder
    recording: Optional[DemoRecording] = None


class Teacher:
    """Demonstrate, infer, store and execute actions (one demonstration at a time).

    ``executor`` runs the taught programs; pass the one the plan executor uses too (as
    :func:`iropro_baxter.compose.build_stack` does), so that one STOP halts whichever runs. Without
    it the Teacher runs programs with a :class:`ProgramExecutor` of its own over ``robot_io``.

    ``bags``: records every demonstration (a rosbag beside the library, attached to the action:
    ``library.recordings(domain, name)``); :func:`iropro_baxter.compose.ros_stack` gives one.
    """

    def __init__(
        self,
        library: Library,
        robot_io: RobotIO,
        world_source: WorldSource,
        executor: Optional[ProgramExecutor] = None,
        bags: Optional[DemoRecorder] = None,
    ) -> None:
        self.library, self.io, self.world = library, robot_io, world_source
        self.executor = executor or ProgramExecutor(robot_io)
        self.bags = bags
        self.demo: Optional[Demonstration] = None

    # ------------------------------------------------------------ demonstration
    def begin_demonstration(self, domain: str, name: str, arm: str) -> Perceived:
        """Check the name, detect the world before (O1), start recording. Returns O1."""
        if self.demo is not None:
            raise TeachingError(f"a demonstration of {self.demo.name!r} is in progress; finish or cancel it first")
        try:
            check_name(name, "action name")
        except NameError_ as e:
            raise TeachingError(str(e)) from None
        if arm not in ("left", "right"):
            raise TeachingError(f"arm: {arm!r}; use 'left' or 'right'")
        existing = [a.name.lower() for a in self.library.actions(domain)]  # also checks the domain exists
        if name.lower() in existing:
            raise TeachingError(f"{name} already exists. Please choose a different name.")
        will_move = getattr(self.world, "will_move", None)  # the other arm out of this one's way
        if will_move is not None:
            will_move(arm)
        before = self.world.detect()
        if not any(lm.type != "position" for lm in before.landmarks.values()):  # positions are always there
            raise TeachingError("No objects detected: put the objects on the table and detect again")
        recording = None
        if self.bags is not None:
            path = new_recording_path(self.library.path, domain, name)
            try:
                recording = self.bags.start(str(path), arm, before)
            except (OSError, IroproError) as e:
                raise TeachingError(
                    f"the demonstration cannot be recorded to {path}: {e}; free disk space or make "
                    f"{path.parent} writable, then start again"
                ) from None
        self.demo = Demonstration(domain, name, before, Recorder(self.io, arm, before.landmarks), recording)
        return before

    def _recorder(self) -> Recorder:
        if self.demo is None:
            raise TeachingError("no demonstration in progress; call begin_demonstration first")
        return self.demo.recorder

    def save_pose(self, reference: Optional[str] = None) -> PoseKeyframe:
        """Save the gripper pose: relative to the nearest landmark (None), the base, or a landmark."""
        try:
            return self._recorder().save_pose(reference)
        except ProgramError as e:
            raise TeachingError(str(e)) from None

    def set_reference(self, index: int, reference: str) -> PoseKeyframe:
        try:
            return self._recorder().set_reference(index, reference)
        except ProgramError as e:
            raise TeachingError(str(e)) from None

    def gripper(self, close: bool) -> bool:
        """Open/close now and record it; returns whether something is held after a close."""
        return self._recorder().gripper(close)

    def save_joints(self, duration: float = 3.0) -> None:
        self._recorder().save_joints(duration)

    def delete_step(self, index: int) -> None:
        try:
            self._recorder().delete_step(index)
        except ProgramError as e:
            raise TeachingError(str(e)) from None

    def cancel(self) -> None:
        """End the demonstration without saving anything (its recording is deleted)."""
        demo, self.demo = self.demo, None
        if demo is not None and demo.recording is not None:
            try:
                demo.recording.discard()
            except (OSError, IroproError) as e:  # a cancel must always work
                log.warning("could not delete the cancelled demonstration's recording: %s", e)

    def finish(self, after: Optional[Perceived] = None) -> TaughtAction:
        """Detect the world after (O2), infer the schema, store the action; the demo ends only on success.

        ``after``: an O2 the caller detected (and reviewed) already, e.g. the GUI's check for objects
        moved by accident (:func:`iropro_baxter.teaching.review.review`)."""
        demo = self.demo
        if demo is None:
            raise TeachingError("no demonstration in progress; call begin_demonstration first")
        program = demo.recorder.program
        if not any(isinstance(s, PoseKeyframe) for s in program.steps):
            raise TeachingError("the demonstration has no saved pose; move the arm and press 'Save pose'")
        after = after if after is not None else self.world.detect()
        d = self.library.domain(demo.domain)
        try:
            action = infer_action(demo.name, demo.before.state, after.state, d.types, program)
            self.library.save_action(demo.domain, action)
        except (WorldError, ValueError) as e:
            unknown = sorted(n for n, lm in after.landmarks.items() if lm.type == "unknown")
            hint = (
                (
                    f"; perception saw {', '.join(unknown)} as 'unknown' (no object type fits its size): was an "
                    "object knocked over or left in the gripper? Put it back and demonstrate again"
                )
                if unknown
                else ""
            )
            knocked = [x.text for x in review(demo.before, after, program.steps).disturbed if x.name not in unknown]
            if knocked:
                hint += f"; not carried but changed: {' '.join(knocked)} Put it back and demonstrate again"
            raise TeachingError(f"the action was not saved: {e}{hint}") from None
        self.demo = None
        if demo.recording is not None:
            self._attach_recording(demo, after)
        return action

    def _attach_recording(self, demo: Demonstration, after: Perceived) -> None:
        """Close the demonstration's bag with O2 and attach it to the saved action. The action is
        saved already: a recording that fails here is logged, never a lost demonstration."""
        assert demo.recording is not None
        try:
            path = demo.recording.finish(after)
            self.library.add_recording(demo.domain, demo.name, path)
        except (OSError, IroproError) as e:
            log.warning("the action %s was saved, but its recording was not: %s", demo.name, e)

    # ----------------------------------------------------------------- execution
    def execute_action(
        self,
        domain: str,
        action: str,
        binding: Mapping[str, str],
        world: Optional[Perceived] = None,
        check_preconditions: bool = True,
        on_step: Optional[Callable[[int, str], None]] = None,
    ) -> Perceived:
        """Run an action's program with parameters bound to detected objects; returns the scene used.

        With ``check_preconditions`` the grounded preconditions must hold in the detected state
        (the error lists the unmet ones in plain words), so the robot never starts an action that
        the planner would not have chosen.
        """
        try:
            taught = self.library.action(domain, action)
            ground = taught.schema.ground(dict(binding))
        except (LibraryError, WorldError) as e:
            raise ExecutionError(0, str(e)) from None
        scene = world or self.world.detect()
        missing = [o for o in ground.args if o not in scene.state.objects]
        if missing:
            raise ExecutionError(
                0,
                f"landmark missing: {missing} not detected; seen {sorted(scene.state.objects)}. "
                "Put the object back on the table and detect again, or bind a detected object",
            )
        if check_preconditions:
            unmet = ground.unmet(scene.state)
            if unmet:
                raise ExecutionError(
                    0,
                    f"{ground} cannot run now; these conditions do not hold: "
                    + "; ".join(l.english() for l in unmet)
                    + ". Detect the scene again or bind other objects",
                )
        self.executor.run(taught.program, scene.landmarks, dict(binding), on_step)
        return scene

    def stop(self) -> None:
        """Cancel a running execution at the next motion boundary (the arm holds)."""
        self.executor.stop()


__all__ = ["Teacher", "WorldSource", "TeachingError", "Demonstration", "ExecutionError"]
