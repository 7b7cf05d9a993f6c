"""Motion helpers over the :class:`~iropro_baxter.core.ports.RobotIO` and
:class:`~iropro_baxter.core.ports.MotionPort` ports.

Why here and not in teaching or execution: the recorder's teleoperation, the program executor,
the GUI's gizmo and the camera's clear-view moves all need them, and teaching and execution must
not import each other. Everything goes through the ports, so these run unchanged on a robot, in
the emulator and on a test fake.

The optional abilities of a robot (:class:`~iropro_baxter.core.ports.Haltable`,
:class:`~iropro_baxter.core.ports.Settling`, :class:`~iropro_baxter.core.ports.GripperKind`) are
used only when the IO has them: a kinematic fake never swings, never needs a halt, and does not
say which gripper it carries.

Motion: with a motion port every move is planned and collision-checked before the arm moves and
is then streamed as one trajectory (:meth:`RobotIO.follow_trajectory`). Without one (kinematic
fakes), :class:`UncheckedMotion` times the same joint paths without checking anything; the product
always gets the real port from :mod:`iropro_baxter.compose`.
"""

from __future__ import annotations

import math
from typing import Iterable, Mapping, Optional, Sequence

from .actions.program import ProgramError
from .errors import IroproRobotError
from .geometry import Pose, angle_between, back_along_tool, tool_axis
from .ports import ArmTrajectory, Joints, MotionPort, RobotIO
from .poses import is_vertical, line_waypoints

#: m between the IK waypoints of a straight line (the planner checks the joint path between
#: them and refuses one whose endpoint leaves the line by more than 5 mm).
LINE_SPACING = 0.01
#: rad: arrival tolerance at a keyframe or a teleoperation target (tighter than the SDK's 0.5°).
PRECISE = 0.004
#: m: a teleoperation line longer than this is a planned joint motion and a short line in.
LONG_LINE = 0.15
#: m: a teleoperation line this short may keep the contacts it starts with (adjusting a grip).
NUDGE = 0.03
#: m back along the tool axis that a long teleoperation move comes in from.
TELEOP_APPROACH = 0.10
#: Fractions of an approach distance tried, farthest first, until the arm is free there.
APPROACH_FRACTIONS = (1.0, 0.7, 0.5, 0.3)
#: (m back along the tool axis, m up) a side grasp may come in from when no straight-back point is free.
SIDE_APPROACHES = ((0.03, 0.05), (0.0, 0.06))
#: m a tilted gripper rises after backing off a little, when it cannot back off far (retreat_paths).
RISES = (0.10, 0.15, 0.20)
#: (m on along its heading, m up) a tilted gripper's diagonal retreats (retreat_paths), lower
#: first. The higher one is for a side release under a pile: the claw that set a 3-CUBE tower down
#: by its bottom CUBE ends the 15 cm slide 9.5 mm above the top CUBE, inside its 1 cm margin,
#: and every other way out leaves the fingers round the tower (table1 task 4, seeds 3 and 5).
SLIDES = ((0.05, 0.15), (0.05, 0.22))


def halt_arm(io: RobotIO, arm: str) -> bool:
    """Hold ``arm`` now, also mid-move (a STOP from another thread); False when the IO cannot."""
    halt = getattr(io, "halt", None)
    if halt is None:
        return False
    halt(arm)
    return True


def resume_arm(io: RobotIO, arm: str) -> None:
    """Lift a STOP's halt on ``arm`` (an IO without ``halt``/``resume`` never halts). Called where
    a motion starts on purpose: a program run, the user's next gizmo move or detection."""
    resume = getattr(io, "resume", None)
    if resume is not None:
        resume(arm)


def settle_arm(io: RobotIO, arm: str) -> bool:
    """Wait until ``arm`` has stopped swinging (before a grasp or a release); an IO that cannot
    tell (a fake) is always still."""
    settle = getattr(io, "settle", None)
    return True if settle is None else bool(settle(arm))


def gripper_kind(io: RobotIO, arm: str) -> Optional[str]:
    """``'electric'``, ``'suction'`` or None when the IO does not say."""
    kind = getattr(io, "gripper_type", None)
    return None if kind is None else kind(arm)


class UncheckedMotion:
    """A :class:`~iropro_baxter.core.ports.MotionPort` that checks nothing: straight joint
    segments through the given configurations, timed at ``speed_ratio``. For kinematic fakes and
    tests without a collision checker only (their "joints" need not be Baxter's)."""

    def __init__(self, speed_ratio: float = 0.3) -> None:
        self.speed_ratio = speed_ratio

    def scene(self, landmarks: Optional[Mapping[str, object]] = None) -> None:
        return None

    def _timed(self, arm: str, configs: Sequence[Mapping[str, float]], label: str) -> ArmTrajectory:
        from .trajectory import time_parameterize

        names: list[str] = []
        for c in configs:
            names += [n for n in c if n not in names]
        filled: list[dict[str, float]] = []
        for c in configs:  # a joint a configuration does not name keeps its previous (or first) value
            filled.append(
                {
                    n: float(c[n])
                    if n in c
                    else filled[-1][n]
                    if filled
                    else float(next(x[n] for x in configs if n in x))
                    for n in names
                }
            )
        traj = time_parameterize([[f[n] for n in names] for f in filled], self.speed_ratio)
        return ArmTrajectory(arm, tuple(names), traj, label, checked=False)

    def transit(
        self, arm: str, start: Mapping[str, float], goal: Mapping[str, float], scene: object = None, *, label: str = ""
    ) -> ArmTrajectory:
        return self._timed(arm, [start, goal], label)

    def line(
        self,
        arm: str,
        waypoints: Sequence[Mapping[str, float]],
        scene: object = None,
        *,
        allow: Iterable[str] = (),
        label: str = "",
    ) -> ArmTrajectory:
        return self._timed(arm, waypoints, label)

    def endpoint(self, arm: str, joints: Mapping[str, float]) -> Pose:
        raise ProgramError("the unchecked motion stand-in has no kinematics; use the motion port")

    def touching(self, arm: str, joints: Mapping[str, float], scene: object = None) -> tuple[str, ...]:
        return ()

    def blocked_by(
        self, arm: str, joints: Mapping[str, float], scene: object = None, allow: Iterable[str] = ()
    ) -> Optional[str]:
        return None


def line_joints(
    io: RobotIO,
    arm: str,
    start: Pose,
    end: Pose,
    seed: Mapping[str, float],
    spacing: float = LINE_SPACING,
    what: str = "the straight move",
) -> list[Joints]:
    """IK waypoints of the straight line ``start`` → ``end`` (orientation slerped), at most
    ``spacing`` apart, each seeded with the previous answer; the first is ``seed`` (where the arm
    is, or will be, at ``start``). Raises ProgramError naming the first point IK cannot reach."""
    out: list[Joints] = [dict(seed)]
    for p, q in line_waypoints(start, end, 1, spacing):
        sol = io.solve_ik(arm, (p, q), out[-1])
        if sol is None:
            raise ProgramError(
                f"{what}: no IK solution for the {arm} arm at {tuple(round(float(c), 3) for c in p)}; the "
                "line leaves the arm's reach: move the target closer to the robot or use the other arm"
            )
        out.append(dict(sol))
    return out


def teleop_to(
    io: RobotIO,
    arm: str,
    position: Sequence[float],
    orientation: Sequence[float],
    linear_steps: int = 0,
    timeout: float = 15.0,
    motion: Optional[MotionPort] = None,
) -> None:
    """Teleoperation: drive the endpoint to a pose (straight line with ``linear_steps`` > 0).

    This is how a scripted "user" (and the GUI's gizmo) moves the simulated arm; the recorder
    then reads the pose back from the state topics exactly as it would on a robot moved by hand.

    With ``motion`` the move is planned in the planning scene first and streamed as one
    trajectory: a joint move must touch nothing; a straight line (a user going down onto an
    object, or lifting it off its support) may touch only what the arm touches where it starts
    and where it ends (the object being grasped, placed or just let go, and its support). A
    blocked move raises the port's error naming the obstacle, before anything moves. Without
    ``motion`` (kinematic fakes) it is joint moves to IK answers, ``linear_steps`` of them.

    Raises :class:`~iropro_baxter.core.actions.program.ProgramError` naming the fix for a bad or
    unreachable target.
    """
    target = tuple(position) + tuple(orientation)
    if (
        len(tuple(position)) != 3
        or len(tuple(orientation)) != 4
        or not all(isinstance(c, (int, float)) and math.isfinite(c) for c in target)
    ):
        raise ProgramError(
            f"teleoperation: the target pose must be 3 + 4 finite numbers, got {target}; "
            "drag the gizmo back over the table"
        )
    if motion is not None and not isinstance(motion, UncheckedMotion):
        _planned_teleop(io, motion, arm, (tuple(position), tuple(orientation)), linear_steps, timeout)  # type: ignore[arg-type]
        return
    start = io.endpoint_pose(arm)[0]
    n = max(1, linear_steps)
    seed = io.joint_angles(arm)
    for k in range(1, n + 1):
        t = k / n if linear_steps else 1.0
        p = tuple(s + (e - s) * t for s, e in zip(start, position))
        sol = io.solve_ik(arm, (p, tuple(orientation)), seed)  # type: ignore[arg-type]
        if sol is None:
            raise ProgramError(_unreachable(arm, p))
        io.move_joints(arm, sol, timeout, PRECISE if k == n else 0.01)
        seed = sol


def _unreachable(arm: str, p: Sequence[float]) -> str:
    return (
        f"teleoperation: no IK solution for the {arm} arm at {tuple(round(float(c), 3) for c in p)}; the pose is out "
        "of reach: move the target closer to the robot or use the other arm"
    )


def _planned_teleop(io: RobotIO, motion: MotionPort, arm: str, target: Pose, linear_steps: int, timeout: float) -> None:
    """A short straight line (<= LONG_LINE) in free space, straight up out of contacts, or a nudge
    (<= NUDGE) that touches nothing new, as it is. Anything else: rise straight up out of any contact the arm starts in
    (a grasped object on its support, what it just let go: a line allowed to touch them must not
    drag them along), then a planned joint motion (for a line: to its approach point,
    :func:`_approach`, and then the line in)."""
    here = io.endpoint_pose(arm)
    scene = motion.scene()
    now = io.joint_angles(arm)
    start_touch = set(motion.touching(arm, now, scene))
    span = math.dist(here[0], target[0])
    if linear_steps > 0 and span <= LONG_LINE:
        end = io.solve_ik(arm, target, now)
        end_touch = set(motion.touching(arm, end, scene)) if end is not None else {"?"}
        rises = target[0][2] - here[0][2] >= 0.97 * span  # straight up: leaves what it touches
        if (
            (not start_touch and not end_touch)
            or (span <= NUDGE and end_touch <= start_touch)
            or (rises and not end_touch)
        ):
            _line_to(io, motion, arm, target, timeout)
            return
    if start_touch:
        (x, y, z), q = here
        _line_to(io, motion, arm, ((x, y, z + TELEOP_APPROACH), q), timeout)
        scene = motion.scene()
        if math.dist(io.endpoint_pose(arm)[0], target[0]) < 0.005:
            return
    now = io.joint_angles(arm)
    holding = scene is not None and bool(scene.held_by(arm))
    line: Optional[ArmTrajectory] = None
    if linear_steps > 0:
        goal, sol, line = _approach(io, motion, arm, target, holding, now, scene)
    else:
        goal, sol = target, None
    sol = sol if sol is not None else io.solve_ik(arm, goal, now)
    if sol is None:
        raise ProgramError(_unreachable(arm, goal[0]))
    at = io.endpoint_pose(arm)
    if not linear_steps or math.dist(at[0], goal[0]) > 0.005 or angle_between(at[1], goal[1]) > 0.05:
        io.follow_trajectory(arm, motion.transit(arm, now, sol, scene, label=_where(goal)), timeout, PRECISE)
    if line is not None:
        io.follow_trajectory(arm, line, timeout, PRECISE)
    elif linear_steps > 0:
        _line_to(io, motion, arm, target, timeout)


def leave_contact(
    io: RobotIO, motion: MotionPort, arm: str, paths: Sequence[Sequence[Pose]], timeout: float = 15.0
) -> bool:
    """Follow the first of ``paths`` (each a list of poses, straight lines from where the arm is)
    whose lines are all free but for what the arm touches now; False when none is. Every line of
    a path is planned before the first moves. For an arm that cannot start a transit because its
    gripper is still round what it let go: straight up is not always free (a tilted claw's
    fingers under the CUBE above the one it put down), backing off along the tool axis may be."""
    scene = motion.scene()
    start_joints = io.joint_angles(arm)
    touched = sorted(motion.touching(arm, start_joints, scene))
    for path in paths:
        plans: list[ArmTrajectory] = []
        here, seed = io.endpoint_pose(arm), dict(start_joints)
        try:
            for end in path:
                configs = line_joints(io, arm, here, end, seed, what="leaving contact")
                plans.append(motion.line(arm, configs, scene, allow=touched, label=_where(end)))
                here, seed = end, dict(configs[-1])
        except Exception:  # noqa: BLE001 - an unreachable or blocked way out: try the next one
            continue
        for plan in plans:
            io.follow_trajectory(arm, plan, timeout, PRECISE)
        return True
    return False


def approach_candidates(pose: Pose, distance: float, grasp: bool) -> list[Pose]:
    """Where a straight line into ``pose`` may start, in order of preference. A release comes
    from above (the held object is set down onto its support): ``distance`` x APPROACH_FRACTIONS
    above. A grasp comes along the tool axis (a side grasp from the side): that far back; then,
    for a tilted tool only, SIDE_APPROACHES (back, up) pairs: a side grasp close to the robot
    cannot back off far without its forearm meeting the torso, nor stop close behind the object
    without its open fingers around it, so it comes in diagonally from above and behind."""
    (x, y, z), q = pose
    if not grasp:
        return [((x, y, z + distance * f), q) for f in APPROACH_FRACTIONS]
    out = [back_along_tool(pose, distance * f) for f in APPROACH_FRACTIONS]
    if not is_vertical(q):
        for back, up in SIDE_APPROACHES:
            (bx, by, bz), _ = back_along_tool(pose, back)
            out.append(((bx, by, bz + up), q))
    return out


def retreat_paths(pose: Pose, distance: float, holding: bool) -> list[list[Pose]]:
    """Where a grasp point is left to, as straight segments from ``pose``, in order of preference:
    straight up with an object (it must not drag over its support); without, back along the tool
    axis (the fingers slide out the way they came in), nearer when that far is blocked. A tilted
    tool (a side grasp or release) may also slide on along its heading and up (SLIDES), or back
    off a little and then rise (RISES), out of a pile its open fingers straddle: close to the
    robot it cannot back off far enough without its forearm meeting the torso."""
    (x, y, z), q = pose
    if holding:
        return [[((x, y, z + distance * f), q)] for f in APPROACH_FRACTIONS]
    out = [[back_along_tool(pose, distance * f)] for f in APPROACH_FRACTIONS]
    if not is_vertical(q):
        a = tool_axis(q)
        n = math.hypot(a[0], a[1]) or 1.0
        for on, up in SLIDES:  # on along the heading, out of the robot's way
            out.append([((x + a[0] / n * on, y + a[1] / n * on, z + up), q)])
        (bx, by, bz), _ = back_along_tool(pose, SIDE_APPROACHES[0][0])
        out += [[((bx, by, bz), q), ((bx, by, bz + up), q)] for up in RISES]
    return out


def free_approach(
    io: RobotIO, motion: MotionPort, arm: str, candidates: Sequence[Pose], seed: Mapping[str, float], scene: object
) -> Optional[tuple[Pose, Joints, Optional[str]]]:
    """The first candidate with an IK solution (seeded with ``seed``: the target's joints, so the
    line in is continuous) at which the arm is free; else the first solved one and what blocks it
    (its transit then fails naming that); None when IK solves none."""
    first: Optional[tuple[Pose, Joints, Optional[str]]] = None
    for goal in candidates:
        sol = io.solve_ik(arm, goal, seed)
        if sol is None:
            continue
        hit = motion.blocked_by(arm, sol, scene)  # type: ignore[arg-type]
        if hit is None:
            return goal, dict(sol), None
        first = first or (goal, dict(sol), hit)
    return first


def _approach(
    io: RobotIO, motion: MotionPort, arm: str, target: Pose, holding: bool, seed: Mapping[str, float], scene: object
) -> tuple[Pose, Optional[Joints], Optional[ArmTrajectory]]:
    """Where a long teleoperation line comes in from (:func:`approach_candidates`: above the
    target when carrying something, else along the tool axis), its joints, and the line in,
    planned from those joints before anything moves.

    The first candidate whose configuration is free *and* whose line in is free wins. The line
    is planned from the approach configuration as planned, not re-solved from wherever the arm
    arrives: a line that keeps the body margin by a hair from the one would break it from the
    other (the arm arrives within PRECISE, 0.004 rad, which moves a forearm by millimetres: a
    side grasp at posM came within the torso's margin in 1 of 5 arrivals, table1 task 4).
    When no candidate's line is free, the first line's error is raised (nothing has moved);
    when no candidate is free at all, the first solved one is returned without a line (its
    transit then fails naming what blocks it)."""
    at_target = io.solve_ik(arm, target, seed)  # the approach continues into the target's configuration
    cands = approach_candidates(target, TELEOP_APPROACH, not holding)
    ik_seed = at_target if at_target is not None else seed
    first: Optional[tuple[Pose, Joints]] = None
    line_error: Optional[Exception] = None
    for goal in cands:
        sol = io.solve_ik(arm, goal, ik_seed)
        if sol is None:
            continue
        first = first or (goal, dict(sol))
        if motion.blocked_by(arm, sol, scene) is not None:  # type: ignore[arg-type]
            continue
        try:
            configs = line_joints(io, arm, goal, target, sol, what="teleoperation")
            touched = set(motion.touching(arm, configs[0], scene)) | set(motion.touching(arm, configs[-1], scene))  # type: ignore[arg-type]
            line = motion.line(arm, configs, scene, allow=sorted(touched), label=_where(target))  # type: ignore[arg-type]
        except (IroproRobotError, ProgramError) as e:
            line_error = line_error or e
            continue
        return goal, dict(sol), line
    if line_error is not None:
        raise line_error
    if first is not None:
        return first[0], first[1], None
    return back_along_tool(target, TELEOP_APPROACH), None, None


def _line_to(io: RobotIO, motion: MotionPort, arm: str, target: Pose, timeout: float) -> None:
    """The straight line from where the arm is to ``target``, allowed to touch only what the arm
    touches at its start and at its end."""
    scene = motion.scene()
    try:
        configs = line_joints(io, arm, io.endpoint_pose(arm), target, io.joint_angles(arm), what="teleoperation")
    except ProgramError:
        raise ProgramError(_unreachable(arm, target[0])) from None
    touched = set(motion.touching(arm, configs[0], scene)) | set(motion.touching(arm, configs[-1], scene))
    plan = motion.line(arm, configs, scene, allow=sorted(touched), label=_where(target))
    io.follow_trajectory(arm, plan, timeout, PRECISE)


def _where(pose: Pose) -> str:
    """A target in words for messages: metres in the base frame, no numpy reprs."""
    return "the pose at (" + ", ".join(f"{float(c):.3f}" for c in pose[0]) + ") m"


__all__ = [
    "halt_arm",
    "resume_arm",
    "settle_arm",
    "gripper_kind",
    "teleop_to",
    "line_joints",
    "UncheckedMotion",
    "approach_candidates",
    "retreat_paths",
    "free_approach",
    "leave_contact",
    "APPROACH_FRACTIONS",
    "SIDE_APPROACHES",
    "LINE_SPACING",
    "PRECISE",
]
