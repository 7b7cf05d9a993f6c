"""Client of the SDK IK service ``/ExternalTools/<side>/PositionKinematicsNode/IKService``."""

from __future__ import annotations

from typing import Mapping, Optional, Sequence

import rospy
from baxter_core_msgs.srv import SolvePositionIK, SolvePositionIKRequest
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from ..core.baxter import SIDES
from .wait import ServiceLost

SERVICE = "/ExternalTools/{side}/PositionKinematicsNode/IKService"
SEED_AUTO, SEED_USER, SEED_CURRENT, SEED_NS_MAP = 0, 1, 2, 3


class IK:
    """Inverse kinematics of the ``<side>_gripper`` endpoint in frame ``base``."""

    def __init__(self, timeout: float = 5.0) -> None:
        self._proxies: dict[str, rospy.ServiceProxy] = {}
        self._timeout = timeout

    def _proxy(self, side: str) -> rospy.ServiceProxy:
        if side not in SIDES:
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        if side not in self._proxies:
            name = SERVICE.format(side=side)
            try:
                rospy.wait_for_service(name, timeout=self._timeout)
            except rospy.ROSException as e:
                raise ServiceLost(
                    f"robot lost: the IK service {name} is not available after {self._timeout:.1f} s "
                    f"({e}); is the robot or baxter_sim running?"
                ) from None
            self._proxies[side] = rospy.ServiceProxy(name, SolvePositionIK, persistent=True)
        return self._proxies[side]

    def solve(
        self,
        side: str,
        position: Sequence[float],
        orientation_xyzw: Sequence[float],
        seed: Optional[Mapping[str, float]] = None,
        seed_mode: int = SEED_AUTO,
    ) -> Optional[dict[str, float]]:
        """Joint angles reaching the pose, or None when the robot reports no valid solution."""
        req = SolvePositionIKRequest()
        ps = PoseStamped()
        ps.header.frame_id = "base"
        ps.header.stamp = rospy.Time.now()
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = map(float, position)
        o = ps.pose.orientation
        o.x, o.y, o.z, o.w = map(float, orientation_xyzw)
        req.pose_stamp.append(ps)
        if seed:
            req.seed_angles.append(JointState(name=list(seed), position=[float(v) for v in seed.values()]))
        req.seed_mode = seed_mode
        try:
            resp = self._proxy(side)(req)
        except rospy.ServiceException as e:
            self._proxies.pop(side, None)  # the persistent connection broke
            if "responded with an error" in str(e):
                raise
            try:  # the robot may have restarted since the last call: one fresh connection
                resp = self._proxy(side)(req)
            except rospy.ServiceException as e2:
                self._proxies.pop(side, None)
                raise ServiceLost(f"robot lost: the IK service of the {side} arm stopped answering ({e2})") from None
        if not resp.isValid or not resp.isValid[0]:
            return None
        js = resp.joints[0]
        return dict(zip(js.name, js.position))
