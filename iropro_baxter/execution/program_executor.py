"""Execute a keyframe program for a binding of its landmarks to perceived landmarks.

For each pose keyframe: ``T_base_ee = T_base_landmark · T_landmark_ee`` with the landmark bound at
run time (frames are landmarks' top faces; place poses add the held object's height, see
:func:`~iropro_baxter.core.poses.target_pose`), IK through the robot port seeded with the
demonstrated joints (so the arm takes the demonstrated configuration), over the turns the
gripped object's symmetry allows. Then every motion of the program is planned through the
:class:`~iropro_baxter.core.ports.MotionPort` (:mod:`~iropro_baxter.execution.program_motions`:
collision-free transits to the approach points, straight approach and retreat lines that alone
may touch the object grasped or placed on, the load attached to the gripper while carried) and
only then executed, each motion streamed as one trajectory
(:meth:`~iropro_baxter.core.ports.RobotIO.follow_trajectory`).

So a missing landmark, an unreachable pose or a blocked path fails before the arm moves, with
the keyframe and the obstacle named ("keyframe 4 (move to to): the path to the approach to posB
is blocked by cube2 on posM ...; nothing was moved"). :meth:`ProgramExecutor.stop` halts the arm
at once when the IO can (the stream checks it every 10 ms), and a flag stops the program between
motions either way; the arm then holds where it is.

All pose maths is in :mod:`iropro_baxter.core.poses`; this module is the control flow over the
ports only.
"""

from __future__ import annotations

import threading
from typing import AbstractSet, Callable, Mapping, Optional

from ..core.actions.program import BASE, GripperStep, PoseKeyframe, Program, ProgramError
from ..core.errors import Cancelled as StoppedByUser
from ..core.errors import IroproError, IroproExecutionError, IroproRobotError
from ..core.geometry import Pose
from ..core.moves import (
    PRECISE,
    UncheckedMotion,
    approach_candidates,
    free_approach,
    gripper_kind,
    halt_arm,
    line_joints,
    resume_arm,
    settle_arm,
)
from ..core.planning_scene import PlanningScene
from ..core.ports import MotionPort, RobotIO
from ..core.poses import (
    grip_candidates,
    grip_turns,
    largest_joint_step,
    pivot_of,
    raised,
    target_pose,
)
from ..core.world import Landmark
from .program_motions import Grip, Move, Op, PlanningFailed, Start, Target, plan_program, predict_grip
from .view_end import Hides, end_clear_of_view

#: m back along the tool axis (a grasp) or above (a release) a grasp point is approached from.
APPROACH_HEIGHT = 0.10
#: Extra depths (m) a suction cup is pressed to when it does not seal at the demonstrated pose.
SUCTION_PRESS = (0.004, 0.008)

_Target = Target  # the name the tests knew


class ExecutionError(IroproExecutionError, RuntimeError):
    """A keyframe could not be executed; ``keyframe`` is 1-based (0: before the first)."""

    def __init__(self, keyframe: int, cause: str, step: str = "") -> None:
        where = f"keyframe {keyframe}" + (f" ({step})" if step else "") if keyframe else "program"
        super().__init__(f"{where}: {cause}")
        self.keyframe, self.cause = keyframe, cause


class StepCancelled(ExecutionError, StoppedByUser):
    """Stopped by :meth:`ProgramExecutor.stop`; the arm holds its position. The program
    executor's form of :class:`iropro_baxter.core.errors.Cancelled` (it also carries the
    keyframe), so ``except core.errors.Cancelled`` (the GUI's job runner) catches it too."""


class ProgramExecutor:
    """Runs programs on one :class:`RobotIO`, planning through ``motion``; one program at a time.

    ``motion`` None: :class:`~iropro_baxter.core.moves.UncheckedMotion` (kinematic fakes only:
    :mod:`iropro_baxter.compose` always gives the product the collision-checked port).
    ``hides``: the camera's rule for an arm left in place (``ClearViewWorld.hides``); with it a
    program is planned to end out of the camera's way when it can (:mod:`.view_end`).
    ``ended_clear`` counts the programs whose end was moved so (tests, logs).
    """

    def __init__(
        self,
        io: RobotIO,
        approach: float = APPROACH_HEIGHT,
        timeout: float = 15.0,
        motion: Optional[MotionPort] = None,
        hides: Optional[Hides] = None,
    ) -> None:
        self.io, self.approach, self.timeout = io, approach, timeout
        self.motion: MotionPort = motion if motion is not None else UncheckedMotion(getattr(io, "speed_ratio", 0.3))
        self.hides = hides
        self.ended_clear = 0
        self._stop = threading.Event()

    def stop(self) -> None:
        """Request cancellation: an IO that can ``halt`` holds the arm at once, even mid-move (the
        SDK client's halt); otherwise it takes effect at the next motion boundary."""
        self._stop.set()
        arm = getattr(self, "_arm", None)
        if arm is not None:
            halt_arm(self.io, arm)

    # ---------------------------------------------------------------- planning
    def resolve(
        self, program: Program, landmarks: Mapping[str, Landmark], binding: Optional[Mapping[str, str]] = None
    ) -> dict[str, Landmark]:
        """Program reference → landmark; ``binding`` maps references (parameters) to landmark names."""
        binding = binding or {}
        out: dict[str, Landmark] = {}
        for i, s in enumerate(program.steps):
            if not isinstance(s, PoseKeyframe) or s.reference == BASE or s.reference in out:
                continue
            name = binding.get(s.reference, s.reference)
            lm = landmarks.get(name)
            if lm is None:
                raise ExecutionError(
                    i + 1,
                    f"landmark missing: {s.reference!r} is bound to {name!r}, which is "
                    f"not in the scene (seen: {sorted(landmarks) or 'nothing'}); detect the "
                    "scene again or bind another landmark",
                    s.describe(),
                )
            out[s.reference] = lm
        return out

    def plan(
        self,
        program: Program,
        frames: Mapping[str, Landmark],
        scene: Optional[PlanningScene] = None,
        avoid: Optional[Mapping[int, AbstractSet[int]]] = None,
        reference: Optional[Mapping[str, float]] = None,
    ) -> dict[int, Target]:
        """IK for every pose keyframe (and its approach point), seeded with the demonstrated joints;
        ``scene``: where approach points are checked (see :meth:`_approach_point`).

        Each keyframe takes the equivalent grip that moves the joints least from the one before
        (the first from ``reference``, default where the arm is), leaving out the grips
        ``avoid`` lists for its step index (see :meth:`plan_with_grips`)."""
        targets: dict[int, Target] = {}
        steps = program.steps
        avoid = avoid or {}
        if reference is None:
            reference = self.io.joint_angles(program.arm)  # the wrist turns as little as it can from here
        for i, s in enumerate(steps):
            if not isinstance(s, PoseKeyframe):
                continue
            try:
                pose = target_pose(steps, i, frames)
            except ProgramError as e:
                raise ExecutionError(i + 1, f"landmark missing: {e}", s.describe()) from None
            grips = self._grips(
                program.arm,
                pose,
                s.seed or None,
                reference,
                grip_turns(steps, i, frames),
                pivot_of(s.reference, frames),
            )
            options = [g for g in grips if g[0] not in avoid.get(i, ())]
            if not options:
                raise ExecutionError(
                    i + 1,
                    f"no IK solution: the {program.arm} arm cannot reach "
                    f"{tuple(round(float(c), 3) for c in pose[0])}; move the object closer to the "
                    "robot or teach the pose again",
                    s.describe(),
                )
            grip, pose, sol = options[0]
            reference = sol
            above = None
            grasp_point = i + 1 < len(steps) and isinstance(steps[i + 1], GripperStep)
            if grasp_point and s.reference != BASE and self.approach > 0:
                above = self._approach_point(program.arm, i + 1, s.describe(), pose, sol, steps[i + 1].close, scene)  # type: ignore[union-attr]
            targets[i] = Target(pose, sol, above, grip, len(options) - 1)
        return targets

    def _approach_point(
        self,
        arm: str,
        k: int,
        what: str,
        pose: Pose,
        sol: Mapping[str, float],
        closes: bool,
        scene: Optional[PlanningScene],
    ) -> tuple[Pose, dict[str, float]]:
        """The approach point of a grasp point and its joints: the first of
        :func:`~iropro_baxter.core.moves.approach_candidates` (a release from ``approach`` above,
        a grasp along the tool axis, nearer when the arm is not free that far back, a side grasp
        also diagonally from above) where the arm is free in ``scene``. When none is free, the
        first solved (its transit then names the obstacle)."""
        found = free_approach(self.io, self.motion, arm, approach_candidates(pose, self.approach, closes), sol, scene)
        if found is None:
            raise ExecutionError(
                k,
                f"no IK solution for the approach point {self.approach:.2f} m from "
                f"{tuple(round(float(c), 3) for c in pose[0])}",
                what,
            )
        return found[0], found[1]

    def _grips(
        self,
        arm: str,
        pose: Pose,
        seed: Optional[Mapping[str, float]],
        reference: Mapping[str, float],
        turns: tuple[float, ...],
        pivot: tuple[float, float],
    ) -> list[tuple[int, Pose, dict[str, float]]]:
        """IK for ``pose`` turned about the vertical through ``pivot`` by each of ``turns``: the
        solved grips as (index in :func:`~iropro_baxter.core.poses.grip_candidates`, pose, joints),
        the one that moves the joints least from ``reference`` first (on a tie, the earlier turn).

        The turns are the symmetries of the object gripped (see :func:`~iropro_baxter.core.poses.grip_turns`): a CUBE gripped
        from any of its four sides, a box or ROOF from either of two, is gripped the same way.
        Without this choice a perceived yaw near ±90° from the demonstration makes the wrist turn
        most of a revolution (past its limit it unwinds the long way round, sweeping the arm
        through the scene), and a side grasp would have to come from wherever the CUBE's frame
        happens to point. The others are what :meth:`plan_with_grips` falls back to.
        """
        solved: list[tuple[float, int, Pose, dict[str, float]]] = []
        for j, c in enumerate(grip_candidates(pose, turns, pivot)):  # a side grasp: only from the robot's side
            sol = self.io.solve_ik(arm, c, seed)  # far from the demonstration the IO falls back to its own seeds
            if sol is not None:
                solved.append((largest_joint_step(reference, sol)[1], j, c, sol))
        out: list[tuple[int, Pose, dict[str, float]]] = []
        while solved:  # cheapest first; a later turn wins only when cheaper by more than 1e-6 rad
            best = solved[0]
            for g in solved[1:]:
                if g[0] < best[0] - 1e-6:
                    best = g
            solved.remove(best)
            out.append((best[1], best[2], best[3]))
        return out

    # --------------------------------------------------------------- execution
    def run(
        self,
        program: Program,
        landmarks: Mapping[str, Landmark],
        binding: Optional[Mapping[str, str]] = None,
        on_step: Optional[Callable[[int, str], None]] = None,
    ) -> None:
        """Execute ``program``; raises :class:`ExecutionError` (or :class:`StepCancelled`)."""
        self._stop.clear()
        self._arm = program.arm
        resume_arm(self.io, program.arm)  # a previous stop halted this arm
        program.validate()
        bound = dict(binding or {})
        frames = self.resolve(program, landmarks, bound)
        try:
            scene = self.motion.scene(landmarks)
        except IroproError as e:
            raise ExecutionError(0, f"the planning scene could not be built: {e}; nothing was moved") from e
        targets, ops = self.plan_with_grips(program, frames, bound, scene, landmarks)
        self._execute(program, targets, bound, ops, on_step)

    def plan_with_grips(
        self,
        program: Program,
        frames: Mapping[str, Landmark],
        binding: Mapping[str, str],
        scene: Optional[PlanningScene],
        landmarks: Optional[Mapping[str, Landmark]] = None,
    ) -> tuple[dict[int, Target], list[Op]]:
        """Every motion of ``program``, planned with the cheapest equivalent grips, else with others;
        with ``landmarks`` (the detection it runs on) and :attr:`hides`, ending out of the
        camera's way when it can (:func:`~iropro_baxter.execution.view_end.end_clear_of_view`).

        A grip half a turn from the cheapest (a ROOF's, a box's; a CUBE's quarter turns) grips the
        object the same way, but its fingers and wrist are elsewhere: next to another object one
        may be blocked where the other is free. So when a motion of a keyframe's grip cannot be
        planned (its transit, approach line or retreat), that grip is ruled out for that keyframe
        and the whole program is planned again with the next cheapest (the later keyframes
        choose again from it), until one plan succeeds or that keyframe has no grip left. Then
        the error is the first failure: the preferred grip's obstacle. Deterministic: the order
        is the joint cost from where the arm is, never a time budget.
        """
        reference = self.io.joint_angles(program.arm)
        avoid: dict[int, set[int]] = {}
        first: Optional[PlanningFailed] = None
        tried = 0
        while True:
            try:
                targets = self.plan(program, frames, scene, avoid, reference)
            except ExecutionError:
                if first is None:
                    raise
                break  # another grip has no IK (say, at its approach point): the first failure stands
            try:
                ops = plan_program(
                    self.io, self.motion, program, targets, binding, Start(0, reference, scene), self.approach
                )
            except PlanningFailed as e:
                first = first or e
                t = targets.get(e.grip) if e.grip is not None else None
                if t is None or t.spare == 0:
                    break
                avoid.setdefault(e.grip, set()).add(t.grip)
                tried += 1
                continue
            if landmarks is None or self.hides is None:
                return targets, ops
            start = Start(0, reference, scene)
            alt, alt_ops, changed = end_clear_of_view(
                self.io, self.motion, self.approach, program, targets, ops, landmarks, binding, start, self.hides
            )
            self.ended_clear += changed
            return alt, alt_ops
        assert first is not None
        also = f"; the {tried} other equivalent grip{'s' if tried > 1 else ''} tried failed too" if tried else ""
        raise ExecutionError(first.keyframe, first.cause + also + "; nothing was moved", first.what) from first

    def plan_motions(
        self, program: Program, targets: Mapping[int, Target], binding: Mapping[str, str], start: Start, moved: bool
    ) -> list[Op]:
        """The motions of ``program`` from ``start`` (mid-program: after a grasp, from where the arm
        is), as :class:`ExecutionError` naming the keyframe when one cannot be planned."""
        try:
            return plan_program(self.io, self.motion, program, targets, binding, start, self.approach)
        except PlanningFailed as e:
            tail = "; the arm holds where it is" if moved else "; nothing was moved"
            raise ExecutionError(e.keyframe, e.cause + tail, e.what) from e

    def _execute(
        self,
        program: Program,
        targets: Mapping[int, Target],
        binding: Mapping[str, str],
        ops: list[Op],
        on_step: Optional[Callable[[int, str], None]],
    ) -> None:
        arm, steps = program.arm, program.steps
        told = 0
        i = 0
        while i < len(ops):
            op = ops[i]
            self._check(arm, op.step)
            while on_step and told < min(op.step, len(steps)):
                told += 1
                on_step(told, steps[told - 1].describe())
            if isinstance(op, Move):
                self._follow(arm, op)
            else:
                s = steps[op.index]
                if op.index > 0 and isinstance(steps[op.index - 1], PoseKeyframe):
                    settle_arm(self.io, arm)  # grasp or let go where the arm is, not a few mm into its swing
                holding = self.io.gripper(arm, op.close)
                if op.close and not holding and op.pose is not None:
                    rest = self._press_for_suction(program, targets, binding, op)
                    if rest is not None:
                        ops = ops[: i + 1] + rest
                        holding = True
                if op.close and not holding:
                    raise ExecutionError(
                        op.step,
                        "the gripper missed: nothing is held after closing (is the object "
                        "where perception saw it, and does this gripper suit it?)",
                        s.describe(),
                    )
            i += 1

    def _press_for_suction(
        self, program: Program, targets: Mapping[int, Target], binding: Mapping[str, str], op: Grip
    ) -> Optional[list[Op]]:
        """A suction cup that did not seal is pressed down a few millimetres and tried again; on a
        seal, the rest of the program is planned again from there (None: still no seal).

        Perception's top-face height is off by a millimetre or two; a person demonstrating would
        press the cup onto the object. A claw gains nothing from this, so only suction does it.
        """
        arm = program.arm
        if gripper_kind(self.io, arm) != "suction" or op.pose is None:
            return None
        for dz in SUCTION_PRESS:
            lower = raised(op.pose, -dz)
            try:
                configs = line_joints(
                    self.io,
                    arm,
                    self.io.endpoint_pose(arm),
                    lower,
                    self.io.joint_angles(arm),
                    what="pressing the suction cup",
                )
                m = self.motion.line(arm, configs, op.scene, allow=op.allow, label="the suction press")
            except (IroproRobotError, ProgramError) as e:
                raise ExecutionError(op.step, f"{e}; the arm holds where it is", "press the suction cup") from e
            self._follow(arm, Move(op.step, "press the suction cup", m, PRECISE))
            if self.io.gripper(arm, True):
                q = self.io.joint_angles(arm)
                scene = predict_grip(self.motion, op.scene, arm, q, True, False, op.reference)
                start = Start(op.index + 1, q, scene, holding=True, retreat=(op.step, lower, q, op.allow))
                return self.plan_motions(program, targets, binding, start, moved=True)
        return None

    def _check(self, arm: str, k: int) -> None:
        if self._stop.is_set():
            self.io.hold(arm)
            raise StepCancelled(k, "stopped by the user; the arm holds its position")

    def _follow(self, arm: str, op: Move) -> None:
        try:
            self.io.follow_trajectory(arm, op.motion, self.timeout, op.threshold)
        except TimeoutError as e:
            if self._stop.is_set():  # halted mid-move by stop()
                raise StepCancelled(op.step, "stopped by the user; the arm holds its position") from None
            if getattr(e, "robot_lost", False):  # the robot is gone, not slow: say just that
                raise ExecutionError(op.step, str(e), op.what) from e
            raise ExecutionError(op.step, f"the arm did not arrive: {e}", op.what) from None
