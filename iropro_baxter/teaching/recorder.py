"""Recording a keyframe demonstration from the robot's own state, and sim teleoperation.

Why through :class:`RobotIO`: the recorder only reads the endpoint pose (``endpoint_state``) and the
joint angles (``joint_states``) and sends gripper commands, so the same code records a real
Baxter moved by hand (gravity compensation through the cuff) and the simulator moved by
teleoperation (:func:`teleop_to`: target pose → IK → joint commands). :class:`RosRobotIO` is the
ROS implementation over :mod:`iropro_baxter.robot`; tests use a fake with the same methods.
"""

from __future__ import annotations

import math
from typing import Mapping, Optional, Protocol, Sequence

from ..core.actions.program import (BASE, NEAREST_CUTOFF, GripperStep, JointKeyframe, PoseKeyframe, Program,
                                    ProgramError, make_pose_keyframe, rereference)
from ..core.geometry import Pose
from ..core.world import Landmark


class RobotIO(Protocol):
    """What teaching and execution need from a robot (one implementation per robot kind)."""

    def endpoint_pose(self, arm: str) -> Pose: ...

    def joint_angles(self, arm: str) -> dict[str, float]: ...

    def gripper(self, arm: str, close: bool) -> bool:
        """Actuate and wait; returns True when holding something after a close (or opened)."""
        ...

    def solve_ik(self, arm: str, pose: Pose, seed: Optional[Mapping[str, float]]) -> Optional[dict[str, float]]: ...

    def move_joints(self, arm: str, joints: Mapping[str, float], timeout: float, threshold: float) -> None:
        """Move and wait for arrival; raises (e.g. MotionTimeout) when the arm does not arrive."""
        ...

    def hold(self, arm: str) -> None:
        """Stop where the arm is (used on cancel)."""
        ...


class RosRobotIO:
    """:class:`RobotIO` over the Baxter SDK topics (real robot or baxter_sim); needs ``rospy.init_node``."""

    def __init__(self, enable: bool = True, speed_ratio: float = 0.6) -> None:
        from ..robot import IK, Robot

        self.robot = Robot()
        if enable:
            self.robot.enable()
        self.ik = IK()
        self._speed = speed_ratio
        self._limbs: dict = {}
        self._grippers: dict = {}

    def limb(self, arm: str):  # type: ignore[no-untyped-def]
        from ..robot import Limb

        if arm not in self._limbs:
            self._limbs[arm] = Limb(arm)
            self._limbs[arm].set_speed_ratio(self._speed)
        return self._limbs[arm]

    def gripper_of(self, arm: str):  # type: ignore[no-untyped-def]
        from ..robot import Gripper

        if arm not in self._grippers:
            g = Gripper(arm)
            g.calibrate()
            self._grippers[arm] = g
        return self._grippers[arm]

    def gripper_type(self, arm: str) -> Optional[str]:
        return self.gripper_of(arm).type()

    def endpoint_pose(self, arm: str) -> Pose:
        return self.limb(arm).endpoint_pose()

    def joint_angles(self, arm: str) -> dict[str, float]:
        return self.limb(arm).joint_angles()

    def gripper(self, arm: str, close: bool) -> bool:
        g = self.gripper_of(arm)
        if not close:
            return g.open(block=True)
        g.close(block=True, timeout=3.0)
        return g.vacuum() if g.type() == "suction" else g.settled_grip()

    def solve_ik(self, arm: str, pose: Pose, seed: Optional[Mapping[str, float]]) -> Optional[dict[str, float]]:
        return self.ik.solve(arm, pose[0], pose[1], seed=dict(seed) if seed else self.joint_angles(arm))

    def move_joints(self, arm: str, joints: Mapping[str, float], timeout: float = 15.0,
                    threshold: float = 0.008) -> None:
        self.limb(arm).move_to_joint_positions(dict(joints), timeout=timeout, threshold=threshold)

    def settle(self, arm: str) -> bool:
        """Wait (≤ 1 s) until ``arm`` is still; see :meth:`Limb.settle`."""
        return self.limb(arm).settle()

    def hold(self, arm: str) -> None:
        limb = self.limb(arm)
        limb.set_joint_positions(limb.joint_angles())

    def halt(self, arm: str) -> None:
        """Hold now, also mid-move (from another thread: a stop button); moves refused until resume."""
        self.limb(arm).halt()

    def resume(self, arm: str) -> None:
        self.limb(arm).resume()


def resume_arm(io: RobotIO, arm: str) -> None:
    """Lift a STOP's halt on ``arm`` (an IO without ``halt``/``resume`` never halts). Called where
    a motion starts on purpose: a program run, the user's next gizmo move or detection."""
    resume = getattr(io, "resume", None)
    if resume is not None:
        resume(arm)


def teleop_to(io: RobotIO, arm: str, position: Sequence[float], orientation: Sequence[float],
              linear_steps: int = 0, timeout: float = 15.0) -> None:
    """Simulator teleoperation: drive the endpoint to a pose (straight line with ``linear_steps`` > 0).

    This is how a scripted "user" moves the simulated arm; the recorder then reads the pose back
    from the state topics exactly as it would on a robot moved by hand.
    """
    target = tuple(position) + tuple(orientation)
    if len(tuple(position)) != 3 or len(tuple(orientation)) != 4 or not all(
            isinstance(c, (int, float)) and math.isfinite(c) for c in target):
        raise ProgramError(f"teleoperation: the target pose must be 3 + 4 finite numbers, got {target}; "
                           "drag the gizmo back over the table")
    start = io.endpoint_pose(arm)[0]
    n = max(1, linear_steps)
    seed = io.joint_angles(arm)
    for k in range(1, n + 1):
        t = k / n if linear_steps else 1.0
        p = tuple(s + (e - s) * t for s, e in zip(start, position))
        sol = io.solve_ik(arm, (p, tuple(orientation)), seed)  # type: ignore[arg-type]
        if sol is None:
            raise ProgramError(f"teleoperation: no IK solution for the {arm} arm at "
                               f"{tuple(round(c, 3) for c in p)}; the pose is out of reach: move the target "
                               "closer to the robot or use the other arm")
        io.move_joints(arm, sol, timeout, 0.004 if k == n else 0.01)
        seed = sol


class Recorder:
    """Builds a :class:`Program` while the user demonstrates.

    ``landmarks`` is the scene perceived before the demonstration (O1): poses are stored relative
    to where the landmarks were when the user showed the motion (iRoPro used the previous step's
    scene; with one detection per demonstration this is O1).
    """

    def __init__(self, io: RobotIO, arm: str, landmarks: Mapping[str, Landmark],
                 cutoff: float = NEAREST_CUTOFF) -> None:
        self.io, self.arm, self.landmarks, self.cutoff = io, arm, dict(landmarks), cutoff
        self.program = Program(arm)
        self.program.validate()

    def save_pose(self, reference: Optional[str] = None) -> PoseKeyframe:
        """Read the current gripper pose and joints; store relative to ``reference``.

        None → nearest landmark within the cutoff, else the robot base; ``'base'`` → the base.
        """
        if reference not in (None, BASE) and reference not in self.landmarks:
            raise ProgramError(f"reference {reference!r} is not a detected landmark; choose 'base' or one of "
                               f"{sorted(self.landmarks)}")
        step = make_pose_keyframe(self.io.endpoint_pose(self.arm), self.io.joint_angles(self.arm),
                                  self.landmarks, reference, self.cutoff)
        self.program = self.program.append(step)
        return step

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
            raise ProgramError(f"keyframe {index + 1}: {reference!r} is not a detected landmark; choose 'base' "
                               f"or one of {sorted(self.landmarks)}")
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
