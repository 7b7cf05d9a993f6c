"""A kinematic fake robot + world for pure teaching tests (no ROS, no physics).

The fake arm goes exactly where IK says; IK fails beyond ``reach`` (x in metres). A close grips
the object whose top is within 3 cm of the endpoint and it then follows the endpoint; an open
drops it onto whatever is below. ``detect()`` goes through the same ground-truth → Perceived
function as the simulator's test world.
"""

from __future__ import annotations

import math
from typing import Mapping, Optional

from iropro_baxter.core.geometry import Pose, top_down
from iropro_baxter.core.tabletop import OBJECT_TYPES
from iropro_baxter.core.world import Perceived
from iropro_testbed.ground_truth_world import TABLE_Z, perceived_from_truth

DIMS = {t.perception_type: t.dims for t in OBJECT_TYPES.values()}
KEYS = ("x", "y", "z", "qx", "qy", "qz", "qw")


class FakeRobotWorld:
    def __init__(
        self, objects: Mapping[str, tuple[str, tuple[float, float]]], reach: float = 1.0, sticky: bool = True
    ) -> None:
        self.objects: dict[str, dict] = {}
        for name, (typ, (x, y)) in objects.items():
            d = DIMS[typ]
            self.objects[name] = {
                "type": typ.upper(),
                "position": [x, y, TABLE_Z + d[2] / 2],
                "orientation": [0.0, 0.0, 0.0, 1.0],
                "dims": list(d),
            }
        self.reach, self.sticky = reach, sticky
        self.pose: dict[str, Pose] = {
            a: ((0.6, 0.0 if a == "right" else 0.3, 0.1), top_down()) for a in ("left", "right")
        }
        self.held: dict[str, Optional[str]] = {"left": None, "right": None}
        self.moves: list[tuple[str, tuple[float, float, float]]] = []
        self.gripper_log: list[bool] = []
        self.held_at_close: list[Optional[str]] = []
        self.on_move = None  # optional callback(arm) for cancellation tests
        self.trajectories: list = []  # every follow_trajectory's motion, in order

    # ---------------------------------------------------------------- RobotIO
    def endpoint_pose(self, arm: str) -> Pose:
        return self.pose[arm]

    def joint_angles(self, arm: str) -> dict[str, float]:
        (p, q) = self.pose[arm]
        return {f"{arm}_{k}": v for k, v in zip(KEYS, (*p, *q))}

    def solve_ik(self, arm: str, pose: Pose, seed) -> Optional[dict[str, float]]:  # type: ignore[no-untyped-def]
        if pose[0][0] > self.reach:
            return None
        return {f"{arm}_{k}": float(v) for k, v in zip(KEYS, (*pose[0], *pose[1]))}

    def move_joints(
        self, arm: str, joints: Mapping[str, float], timeout: float = 15.0, threshold: float = 0.01
    ) -> None:
        v = [joints[f"{arm}_{k}"] for k in KEYS]
        old = self.pose[arm][0]
        self.pose[arm] = ((v[0], v[1], v[2]), (v[3], v[4], v[5], v[6]))
        self.moves.append((arm, (v[0], v[1], v[2])))
        h = self.held[arm]
        if h:
            pos = self.objects[h]["position"]
            self.objects[h]["position"] = [pos[i] + v[i] - old[i] for i in range(3)]
        if self.on_move:
            self.on_move(arm)

    def follow_trajectory(self, arm: str, motion, timeout: float = 15.0, threshold: float = 0.01) -> None:  # type: ignore[no-untyped-def]
        """A planned motion: the fake arm jumps to its last point (recorded like a move)."""
        self.trajectories.append(motion)
        self.move_joints(arm, motion.final(), timeout, threshold)

    def gripper(self, arm: str, close: bool) -> bool:
        self.gripper_log.append(close)
        p = self.pose[arm][0]
        if close:
            for name, o in self.objects.items():
                top = (o["position"][0], o["position"][1], o["position"][2] + o["dims"][2] / 2)
                if math.dist(top, p) < 0.03 and self.sticky:
                    self.held[arm] = name
            self.held_at_close.append(self.held[arm])
            return self.held[arm] is not None
        h, self.held[arm] = self.held[arm], None
        if h:
            self._drop(h)
        return True

    def hold(self, arm: str) -> None:
        pass

    def _drop(self, name: str) -> None:
        o = self.objects[name]
        x, y = o["position"][:2]
        floor = TABLE_Z
        for other, b in self.objects.items():
            if other != name and math.dist((x, y), b["position"][:2]) < 0.07:
                floor = max(floor, b["position"][2] + b["dims"][2] / 2)
        o["position"][2] = floor + o["dims"][2] / 2

    # ------------------------------------------------------------ WorldSource
    def truth(self) -> dict:
        return {"objects": self.objects, "grasped": dict(self.held), "time": 0.0}

    def detect(self) -> Perceived:
        return perceived_from_truth(self.truth())

    def teleop(self, arm: str, xyz: tuple[float, float, float]) -> None:
        """The 'user' moves the arm (a fake teleoperation)."""
        sol = self.solve_ik(arm, (xyz, top_down()), None)
        assert sol is not None
        self.move_joints(arm, sol)
