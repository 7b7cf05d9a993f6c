"""The ports of the core: what teaching, execution and the GUI need from the outside world.

Why ports: teaching and execution are the product's logic, and they must run the same against a
real Baxter, the emulator and the kinematic fakes of the unit tests. They therefore depend on
these interfaces only; the ROS implementations live in :mod:`iropro_baxter.robot`
(:class:`~iropro_baxter.robot.io.RosRobotIO`, :class:`~iropro_baxter.robot.clear_view.ClearViewWorld`),
the planner is :class:`~iropro_baxter.core.planning.planner.Planner`, and
:mod:`iropro_baxter.compose` is the one place that plugs implementations into the ports.

The protocols are structural (``typing.Protocol``): a test fake implements them by having the
methods, without inheriting from anything. Optional robot abilities (halt/resume, settle, the
gripper's kind) are separate protocols; :mod:`iropro_baxter.core.moves` uses them when an IO has
them and degrades gracefully when it does not (a fake never needs to halt).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable, Mapping, Optional, Protocol, runtime_checkable

from .geometry import Pose
from .world import Perceived

if TYPE_CHECKING:  # the planner's types only: a robot port must not pull in the planning package
    from .domain import Domain, Problem
    from .planning.planner import PlanResult

#: A joint configuration: joint name (``right_s0`` ...) → angle (rad).
Joints = dict[str, float]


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
        """Joint angles that put the gripper at ``pose`` (None: unreachable), starting from ``seed``."""
        ...

    def move_joints(self, arm: str, joints: Mapping[str, float], timeout: float, threshold: float) -> None:
        """Move and wait for arrival; raises (e.g. MotionTimeout, a TimeoutError) when the arm does not arrive."""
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
    """Anything that can perceive the scene now (perception, the test bed's ground truth, a fake)."""

    def detect(self) -> Perceived: ...


#: A world source as a plain callable (what :class:`~iropro_baxter.execution.plan_executor.PlanExecutor` takes).
Detect = Callable[[], Perceived]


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


__all__ = ["RobotIO", "Haltable", "Settling", "GripperKind", "WorldSource", "Detect", "TaskPlanner", "Joints"]
