"""The plan's planned motions as preview samples: the ghost robot's joints and the ghost objects'
poses, step by step, from the same planning the executor does before the first move.

Why the executor's own planning: a preview that animates something else than what Execute will
do would mislead more than no preview. For each plan step the program of its action is bound to
the step's objects, posed on the scene as the earlier steps leave it (the effect frames of
:mod:`iropro_baxter.core.plan_preview`), solved (IK, approach points) and planned through the
motion port (:func:`iropro_baxter.execution.program_motions.plan_program`). A grasp attaches what
the executor predicts it attaches; the ghost objects then follow the ghost gripper.

Nothing moves: this only plans. Without a motion planner (a kinematic fake) or when a step
cannot be planned it raises :class:`NoMotions` saying why; the preview then shows the effects.
No viser import (tested headless).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Optional, Sequence

from iropro_baxter.core.baxter import arm_joint_names
from iropro_baxter.core.errors import IroproError
from iropro_baxter.core.geometry import Pose, compose
from iropro_baxter.core.plan_preview import GhostFrame
from iropro_baxter.core.world import Landmark
from iropro_baxter.execution.program_motions import Grip, Move, Start, plan_program, predict_grip

#: s between two samples of a planned motion (the preview plays them at about this rate).
SAMPLE_DT = 0.12
#: at most this many samples per motion (a long transit is shown faster, not longer).
MAX_SAMPLES = 30


class NoMotions(IroproError):
    """The plan's motions could not be planned for the preview; the message says why."""


@dataclass(frozen=True)
class Sample:
    """One moment of a step: the arm's joints and where each moved object is."""

    arm: str
    joints: Mapping[str, float]
    objects: Mapping[str, Pose]


def _landmarks(base: Mapping[str, Landmark], frame: GhostFrame) -> dict[str, Landmark]:
    """The detection's landmarks, posed as ``frame`` has the objects (the scene before a step)."""
    by = frame.by_name()
    out = {}
    for n, lm in base.items():
        o = by.get(n)
        out[n] = lm if o is None else Landmark(n, lm.type, o.center, o.orientation, lm.dims)
    return out


def plan_motions(
    executor: Any,
    actions: Mapping[str, Any],
    steps: Sequence[Any],
    frames: Sequence[GhostFrame],
    landmarks: Mapping[str, Landmark],
) -> list[list[Sample]]:
    """Samples per plan step (see the module docstring).

    Args:
        executor: the GUI's :class:`~iropro_baxter.execution.program_executor.ProgramExecutor`
            (its robot IO and motion port).
        actions: action name (lower case) → taught action of the domain.
        steps: the plan's steps (``action``, ``args``).
        frames: :func:`~iropro_baxter.core.plan_preview.effect_frames` of the plan.
        landmarks: the detection the plan starts from.
    """
    io, motion = executor.io, executor.motion
    try:
        first = motion.scene(landmarks)
    except IroproError as e:
        raise NoMotions(f"the planning scene could not be built: {e}") from e
    if first is None:
        raise NoMotions("this robot has no motion planner (a kinematic stand-in)")
    joints_now: dict[str, dict[str, float]] = {}
    out: list[list[Sample]] = []
    for k, step in enumerate(steps, 1):
        a = actions.get(step.action.lower())
        if a is None:
            raise NoMotions(f"step {k}: the action {step.action!r} has no taught program")
        program = a.program
        arm = program.arm
        binding = {p.name: arg for p, arg in zip(a.schema.parameters, step.args)}
        lms = _landmarks(landmarks, frames[k - 1])
        try:
            start_q = joints_now.get(arm) or dict(io.joint_angles(arm))
            frames_ = executor.resolve(program, lms, binding)
            scene = motion.scene(lms)
            if scene is not None:
                scene = scene.with_joints(arm, [start_q[n] for n in arm_joint_names(arm)])
            targets = executor.plan(program, frames_, scene)
            ops = plan_program(io, motion, program, targets, binding, Start(0, start_q, scene), executor.approach)
        except IroproError as e:
            raise NoMotions(f"step {k} ({step.action}): {e}") from e
        samples, last = _sample(motion, arm, ops, dict(start_q))
        joints_now[arm] = last
        out.append(samples)
    return out


def _sample(motion: Any, arm: str, ops: Sequence[Any], q: dict[str, float]) -> tuple[list[Sample], dict[str, float]]:
    """The ops as samples: every Move's trajectory at SAMPLE_DT (at most MAX_SAMPLES), the held
    objects at the endpoint composed with their grasp transform."""
    held: list[tuple[str, Pose]] = []  # (name, T_ee_obj)
    out: list[Sample] = []

    def objects_at(joints: Mapping[str, float]) -> dict[str, Pose]:
        if not held:
            return {}
        ee = motion.endpoint(arm, joints)
        return {n: compose(ee, T) for n, T in held}

    for op in ops:
        if isinstance(op, Move):
            traj, names = op.motion.trajectory, op.motion.names
            n = max(2, min(MAX_SAMPLES, int(traj.duration / SAMPLE_DT) + 1))
            for i in range(n):
                pt = traj.at(traj.duration * i / (n - 1))
                q = {**q, **dict(zip(names, (float(v) for v in pt.positions)))}
                out.append(Sample(arm, dict(q), objects_at(q)))
        elif isinstance(op, Grip):
            if op.close and not held:
                sc = predict_grip(motion, op.scene, arm, op.joints or q, True, False, op.reference)
                held = [(att.box.name, att.T_ee_obj) for att in (sc.held_by(arm) if sc is not None else [])]
            elif not op.close:
                held = []
            out.append(Sample(arm, dict(q), objects_at(q)))
    return out, q


def final_poses(samples: Sequence[Sample]) -> dict[str, Optional[Pose]]:
    """Where each object a step's samples moved was last seen (for the step's end)."""
    out: dict[str, Optional[Pose]] = {}
    for s in samples:
        out.update(s.objects)
    return out
