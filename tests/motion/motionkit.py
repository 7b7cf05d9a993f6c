"""Helpers of the motion tests and benchmark: the simulator's IK (tests only), scenes of boxes.

Imported by name (``from motionkit import ...``). The product never imports baxter_sim; tests
and benchmarks may, to get real joint configurations for gripper poses.
"""

from __future__ import annotations

import random
import tempfile
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

from baxter_sim.ik import IKSolver
from iropro_baxter.core import baxter as rm
from iropro_baxter.core.geometry import Pose, gripper_down_tilted
from iropro_baxter.core.planning_scene import Box, PlanningScene
from iropro_baxter.core.ports import ArmTrajectory
from iropro_baxter.core.tabletop import OBJECT_TYPES, TABLE

TABLE_TOP = TABLE.top_z
DIMS = {t.perception_type: t.dims for t in OBJECT_TYPES.values()}


def ik_solver(robot: rm.RobotConfig | None = None) -> IKSolver:
    """The simulator's IK service solver on a private client (tests and benchmarks only)."""
    path = Path(tempfile.mkdtemp(prefix="motion_ik_")) / "baxter.urdf"
    return IKSolver(rm.write_urdf(path, robot or rm.RobotConfig()))


def ik(
    solver: IKSolver,
    arm: str,
    xyz: Sequence[float],
    yaw: float = 0.0,
    pitch: float = 0.0,
    seed: Sequence[float] | None = None,
) -> list[float]:
    """Joint angles with the gripper endpoint at ``xyz`` pointing down (turned by yaw, tilted by
    pitch); AssertionError when unreachable."""
    names = rm.arm_joint_names(arm)
    r = solver.solve(arm, xyz, gripper_down_tilted(yaw, pitch), user_seed=dict(zip(names, seed)) if seed else None)
    assert r.valid, f"no IK for the {arm} arm at {tuple(xyz)}"
    return [r.joints[n] for n in names]


def stack(
    names: Sequence[str],
    types: Sequence[str],
    xy: Sequence[float],
    position: str | None = "posM",
    yaw_q: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0),
) -> dict[str, Box]:
    """Boxes standing on each other at ``xy``, the lowest on ``position`` (None: on the bare table)."""
    out: dict[str, Box] = {}
    z, below = TABLE_TOP, position
    for n, t in zip(names, types):
        d = DIMS[t]
        out[n] = Box(n, t, (float(xy[0]), float(xy[1]), z + d[2] / 2 + 0.0005), yaw_q, d, below)
        z += d[2] + 0.0005
        below = n
    return out


def scene_of(objects: dict[str, Box], robot: rm.RobotConfig | None = None) -> PlanningScene:
    return PlanningScene(objects=objects, robot=robot or rm.RobotConfig())


class SolverIO:
    """The simulator's IK solver as a robot (claw left, suction right) whose arm arrives up to
    ``noise`` rad off each joint of where it is sent; ``service`` (set by the test) gives the
    endpoint by forward kinematics. ``followed``: (label, duration) of every motion streamed."""

    def __init__(self, solver: IKSolver, noise: float = 0.0, seed: int = 0) -> None:
        self.solver, self.noise, self.rng = solver, noise, random.Random(seed)
        self.q = {s: dict(zip(rm.arm_joint_names(s), rm.for_side(s, rm.NEUTRAL))) for s in rm.SIDES}
        self.service: Any = None
        self.followed: list[tuple[str, float]] = []

    def joint_angles(self, arm: str) -> dict[str, float]:
        return dict(self.q[arm])

    def solve_ik(self, arm: str, pose: Pose, seed: Optional[Mapping[str, float]]) -> Optional[dict[str, float]]:
        r = self.solver.solve(arm, pose[0], pose[1], user_seed=dict(seed) if seed else None)
        return dict(r.joints) if r.valid else None

    def endpoint_pose(self, arm: str) -> Pose:
        assert self.service is not None, "set io.service to the MotionService first"
        return self.service.endpoint(arm, self.q[arm])

    def follow_trajectory(self, arm: str, motion: ArmTrajectory, timeout: float, threshold: float) -> None:
        self.followed.append((motion.label, motion.duration))
        self.q[arm] = {n: v + self.rng.uniform(-self.noise, self.noise) for n, v in motion.final().items()}

    def gripper_type(self, arm: str) -> str:
        return "electric" if arm == "left" else "suction"
