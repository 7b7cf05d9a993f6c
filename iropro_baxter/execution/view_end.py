"""End a program with the arm out of the camera's way, so no swing aside follows it (pure).

Why: after each plan step the plan executor detects the world again, and an arm that hides a
landmark that matters first swings aside at the shoulder
(:class:`~iropro_baxter.robot.clear_view.ClearViewWorld`): a 0.45-0.9 s joint move and a stop,
measured (``benchmarks/bench_robot_time.py``: step 1 of Table I task 1 was 1.6x its floor for
it). Baxter's arm has seven joints, so the gripper's pose at a grasp point can be reached with
the elbow in a range of places (the arm turning about its shoulder-wrist line). The left claw
placing on posA, 21 cm to the robot's right, reached across with its elbow between the Kinect
and posM; the same place with the upper arm rolled (the elbow up and out) leaves the view free.

So when a program's planned motions end (its last retreat) at joints that hide a landmark, its
last grasp point's approach point (where the retreat ends) is solved again from seeds with the
elbow elsewhere (:func:`elbow_seeds`), the grasp point from there, and the program planned again: the first plan whose end hides nothing and whose motions take at
most :data:`VIEW_BUDGET` s longer is taken. Otherwise the plan stays as it was and the
clear-view world swings the arm as before: a preference, never a failure. The gripper's poses
are the same either way (IK solves the same keyframe pose), only the arm's configuration
differs; every motion is still planned and collision-checked.
"""

from __future__ import annotations

from typing import Callable, Mapping, Optional, Sequence

from ..core.actions.program import GripperStep, PoseKeyframe, Program
from ..core.baxter import joint_limits
from ..core.moves import approach_candidates, free_approach
from ..core.ports import MotionPort, RobotIO
from ..core.world import Landmark
from .program_motions import Move, Op, PlanningFailed, Start, Target, plan_program

#: s of arm motion a program may add to end out of the camera's view. The swing aside it saves
#: took 0.45-0.9 s of motion plus its stop (tests/motion/test_swing_aside.py, the robot-time
#: bench), and a step's next transit starts from either end.
VIEW_BUDGET = 0.5
#: rad: rolls of the upper arm (e0) the IK seeds take, smallest first, each way. The elbow of a
#: solved pose turns about the shoulder-wrist line with e0, the other joints following; the IK
#: converges to about half the seed's roll (measured: the left claw 10 cm above posA, e0 0.18:
#: seeds at -1.5 to -2.5 gave -0.47 to -1.16, clear of the view; -0.5 and -1.0 gave -0.02 and
#: -0.31, still hiding posM).
UPPER_ARM_ROLLS = (0.5, 1.0, 1.5, 2.0, 2.5)
#: Distinct re-solved grasp points whose approach point hides nothing that are planned at most
#: (each is a full plan of the program's motions: tens of ms).
MAX_PLANS = 3

#: ``hides(arm, joints, landmarks)``: whether the arm at those joints must move before a
#: detection that must see the landmarks (:meth:`ClearViewWorld.hides`).
Hides = Callable[[str, Mapping[str, float], Sequence[Landmark]], bool]


def last_grasp_point(program: Program, targets: Mapping[int, Target]) -> Optional[int]:
    """Index of the pose keyframe the program ends at, through its retreat: the last grasp point,
    when only gripper steps follow it (None otherwise: the program ends somewhere else)."""
    steps = program.steps
    for i in range(len(steps) - 1, -1, -1):
        s = steps[i]
        if isinstance(s, GripperStep):
            continue
        if isinstance(s, PoseKeyframe) and i in targets and targets[i].above is not None:
            return i
        return None  # a pose without a gripper step, or a joint keyframe: not a retreat
    return None


def elbow_seeds(arm: str, joints: Mapping[str, float]) -> list[dict[str, float]]:
    """IK seeds for the same gripper pose with the elbow elsewhere: ``joints`` with the upper arm
    rolled (e0) by each of :data:`UPPER_ARM_ROLLS`, smallest first, outwards (the elbow
    towards the arm's own side, up: -e0 for the left arm, +e0 for the right) before inwards;
    rolls past the joint's limits are left out."""
    e0 = f"{arm}_e0"
    out_sign = -1.0 if arm == "left" else 1.0
    lo, hi = joint_limits(e0)[:2]
    seeds = []
    for roll in UPPER_ARM_ROLLS:
        for sign in (out_sign, -out_sign):
            e = joints[e0] + sign * roll
            if lo <= e <= hi:
                seeds.append({**joints, e0: e})
    return seeds


def motion_time(ops: Sequence[Op]) -> float:
    """Seconds of arm motion in ``ops`` (the planned trajectories' durations)."""
    return sum(op.motion.duration for op in ops if isinstance(op, Move))


def end_joints(ops: Sequence[Op]) -> Optional[dict[str, float]]:
    """Where the last motion of ``ops`` leaves the arm (None: no motion)."""
    moves = [op for op in ops if isinstance(op, Move)]
    return dict(moves[-1].motion.final()) if moves else None


def clear_of_view(
    program: Program,
    targets: Mapping[int, Target],
    ops: list[Op],
    landmarks: Sequence[Landmark],
    hides: Hides,
    resolve: Callable[[int, Mapping[str, float]], Optional[Target]],
    plan: Callable[[Mapping[int, Target]], list[Op]],
) -> tuple[dict[int, Target], list[Op], bool]:
    """``targets`` and ``ops``, or a plan of the same program that ends out of the camera's way
    (see the module docstring); the flag says whether it changed.

    ``resolve(i, seed)``: grasp point ``i`` solved again with its approach point (where the
    retreat ends) solved from ``seed``, the grasp point's joints from there (None: no
    solution); ``plan(targets)``: the program's motions for ``targets`` (raises
    :class:`PlanningFailed`)."""
    i = last_grasp_point(program, targets)
    end = end_joints(ops)
    if i is None or end is None or not landmarks or not hides(program.arm, end, landmarks):
        return dict(targets), ops, False
    budget = motion_time(ops) + VIEW_BUDGET
    seen: set[tuple[float, ...]] = set()
    plans = 0
    for seed in elbow_seeds(program.arm, end):
        t = resolve(i, seed)
        if t is None or t.above is None:
            continue
        key = tuple(round(t.above[1][n], 2) for n in sorted(t.above[1]))
        if key in seen:
            continue
        seen.add(key)
        if hides(program.arm, t.above[1], landmarks):
            continue
        plans += 1
        try:
            alt_ops: Optional[list[Op]] = plan({**targets, i: t})
        except PlanningFailed:
            alt_ops = None
        if alt_ops is not None and motion_time(alt_ops) <= budget:
            alt_end = end_joints(alt_ops)
            if alt_end is not None and not hides(program.arm, alt_end, landmarks):
                return {**targets, i: t}, alt_ops, True
        if plans >= MAX_PLANS:
            break
    return dict(targets), ops, False


def end_clear_of_view(
    io: RobotIO,
    motion: MotionPort,
    approach: float,
    program: Program,
    targets: Mapping[int, Target],
    ops: list[Op],
    landmarks: Mapping[str, Landmark],
    binding: Mapping[str, str],
    start: Start,
    hides: Hides,
) -> tuple[dict[int, Target], list[Op], bool]:
    """:func:`clear_of_view` for a program executor's plan: a grasp point is solved again as the
    executor solves one (its approach point among
    :func:`~iropro_baxter.core.moves.approach_candidates`, free in ``start``'s scene, from the
    seed; the grasp point's joints from there, so the line down continues from it), and the
    program planned again from ``start`` (:func:`~.program_motions.plan_program`)."""
    arm, steps = program.arm, program.steps

    def resolve(i: int, seed: Mapping[str, float]) -> Optional[Target]:
        t, nxt = targets[i], steps[i + 1]
        if not isinstance(nxt, GripperStep):
            return None
        cands = approach_candidates(t.pose, approach, nxt.close)
        found = free_approach(io, motion, arm, cands, seed, start.scene)
        if found is None or found[2] is not None:  # no free approach point from there
            return None
        sol = io.solve_ik(arm, t.pose, found[1])
        return None if sol is None else Target(t.pose, dict(sol), (found[0], found[1]), t.grip, t.spare)

    def plan(alt: Mapping[int, Target]) -> list[Op]:
        return plan_program(io, motion, program, alt, binding, start, approach)

    return clear_of_view(program, targets, ops, list(landmarks.values()), hides, resolve, plan)


__all__ = [
    "VIEW_BUDGET",
    "Hides",
    "clear_of_view",
    "end_clear_of_view",
    "elbow_seeds",
    "end_joints",
    "last_grasp_point",
    "motion_time",
]
