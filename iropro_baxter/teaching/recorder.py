"""Recording a keyframe demonstration from the robot's own state.

Why through the :class:`~iropro_baxter.core.ports.RobotIO` port: the recorder only reads the
endpoint pose (``endpoint_state``) and the joint angles (``joint_states``) and sends gripper
commands, so the same code records a real Baxter moved by hand (gravity compensation through the
cuff) and the simulator moved by teleoperation (:func:`~iropro_baxter.core.moves.teleop_to`:
target pose → IK → joint commands). The ROS implementation is
:class:`~iropro_baxter.robot.io.RosRobotIO`; tests use a fake with the same methods.
"""

from __future__ import annotations

from typing import Mapping, Optional

from ..core.actions.program import BASE, GripperStep, JointKeyframe, PoseKeyframe, Program, ProgramError
from ..core.ports import RobotIO
from ..core.poses import NEAREST_CUTOFF, make_pose_keyframe, rereference
from ..core.world import Landmark


class Recorder:
    """Builds a :class:`Program` while the user demonstrates.

    ``landmarks`` is the scene perceived before the demonstration (O1): poses are stored relative
    to where the landmarks were when the user showed the motion (iRoPro used the previous step's
    scene; with one detection per demonstration this is O1).
    """

    def __init__(
        self, io: RobotIO, arm: str, landmarks: Mapping[str, Landmark], cutoff: float = NEAREST_CUTOFF
    ) -> None:
        self.io, self.arm, self.landmarks, self.cutoff = io, arm, dict(landmarks), cutoff
        self.program = Program(arm)
        self.program.validate()

    def save_pose(self, reference: Optional[str] = None) -> PoseKeyframe:
        """Read the current gripper pose and joints; store relative to ``reference``.

        None → nearest landmark within the cutoff, else the robot base; ``'base'`` → the base.
        Returns the step *as stored*: a place pose has lost the held object's height
        (:meth:`Program.append`), and a message built from the unstored step said a pose 4 cm
        (a BASE's height) higher than the one kept (issue 16).
        """
        if reference not in (None, BASE) and reference not in self.landmarks:
            raise ProgramError(
                f"reference {reference!r} is not a detected landmark; choose 'base' or one of {sorted(self.landmarks)}"
            )
        step = make_pose_keyframe(
            self.io.endpoint_pose(self.arm), self.io.joint_angles(self.arm), self.landmarks, reference, self.cutoff
        )
        self.program = self.program.append(step)
        return self.program.steps[-1]  # type: ignore[return-value]

    def gripper(self, close: bool) -> bool:
        """Actuate now (the user sees the effect) and record the command."""
        ok = self.io.gripper(self.arm, close)
        self.program = self.program.append(GripperStep(close))
        return ok

    def save_joints(self, duration: float = 3.0) -> JointKeyframe:
        step = JointKeyframe(self.io.joint_angles(self.arm), duration)
        self.program = self.program.append(step)
        return step

    def set_reference(self, index: int, reference: str) -> PoseKeyframe:
        """Re-express keyframe ``index`` (0-based) relative to another landmark or the base."""
        step = self._pose_step(index)
        if reference != BASE and reference not in self.landmarks:
            raise ProgramError(
                f"keyframe {index + 1}: {reference!r} is not a detected landmark; choose 'base' "
                f"or one of {sorted(self.landmarks)}"
            )
        new = rereference(step, reference, self.landmarks)
        steps = list(self.program.steps)
        steps[index] = new
        self.program = Program(self.arm, tuple(steps))
        return new

    def delete_step(self, index: int) -> None:
        if not 0 <= index < len(self.program.steps):
            raise ProgramError(f"keyframe {index + 1} does not exist; the program has {len(self.program.steps)}")
        steps = list(self.program.steps)
        del steps[index]
        self.program = Program(self.arm, tuple(steps))

    def _pose_step(self, index: int) -> PoseKeyframe:
        if not 0 <= index < len(self.program.steps):
            raise ProgramError(f"keyframe {index + 1} does not exist; the program has {len(self.program.steps)}")
        step = self.program.steps[index]
        if not isinstance(step, PoseKeyframe):
            raise ProgramError(f"keyframe {index + 1} ({step.describe()}) is not a pose; only poses have a reference")
        return step
