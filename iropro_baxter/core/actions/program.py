"""The low-level half of an action: a keyframe program (how to move), recorded by demonstration.

A program is a list of steps for one arm: pose keyframes (the gripper's pose *relative to a
landmark* or to the robot base, plus the demonstrated joint angles as the IK seed), gripper
open/close, and optional joint keyframes. Poses are stored relative to landmarks so that the same
program works wherever the landmark is at execution time (iRoPro/Rapid PbD, reference §D.1):
``T_landmark_ee = inv(T_base_landmark) · T_base_ee`` at recording, and
``T_base_ee = T_base_landmark' · T_landmark_ee`` at execution.

A landmark's frame is its *top face* (its origin raised by half its height), so a grasp shown on a
short BASE grips a taller CUBE at its top instead of inside it, and a pose over a destination
object is relative to the surface something will rest on (stacking). A pose saved while holding
an object, relative to another landmark (a place pose), is stored with the held object's height
taken off (:meth:`Program.append`): at execution the *bound* held object's height is added back, so
a taller object is released just above the destination, not pushed into it. The maths of frames
and poses (recording, binding, approach points) is in :mod:`iropro_baxter.core.poses`.

Everything here is pure (no ROS) and immutable; a :class:`TaughtAction` pairs a program with its
PDDL schema, which is what the library stores and the planner uses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Mapping, Optional, Sequence, Union

from ..baxter import SIDES
from ..errors import IroproInputError
from ..geometry import Pose
from .schema import ActionSchema

#: The robot base frame; a pose relative to it does not move with any landmark.
BASE = "base"
ARMS = SIDES


class ProgramError(IroproInputError, ValueError):
    """An invalid program or step; the message names the step and the fix."""


@dataclass(frozen=True)
class PoseKeyframe:
    """Move the gripper to ``pose`` expressed in the frame of ``reference``.

    ``reference`` is a landmark name (in a taught action: a parameter name) or :data:`BASE`.
    ``seed`` holds the joint angles seen when the pose was saved; IK starts there so the arm
    reaches the pose the way it was shown (elbow up/down), not in an arbitrary configuration.
    """

    reference: str
    pose: Pose
    seed: Mapping[str, float] = field(default_factory=dict)
    kind: str = "pose"
    #: Height of the reference landmark when the pose was saved; recording-time only (not stored),
    #: used by :meth:`Program.append` to anchor place poses on the held object's height.
    ref_height: float = field(default=0.0, compare=False, repr=False)

    def describe(self) -> str:
        (x, y, z), _ = self.pose
        return f"move to ({x:.3f}, {y:.3f}, {z:.3f}) relative to {self.reference}"


@dataclass(frozen=True)
class GripperStep:
    """Open or close the gripper (suction: release / suck)."""

    close: bool
    kind: str = "gripper"

    def describe(self) -> str:
        return "close gripper" if self.close else "open gripper"


@dataclass(frozen=True)
class JointKeyframe:
    """Move the arm to demonstrated joint angles (no landmark: e.g. a safe carry posture)."""

    joints: Mapping[str, float]
    duration: float = 3.0
    kind: str = "joints"

    def describe(self) -> str:
        return f"move joints ({len(self.joints)} angles)"


Step = Union[PoseKeyframe, GripperStep, JointKeyframe]


def _finite(values: Sequence[float], what: str) -> None:
    if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
        raise ProgramError(f"{what}: every value must be a finite number, got {tuple(values)}")


@dataclass(frozen=True)
class Program:
    """The keyframes of one arm, executed in order."""

    arm: str
    steps: tuple[Step, ...] = ()

    def references(self) -> list[str]:
        """Landmark names used by pose keyframes (without ``base``), in order of first use."""
        out: list[str] = []
        for s in self.steps:
            if isinstance(s, PoseKeyframe) and s.reference != BASE and s.reference not in out:
                out.append(s.reference)
        return out

    def append(self, step: Step) -> Program:
        """Add a step; a place pose (see :func:`~iropro_baxter.core.poses.carry_anchor`) loses the held
        object's height."""
        if isinstance(step, PoseKeyframe):
            held = held_reference(self.steps)
            if held is not None and step.reference not in (BASE, held[0]):
                (x, y, z), q = step.pose
                step = replace(step, pose=((x, y, z - held[1]), q))
        return replace(self, steps=self.steps + (step,))

    def rename_references(self, mapping: Mapping[str, str]) -> Program:
        """Replace landmark names (e.g. demo landmark ``base1`` → parameter ``obj``)."""
        steps = tuple(
            replace(s, reference=mapping.get(s.reference, s.reference)) if isinstance(s, PoseKeyframe) else s
            for s in self.steps
        )
        return replace(self, steps=steps)

    def validate(self) -> None:
        if self.arm not in ARMS:
            raise ProgramError(f"program arm: {self.arm!r} is not an arm; use 'left' or 'right'")
        for i, s in enumerate(self.steps):
            where = f"keyframe {i + 1}"
            if isinstance(s, PoseKeyframe):
                if not isinstance(s.reference, str) or not s.reference:
                    raise ProgramError(f"{where}: the pose needs a reference (a landmark name or 'base')")
                (p, q) = s.pose
                if len(p) != 3 or len(q) != 4:
                    raise ProgramError(f"{where}: a pose is (x, y, z) and a quaternion (x, y, z, w)")
                _finite(list(p) + list(q), f"{where} pose")
                if abs(math.sqrt(sum(c * c for c in q)) - 1.0) > 1e-3:
                    raise ProgramError(f"{where}: the orientation {tuple(q)} is not a unit quaternion")
                _finite(list(s.seed.values()), f"{where} seed")
            elif isinstance(s, JointKeyframe):
                if not s.joints:
                    raise ProgramError(f"{where}: a joint keyframe needs joint angles")
                _finite(list(s.joints.values()), f"{where} joints")
                if not s.duration > 0:
                    raise ProgramError(f"{where}: duration must be > 0 s, got {s.duration}")
            elif not isinstance(s, GripperStep):
                raise ProgramError(f"{where}: unknown step {s!r}")


@dataclass(frozen=True)
class TaughtAction:
    """What one demonstration teaches: *when* (the schema) and *how* (the program)."""

    schema: ActionSchema
    program: Program

    @property
    def name(self) -> str:
        return self.schema.name


def held_reference(steps: Sequence[Step]) -> Optional[tuple[str, float]]:
    """(reference, recorded height) of the object held after ``steps``, or None.

    Held = the last gripper step is a close; the object is the reference of the pose keyframe
    just before that close (the grasp point), unless that pose is relative to the robot base.
    """
    grasp: Optional[PoseKeyframe] = None
    held = None
    for s in steps:
        if isinstance(s, PoseKeyframe):
            grasp = s
        elif isinstance(s, GripperStep):
            held = (grasp.reference, grasp.ref_height) if s.close and grasp and grasp.reference != BASE else None
    return held
