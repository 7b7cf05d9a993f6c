"""The ROS adapter of the :class:`~iropro_baxter.core.ports.RobotIO` port: the Baxter SDK topics.

Why an adapter: teaching and execution only know the port, so the same code records a real
Baxter moved by hand (gravity compensation through the cuff) and the simulator moved by
teleoperation (:func:`~iropro_baxter.core.moves.teleop_to`). This class is that port over
:class:`Robot`, :class:`Limb`, :class:`Gripper` and :class:`IK`; it also offers the optional
abilities (:class:`~iropro_baxter.core.ports.Haltable`, ``Settling``, ``GripperKind``) and the
robot-level calls the executor node needs (``robot``, ``limb``, ``gripper_of``).
Build it through :mod:`iropro_baxter.compose` (it needs ``rospy.init_node`` first).
"""

from __future__ import annotations

from typing import Mapping, Optional

from ..core.geometry import Pose
from .gripper import Gripper
from .ik import IK
from .limb import Limb
from .robot import Robot


class RosRobotIO:
    """:class:`~iropro_baxter.core.ports.RobotIO` over the Baxter SDK topics (real robot or
    baxter_sim); needs ``rospy.init_node``."""

    def __init__(self, enable: bool = True, speed_ratio: float = 0.6) -> None:
        self.robot = Robot()
        if enable:
            self.robot.enable()
        self.ik = IK()
        self._speed = speed_ratio
        self._limbs: dict[str, Limb] = {}
        self._grippers: dict[str, Gripper] = {}

    def limb(self, arm: str) -> Limb:
        if arm not in self._limbs:
            self._limbs[arm] = Limb(arm)
            self._limbs[arm].set_speed_ratio(self._speed)
        return self._limbs[arm]

    def gripper_of(self, arm: str) -> Gripper:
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

    def move_joints(
        self, arm: str, joints: Mapping[str, float], timeout: float = 15.0, threshold: float = 0.008
    ) -> None:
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
