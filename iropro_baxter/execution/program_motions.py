"""Every motion of a keyframe program, planned and collision-checked before the first one starts.

Why before: an unreachable or blocked motion must fail the step while the arm is still where it
was, not half-way through a pick (issue 15). The program executor hands over the keyframes' IK
solutions; this module turns them into the sequence the arm will follow, each motion planned
through the :class:`~iropro_baxter.core.ports.MotionPort` in the scene as it will be then:

* a **transit** (collision-free joint motion, no contact allowed) to each keyframe, or for a
  *grasp point* (a pose followed by a gripper step) to its approach point: the approach distance
  back along the tool axis for a grasp, above it for a release;
* the **approach line** from there to the keyframe and, after the gripper steps, the **retreat
  line** (straight up with the object, back along the tool axis without): straight Cartesian
  segments as IK waypoints ~1 cm apart. Only these two may touch the object being grasped (and
  what rests on it), the support it is taken from, or the support it is placed on;
* the **gripper steps** in between. A close at a grasp point attaches the grasped landmark (and
  its riders) to the gripper in the scene, a release sets them down
  (:mod:`iropro_baxter.core.carrying`), so the carry and the retreat are checked with the load.

The result is a list of :class:`Move` and :class:`Grip` operations; the executor runs them in
order. After a suction press (a close that did not seal, tried again lower) the rest is planned
again from where the arm is, with :func:`plan_program` and a :class:`Start` there.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping, Optional, Sequence, Union

from ..core.actions.program import BASE, GripperStep, JointKeyframe, PoseKeyframe, Program, ProgramError
from ..core.carrying import grasped_object, pick_up, put_down, riders, support_of
from ..core.errors import IroproRobotError
from ..core.geometry import Pose
from ..core.moves import PRECISE, line_joints, retreat_paths
from ..core.planning_scene import PlanningScene
from ..core.ports import ArmTrajectory, Joints, MotionPort, RobotIO

#: rad: arrival tolerance at a point that is not a keyframe (an approach point): the SDK's 0.5°.
PASSING = 0.008726646


class PlanningFailed(IroproRobotError):
    """No checked motion for keyframe ``keyframe`` (1-based); ``cause`` says why (names the obstacle).

    ``grip``: the step index (0-based) of the pose keyframe whose chosen grip the failed motion
    belongs to (the transit to it or to its approach point, its approach line, its retreat), so
    the executor can plan again with another equivalent grip there; None when no grip choice
    led to it."""

    def __init__(self, keyframe: int, cause: str, what: str, grip: Optional[int] = None) -> None:
        super().__init__(cause)
        self.keyframe, self.cause, self.what, self.grip = keyframe, cause, what, grip


@dataclass(frozen=True)
class Move:
    """Stream ``motion`` during step ``step`` (1-based); arrive within ``threshold`` rad."""

    step: int
    what: str
    motion: ArmTrajectory
    threshold: float = PASSING


@dataclass(frozen=True)
class Grip:
    """Gripper step ``index`` (0-based); ``scene`` is the predicted scene before it, ``allow``
    what its grasp point's lines may touch, ``pose``/``joints`` where it happens (``pose`` None:
    not at a grasp point), ``reference`` the landmark its keyframe is relative to."""

    step: int
    index: int
    close: bool
    scene: Optional[PlanningScene]
    allow: tuple[str, ...] = ()
    pose: Optional[Pose] = None
    joints: Optional[Joints] = None
    reference: Optional[str] = None


Op = Union[Move, Grip]


@dataclass(frozen=True)
class Target:
    """A pose keyframe solved: the pose, its joints and, for a grasp point, the approach point.

    ``grip``: which of the equivalent grips (:func:`~iropro_baxter.core.poses.grip_candidates`,
    by index) it is; ``spare``: how many other equivalent grips IK solved that were not tried yet
    (cheaper ones first), what the executor falls back to when this one's motions are blocked."""

    pose: Pose
    joints: dict[str, float]
    above: Optional[tuple[Pose, dict[str, float]]]
    grip: int = 0
    spare: int = 0


@dataclass
class Start:
    """Where planning starts: step index, the arm's joints, the scene, what is held, and a grasp
    point still to be left (its keyframe number, pose, joints and allowed contacts)."""

    index: int
    joints: Joints
    scene: Optional[PlanningScene]
    holding: bool = False
    retreat: Optional[tuple[int, Pose, Joints, tuple[str, ...]]] = None
    ops: list[Op] = field(default_factory=list)


def bound_name(program: Program, index: int, binding: Mapping[str, str]) -> Optional[str]:
    """The landmark name pose ``index``'s reference is bound to (None: the base frame)."""
    s = program.steps[index]
    if not isinstance(s, PoseKeyframe) or s.reference == BASE:
        return None
    return binding.get(s.reference, s.reference)


def _label(program: Program, index: int, binding: Mapping[str, str], approach: bool) -> str:
    name = bound_name(program, index, binding)
    if name is None:
        return f"keyframe {index + 1}"
    return f"the approach to {name}" if approach else name


def contacts(
    scene: Optional[PlanningScene], arm: str, ee: Pose, reference: Optional[str], close: bool, holding: bool
) -> tuple[str, ...]:
    """What a grasp point's approach and retreat lines may touch: for a grasp, the grasped object,
    what rests on it and its support; for a release, the support it is put on (the held load is
    attached, never an obstacle)."""
    if scene is None:
        return ()
    if close or not holding:
        name = grasped_object(scene, ee[0], reference)
        if name is None:
            return (reference,) if reference is not None and reference in scene.names() else ()
        sup = support_of(scene, name)
        return tuple([name] + riders(scene, name) + ([sup] if sup else []))
    return (reference,) if reference is not None and reference in scene.names() else ()


def plan_program(
    io: RobotIO,
    motion: MotionPort,
    program: Program,
    targets: Mapping[int, Target],
    binding: Mapping[str, str],
    start: Start,
    approach: float,
) -> list[Op]:
    """The operations from ``start`` to the end of ``program`` (see the module docstring).
    Raises :class:`PlanningFailed` naming the keyframe and the obstacle; nothing has moved."""
    arm, steps = program.arm, program.steps
    st = replace(start, ops=list(start.ops))

    def transit(
        k: int, what: str, goal: Mapping[str, float], label: str, threshold: float, grip: Optional[int] = None
    ) -> None:
        try:
            m = motion.transit(arm, st.joints, goal, st.scene, label=label)
        except IroproRobotError as e:
            raise PlanningFailed(k, str(e), what, grip) from e
        st.ops.append(Move(k, what, m, threshold))
        st.joints = {**st.joints, **m.final()}

    def line(
        k: int,
        what: str,
        a: Pose,
        b: Pose,
        seed: Mapping[str, float],
        allow: Sequence[str],
        label: str,
        threshold: float,
        grip: Optional[int],
    ) -> None:
        try:
            configs = line_joints(io, arm, a, b, seed, what=f"the straight move to {label}")
            m = motion.line(arm, configs, st.scene, allow=allow, label=label)
        except (IroproRobotError, ProgramError) as e:
            raise PlanningFailed(k, str(e), what, grip) from e
        st.ops.append(Move(k, what, m, threshold))
        st.joints = dict(configs[-1])

    def leave(k_now: int) -> None:
        """The retreat (:func:`~iropro_baxter.core.moves.retreat_paths`): the first path whose
        lines are free and that ends free of everything (the gripper out of what it let go);
        else the first whose lines are free (what follows then names what it still touches)."""
        assert st.retreat is not None
        k, pose, joints, allow = st.retreat
        st.retreat = None
        label = f"the retreat from keyframe {k}"
        grip = k - 1 if isinstance(steps[k - 1], PoseKeyframe) else None  # after a suction press: none
        here, ops0 = dict(st.joints), list(st.ops)
        fallback: Optional[tuple[list[Op], Joints]] = None
        error: Optional[PlanningFailed] = None
        for path in retreat_paths(pose, approach, holding=st.holding):
            st.joints, st.ops = dict(here), list(ops0)
            try:
                start, seed = pose, joints
                for end in path:
                    line(k_now, "retreat", start, end, seed, allow, label, PASSING, grip)
                    start, seed = end, st.joints
            except PlanningFailed as e:
                error = error or e
                continue
            if motion.blocked_by(arm, st.joints, st.scene) is None:
                return
            fallback = fallback or (list(st.ops), dict(st.joints))
        if fallback is None:
            assert error is not None
            raise error
        st.ops, st.joints = fallback

    for i in range(st.index, len(steps)):
        s, k = steps[i], i + 1
        if not isinstance(s, GripperStep) and st.retreat is not None:
            leave(k)
        if isinstance(s, PoseKeyframe):
            t = targets[i]
            if t.above is None:
                transit(k, s.describe(), t.joints, _label(program, i, binding, False), PRECISE, i)
                continue
            nxt = steps[i + 1]
            assert isinstance(nxt, GripperStep)
            ref = bound_name(program, i, binding)
            allow = contacts(st.scene, arm, t.pose, ref, nxt.close, st.holding)
            transit(k, s.describe(), t.above[1], _label(program, i, binding, True), PASSING, i)
            line(k, s.describe(), t.above[0], t.pose, st.joints, allow, _label(program, i, binding, False), PRECISE, i)
            st.retreat = (k, t.pose, dict(st.joints), allow)
        elif isinstance(s, JointKeyframe):
            transit(k, s.describe(), dict(s.joints), f"keyframe {k}", PRECISE)
        elif isinstance(s, GripperStep):
            prev = i - 1 if i > 0 and isinstance(steps[i - 1], PoseKeyframe) else None
            ref = bound_name(program, prev, binding) if prev is not None else None
            pose = targets[prev].pose if prev is not None and prev in targets else None
            allow = st.retreat[3] if st.retreat is not None else ()
            st.ops.append(Grip(k, i, s.close, st.scene, allow, pose if st.retreat else None, dict(st.joints), ref))
            carried = [a.box.name for a in st.scene.held_by(arm)] if st.scene is not None else []
            st.scene = predict_grip(motion, st.scene, arm, st.joints, s.close, st.holding, ref)
            st.holding = s.close
            if not s.close and carried and st.retreat is not None:  # the retreat leaves what it let go
                k0, pose0, joints0, allow0 = st.retreat
                st.retreat = (k0, pose0, joints0, tuple(dict.fromkeys(allow0 + tuple(carried))))
    if st.retreat is not None:
        leave(len(steps))
    return st.ops


def predict_grip(
    motion: MotionPort,
    scene: Optional[PlanningScene],
    arm: str,
    joints: Mapping[str, float],
    close: bool,
    holding: bool,
    reference: Optional[str],
) -> Optional[PlanningScene]:
    """The scene after a gripper step at ``joints``: a close holds the referenced object (and its
    riders), a release sets down what was held on ``reference``."""
    if scene is None:
        return None
    ee = motion.endpoint(arm, joints)
    if close and not scene.held_by(arm):
        return pick_up(scene, arm, ee, reference)[0]
    if not close and scene.held_by(arm):
        return put_down(scene, arm, ee, reference)[0]
    return scene


__all__ = [
    "Move",
    "Grip",
    "Op",
    "Target",
    "Start",
    "PlanningFailed",
    "plan_program",
    "predict_grip",
    "contacts",
    "bound_name",
    "PASSING",
]
