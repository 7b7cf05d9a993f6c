"""The pose maths of taught programs and of their execution, in one place.

Why one module: recording (a pose relative to a landmark), execution (the pose in the base frame
with the bound landmarks, the approach point of a grasp, the turns under which a gripped object
looks the same) and the unit tests of both must agree on every convention. Before, the maths was
split over the program model, the executor and the geometry module, and a change in one was not
seen by the others. The executor (:mod:`iropro_baxter.execution.program_executor`) now only
decides *which* of these poses to move through and in what order.

Frames: a landmark's frame is its *top face* (its origin raised by half its height), so a grasp
shown on a short BASE grips a taller CUBE at its top; positions have no height (their origin).
``T_landmark_ee = inv(T_base_landmark) · T_base_ee`` at recording and
``T_base_ee = T_base_landmark' · T_landmark_ee`` at execution. A *place* pose (saved while
holding an object, relative to another landmark) is stored without the held object's height
(:meth:`Program.append <iropro_baxter.core.actions.program.Program.append>`); at execution the
*bound* held object's height is added back (:func:`target_pose`), so a taller object is released
just above the destination, not pushed into it.

Conventions as in :mod:`iropro_baxter.core.geometry`: a pose is (position xyz, quaternion xyzw)
in the robot's base frame unless a name says otherwise; joints are name → angle (rad).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Mapping, Optional, Sequence

from .actions.program import BASE, PoseKeyframe, ProgramError, Step, held_reference
from .geometry import Pose, Quat, back_along_tool, compose, inverse, slerp, tool_axis, top_down, turned_about_vertical
from .world import Landmark

#: iRoPro's ``distance_cutoff``: a landmark farther than this is not chosen automatically.
NEAREST_CUTOFF = 0.4

# ------------------------------------------------------------------ frames


def landmark_pose(lm: Landmark) -> Pose:
    """T_base_landmark: the landmark's top face (positions have no height: their origin)."""
    x, y, z = lm.position
    return ((x, y, z + lm.dims[2] / 2), tuple(lm.orientation))  # type: ignore[return-value]


def frame_pose(reference: str, landmarks: Mapping[str, Landmark]) -> Pose:
    """T_base_reference for a landmark name or ``base``; raises naming the missing landmark."""
    if reference == BASE:
        return ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    lm = landmarks.get(reference)
    if lm is None:
        raise ProgramError(f"landmark {reference!r} is not in the scene; seen: {sorted(landmarks) or 'nothing'}")
    return landmark_pose(lm)


def relative_pose(T_base_ee: Pose, reference: str, landmarks: Mapping[str, Landmark]) -> Pose:
    """T_reference_ee = inv(T_base_reference) · T_base_ee."""
    return compose(inverse(frame_pose(reference, landmarks)), T_base_ee)


def absolute_pose(step: PoseKeyframe, landmarks: Mapping[str, Landmark]) -> Pose:
    """T_base_ee = T_base_reference · T_reference_ee (the keyframe as stored, no held height)."""
    return compose(frame_pose(step.reference, landmarks), step.pose)


def nearest_landmark(
    position: Sequence[float], landmarks: Mapping[str, Landmark], cutoff: float = NEAREST_CUTOFF
) -> Optional[str]:
    """The landmark whose origin is closest (3D) to ``position`` if within ``cutoff``, else None.

    Ties go to the name that sorts first so recording is deterministic.
    """
    best: tuple[float, str] | None = None
    for name in sorted(landmarks):
        d = math.dist(position, landmarks[name].position)
        if d <= cutoff and (best is None or d < best[0]):
            best = (d, name)
    return best[1] if best else None


def make_pose_keyframe(
    T_base_ee: Pose,
    joints: Mapping[str, float],
    landmarks: Mapping[str, Landmark],
    reference: Optional[str] = None,
    cutoff: float = NEAREST_CUTOFF,
) -> PoseKeyframe:
    """A keyframe for the current gripper pose.

    ``reference`` None picks the nearest landmark within ``cutoff`` (else the base), as iRoPro
    does; ``'base'`` or a landmark name forces that frame.
    """
    ref = reference if reference is not None else (nearest_landmark(T_base_ee[0], landmarks, cutoff) or BASE)
    height = landmarks[ref].dims[2] if ref in landmarks else 0.0
    return PoseKeyframe(ref, relative_pose(T_base_ee, ref, landmarks), dict(joints), ref_height=height)


def rereference(step: PoseKeyframe, new_reference: str, landmarks: Mapping[str, Landmark]) -> PoseKeyframe:
    """Same physical pose, expressed in another frame: T_new_ee = inv(T_base_new) · T_base_old · T_old_ee.

    ``landmarks`` must be the scene the keyframe was recorded in (both frames' poses then).
    """
    height = landmarks[new_reference].dims[2] if new_reference in landmarks else 0.0
    return replace(
        step,
        reference=new_reference,
        ref_height=height,
        pose=relative_pose(absolute_pose(step, landmarks), new_reference, landmarks),
    )


# ------------------------------------------------------------------ target poses


def carry_anchor(steps: Sequence[Step], index: int) -> Optional[str]:
    """The held object's reference when pose ``index`` is a place pose, else None.

    A place pose is relative to a landmark other than the held object (or the base) and saved
    while holding: its stored height excludes the held object's, which execution adds back.
    """
    s = steps[index]
    if not isinstance(s, PoseKeyframe):
        return None
    held = held_reference(steps[:index])
    return held[0] if held is not None and s.reference not in (BASE, held[0]) else None


def target_pose(steps: Sequence[Step], index: int, landmarks: Mapping[str, Landmark]) -> Pose:
    """T_base_ee for pose ``index`` with its landmarks bound: frame · pose, plus the held height."""
    s = steps[index]
    assert isinstance(s, PoseKeyframe)
    (x, y, z), q = absolute_pose(s, landmarks)
    held = carry_anchor(steps, index)
    if held is not None:
        lm = landmarks.get(held)
        if lm is None:
            raise ProgramError(
                f"landmark {held!r} (the held object) is not in the scene; seen: {sorted(landmarks) or 'nothing'}"
            )
        z += lm.dims[2]
    return ((x, y, z), q)


# ------------------------------------------------------------------ approach and retreat


def raised(pose: Pose, dz: float) -> Pose:
    """``pose`` moved ``dz`` up along the base's vertical (down for dz < 0), same orientation."""
    (x, y, z), q = pose
    return ((x, y, z + dz), q)


def approach_pose(pose: Pose, distance: float, closes: bool) -> Pose:
    """Where a grasp point is approached from: ``distance`` back along the tool axis for a grasp
    (from the side for a side grasp), straight above for a release (the held object comes down
    onto its support)."""
    return back_along_tool(pose, distance) if closes else raised(pose, distance)


def retreat_pose(pose: Pose, distance: float, holding: bool) -> Pose:
    """Where a grasp point is left to: straight up with an object (it must not drag over its
    support), back along the tool axis without (the fingers slide out the way they came in)."""
    return raised(pose, distance) if holding else back_along_tool(pose, distance)


# ------------------------------------------------------------------ turns about the vertical

#: Turns about the vertical (rad) under which an object type looks the same from the gripper.
SYMMETRY: dict[str, tuple[float, ...]] = {"cube": (0.0, math.pi / 2, math.pi, -math.pi / 2)}
#: Boxes, the ROOF prism, positions; also a claw's or a cup's own symmetry.
HALF_TURN = (0.0, math.pi)


def grip_turns(steps: Sequence[Step], index: int, frames: Mapping[str, Landmark]) -> tuple[float, ...]:
    """The turns allowed for pose ``index``: the held object's symmetry for a place, the gripped
    object's for a pick (either way the object ends up as demonstrated up to its symmetry)."""
    s = steps[index]
    assert isinstance(s, PoseKeyframe)
    held = carry_anchor(steps, index)
    name = held if held is not None else (None if s.reference == BASE else s.reference)
    if name is None or name not in frames:
        return (0.0,)
    return SYMMETRY.get(frames[name].type, HALF_TURN)


def pivot_of(reference: str, frames: Mapping[str, Landmark]) -> tuple[float, float]:
    """The vertical axis (x, y) a pose relative to ``reference`` turns about: the landmark's origin."""
    lm = frames.get(reference)
    return (lm.position[0], lm.position[1]) if lm is not None else (0.0, 0.0)


def turned_about(pose: Pose, angle: float, pivot: tuple[float, float]) -> Pose:
    """``pose`` turned by ``angle`` about the vertical axis through ``pivot`` (x, y)."""
    if angle == 0.0:
        return pose
    (x, y, z), q = pose
    c, s = math.cos(angle), math.sin(angle)
    dx, dy = x - pivot[0], y - pivot[1]
    return ((pivot[0] + c * dx - s * dy, pivot[1] + s * dx + c * dy, z), turned_about_vertical(q, angle))


def heading_match(q: Sequence[float], direction: tuple[float, float]) -> float:
    """Cosine between the tool axis's horizontal heading and ``direction`` (x, y); 0 when either
    has no horizontal part."""
    a = tool_axis(q)
    n1, n2 = math.hypot(a[0], a[1]), math.hypot(*direction)
    return (a[0] * direction[0] + a[1] * direction[1]) / (n1 * n2) if n1 > 1e-9 and n2 > 1e-9 else 0.0


def is_vertical(q: Sequence[float]) -> bool:
    """The tool points (within ~25°) straight down: a top grasp, not a side grasp."""
    return tool_axis(q)[2] <= -0.9


def upright(q: Sequence[float]) -> Quat:
    """The top-down orientation with the same heading as the tilted tool ``q``."""
    a = tool_axis(q)
    return top_down(math.atan2(a[1], a[0]))


def grip_candidates(pose: Pose, turns: Sequence[float], pivot: tuple[float, float]) -> list[Pose]:
    """The poses equivalent to ``pose`` under ``turns`` about ``pivot``, for IK to choose from.

    A tilted tool (a side grasp) keeps only the turn whose tool axis points most away from the
    robot (it comes in from the robot's side, as shown, never from beside a pile); a vertical
    tool may use every turn.
    """
    if not is_vertical(pose[1]):
        out = (pose[0][0], pose[0][1])
        turns = (max(turns, key=lambda a: heading_match(turned_about(pose, a, pivot)[1], out)),)
    return [turned_about(pose, a, pivot) for a in turns]


# ------------------------------------------------------------------ straight lines


def line_waypoints(start: Pose, end: Pose, min_steps: int, spacing: float) -> list[Pose]:
    """Waypoints of the straight line ``start`` → ``end`` (``end`` last, ``start`` excluded): at
    least ``min_steps`` (and 1), no two more than ``spacing`` apart; the orientation is slerped so
    a wrist turn is spread over the line instead of happening at the first waypoint."""
    n = max(1, min_steps, math.ceil(math.dist(start[0], end[0]) / spacing))
    out: list[Pose] = []
    for j in range(1, n + 1):
        t = j / n
        p = tuple(a + (b - a) * t for a, b in zip(start[0], end[0]))
        out.append((p, slerp(start[1], end[1], t)))  # type: ignore[arg-type]
    return out


def midpoint(a: Sequence[float], b: Sequence[float]) -> tuple[float, ...]:
    return tuple((x + y) / 2 for x, y in zip(a, b))


# ------------------------------------------------------------------ joint space


def largest_joint_step(a: Mapping[str, float], b: Mapping[str, float]) -> tuple[str, float]:
    """(joint, |b - a|) of the joint that differs most between two configurations (common joints
    only; ``('', 0.0)`` when none are common)."""
    return max(((n, abs(b[n] - v)) for n, v in a.items() if n in b), key=lambda e: e[1], default=("", 0.0))


def joint_substeps(a: Mapping[str, float], b: Mapping[str, float], max_step: float) -> list[dict[str, float]]:
    """Configurations from ``a`` (excluded) to ``b`` (included) on the straight line in joint
    space, no joint moving more than ``max_step`` between two, at least two of them: an arm
    changes configuration along this path instead of each joint racing to its target on its own."""
    n = max(2, math.ceil(largest_joint_step(a, b)[1] / max_step))
    return [{j: v + (b[j] - v) * i / n for j, v in a.items() if j in b} for i in range(1, n + 1)]


__all__ = [
    "NEAREST_CUTOFF",
    "landmark_pose",
    "frame_pose",
    "relative_pose",
    "absolute_pose",
    "nearest_landmark",
    "make_pose_keyframe",
    "rereference",
    "carry_anchor",
    "target_pose",
    "raised",
    "approach_pose",
    "retreat_pose",
    "SYMMETRY",
    "HALF_TURN",
    "grip_turns",
    "pivot_of",
    "turned_about",
    "heading_match",
    "is_vertical",
    "upright",
    "grip_candidates",
    "line_waypoints",
    "midpoint",
    "largest_joint_step",
    "joint_substeps",
]
