"""The ports of the core: what teaching, execution and the GUI need from the outside world.

Why ports: teaching and execution are the product's logic, and they must run the same against a
real Baxter, the emulator and the kinematic fakes of the unit tests. They therefore depend on
these interfaces only; the ROS implementations live in :mod:`iropro_baxter.robot`
(:class:`~iropro_baxter.robot.io.RosRobotIO`, :class:`~iropro_baxter.robot.clear_view.ClearViewWorld`),
the planner is :class:`~iropro_baxter.core.planning.planner.Planner`, collision-free motion is
:class:`~iropro_baxter.motion.service.MotionService` (:class:`MotionPort`), and
:mod:`iropro_baxter.compose` is the one place that plugs implementations into the ports.

The protocols are structural (``typing.Protocol``): a test fake implements them by having the
methods, without inheriting from anything. Optional robot abilities (halt/resume, settle, the
gripper's kind) are separate protocols; :mod:`iropro_baxter.core.moves` uses them when an IO has
them and degrades gracefully when it does not (a fake never needs to halt).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Iterable, Mapping, Optional, Protocol, Sequence, runtime_checkable

from .geometry import Pose
from .world import Landmark, Perceived

if TYPE_CHECKING:  # types only: a robot port must not pull in the planning package (or numpy)
    from .domain import Domain, Problem
    from .planning.planner import PlanResult
    from .planning_scene import PlanningScene
    from .trajectory import Trajectory

#: A joint configuration: joint name (``right_s0`` ...) → angle (rad).
Joints = dict[str, float]


@dataclass(frozen=True)
class ArmTrajectory:
    """One planned arm motion, ready to stream: the joint names (the order of the trajectory's
    positions) and the time-parameterised trajectory (:class:`~iropro_baxter.core.trajectory.Trajectory`:
    rest at both ends, all joints on one path, within the velocity limits at its speed ratio).

    ``label`` says what the motion is for ("approach obj"), for messages and logs; ``checked``
    is False only for the unchecked stand-in of kinematic fakes (:class:`~iropro_baxter.core.moves.UncheckedMotion`).
    """

    arm: str
    names: tuple[str, ...]
    trajectory: Trajectory
    label: str = ""
    checked: bool = True

    @property
    def duration(self) -> float:
        return float(self.trajectory.duration)

    def start(self) -> Joints:
        """The first point (where the arm must be when streaming starts)."""
        return dict(zip(self.names, self.trajectory.at(0.0).positions))

    def final(self) -> Joints:
        """The last point: where the arm rests at the end."""
        return dict(zip(self.names, self.trajectory.at(self.trajectory.duration).positions))


class RobotIO(Protocol):
    """What teaching and execution need from a robot (one implementation per robot kind).

    ``arm`` is ``'left'`` or ``'right'``; poses are (position, quaternion xyzw) in the robot's base
    frame (see :mod:`iropro_baxter.core.geometry`).
    """

    def endpoint_pose(self, arm: str) -> Pose:
        """The gripper's pose now (read from the robot's state, however the arm got there)."""
        ...

    def joint_angles(self, arm: str) -> Joints:
        """The arm's joint angles now."""
        ...

    def gripper(self, arm: str, close: bool) -> bool:
        """Actuate and wait; returns True when holding something after a close (or opened)."""
        ...

    def solve_ik(self, arm: str, pose: Pose, seed: Optional[Mapping[str, float]]) -> Optional[Joints]:
        """Joint angles that put the gripper at ``pose`` (None: unreachable), starting from ``seed``.

        None means no seed solved it: like the SDK's SEED_AUTO, an IO tries ``seed`` first and
        then its own seeds (the current joints, a stock set), so asking again without a seed
        cannot succeed where this failed (and an unreachable pose is the expensive answer)."""
        ...

    def move_joints(self, arm: str, joints: Mapping[str, float], timeout: float, threshold: float) -> None:
        """Move and wait for arrival; raises (e.g. MotionTimeout, a TimeoutError) when the arm does not arrive."""
        ...

    def follow_trajectory(self, arm: str, motion: ArmTrajectory, timeout: float, threshold: float) -> None:
        """Execute a planned trajectory as one smooth motion (set-points streamed along it, no stop
        per waypoint), then wait until every joint is within ``threshold`` rad of its last point.
        ``timeout`` (s) is allowed beyond the trajectory's duration. Raises as :meth:`move_joints`
        (a TimeoutError; also when halted part-way)."""
        ...

    def hold(self, arm: str) -> None:
        """Stop where the arm is (used on cancel)."""
        ...


@runtime_checkable
class Haltable(Protocol):
    """A robot that can be stopped mid-move from another thread (the STOP button)."""

    def halt(self, arm: str) -> None:
        """Hold now, also mid-move; moves are refused until :meth:`resume`."""
        ...

    def resume(self, arm: str) -> None:
        """Lift a :meth:`halt`: moves are accepted again."""
        ...


@runtime_checkable
class Settling(Protocol):
    """A robot whose arm swings a little after arriving (a real or simulated one, not a fake)."""

    def settle(self, arm: str) -> bool:
        """Wait (briefly) until ``arm`` is still; True when it is."""
        ...


@runtime_checkable
class GripperKind(Protocol):
    """A robot that knows which gripper each arm carries."""

    def gripper_type(self, arm: str) -> Optional[str]:
        """``'electric'`` (a two-finger claw), ``'suction'`` or None (unknown)."""
        ...


class WorldSource(Protocol):
    """Anything that can perceive the scene now (perception, the test bed's ground truth, a fake).

    One may also have ``will_move(arm) -> bool`` (the clear-view world): told which arm is about
    to be used by a demonstration or a plan step, so that its next detection moves the other arm
    out of the way (True: it will, so an earlier detection must not be reused)."""

    def detect(self) -> Perceived: ...


class DemoRecording(Protocol):
    """One demonstration being recorded (what :meth:`DemoRecorder.start` returns)."""

    def finish(self, after: Perceived) -> str:
        """Add the detection after the demonstration (O2), close the recording; returns its path."""
        ...

    def discard(self) -> None:
        """Stop and delete the recording (a cancelled demonstration)."""
        ...


class DemoRecorder(Protocol):
    """Records the robot side of every demonstration (README "Recording every demonstration").

    Why a port: a researcher reproducing a study needs what the robot did while it was shown an
    action, not only the keyframes kept; on ROS that is a rosbag of the joint, endpoint and gripper
    states and the two detections (:class:`iropro_baxter.robot.demo_bag.BagRecorder`), while the
    Teacher and the unit tests' fakes stay free of rospy.
    """

    def start(self, path: str, arm: str, before: Perceived) -> DemoRecording:
        """Start recording to the file ``path`` (its folder is created), beginning with O1; raises
        :class:`~iropro_baxter.core.errors.IroproRobotError` (in words) when it cannot."""
        ...


#: A world source as a plain callable (what :class:`~iropro_baxter.execution.plan_executor.PlanExecutor` takes).
Detect = Callable[[], Perceived]


class MotionPort(Protocol):
    """Collision-free arm motion over the planning scene (issue 15); what execution, teleoperation
    and the clear-view moves plan through. Every method raises an
    :class:`~iropro_baxter.core.errors.IroproRobotError` naming the obstacle ("the path to posB is
    blocked by cube2 on posM") *before* anything moves; nothing here moves the arm.

    Joints are name → angle; a goal may name fewer joints than the arm has (the others keep
    their start value).
    """

    def scene(self, landmarks: Optional[Mapping[str, Landmark]] = None) -> Optional[PlanningScene]:
        """The planning scene now: the latest detection (the one whose landmarks these are, when
        given), what the grippers carry, both arms' current joints. None: this port checks nothing."""
        ...

    def transit(
        self,
        arm: str,
        start: Mapping[str, float],
        goal: Mapping[str, float],
        scene: Optional[PlanningScene],
        *,
        label: str,
    ) -> ArmTrajectory:
        """A collision-free joint motion (no contact allowed with anything)."""
        ...

    def line(
        self,
        arm: str,
        waypoints: Sequence[Mapping[str, float]],
        scene: Optional[PlanningScene],
        *,
        allow: Iterable[str] = (),
        label: str,
    ) -> ArmTrajectory:
        """A straight Cartesian segment given as IK waypoints (~1 cm apart; the first is where the
        arm starts), checked densely; ``allow``: scene names it may touch (the object grasped or
        placed on, only on a grasp's or place's own approach and retreat)."""
        ...

    def endpoint(self, arm: str, joints: Mapping[str, float]) -> Pose:
        """The gripper endpoint's pose at ``joints`` (forward kinematics)."""
        ...

    def blocked_by(
        self, arm: str, joints: Mapping[str, float], scene: Optional[PlanningScene], allow: Iterable[str] = ()
    ) -> Optional[str]:
        """What ``arm`` at ``joints`` would touch, in words ('cube2 on posM', "the robot's torso"),
        or None when the configuration is free (contacts with ``allow`` ignored)."""
        ...

    def touching(self, arm: str, joints: Mapping[str, float], scene: Optional[PlanningScene]) -> tuple[str, ...]:
        """Scene names (objects, ``table``) that ``arm`` or its load is within the safety margin of
        at ``joints``: what a user's move onto an object grasps or sets down on."""
        ...


class TaskPlanner(Protocol):
    """A task planner: PDDL planning with distinct outcomes, validated plans and a diagnosis."""

    def plan(self, domain: Domain, problem: Problem, mode: str = "auto", timeout: float = 10.0) -> PlanResult:
        """Plan ``problem`` in ``domain``; never raises for a planning failure (see ``PlanResult.outcome``)."""
        ...

    def cancel(self) -> None:
        """Abort a running search (from another thread: a STOP)."""
        ...

    def close(self) -> None:
        """Release the planner's resources (its worker process)."""
        ...


__all__ = [
    "RobotIO",
    "Haltable",
    "Settling",
    "GripperKind",
    "WorldSource",
    "DemoRecorder",
    "DemoRecording",
    "Detect",
    "TaskPlanner",
    "Joints",
    "ArmTrajectory",
    "MotionPort",
]
