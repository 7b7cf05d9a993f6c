"""Helpers of the physics-core tests (no ROS): worlds, a tiny IK helper, moves.

Imported by name (``from simkit import ...``): several conftest.py files exist in tests/."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient

from baxter_sim.scene import parse_scene
from baxter_sim.world import SimWorld
from iropro_baxter.core import baxter as rm

DOWN_YAW0 = (math.pi, 0.0, 0.0)  # gripper z axis pointing at the table


def make_world(scene: dict[str, Any] | None = None) -> SimWorld:
    """A fresh DIRECT-mode world (one private physics server per world)."""
    return SimWorld(BulletClient(pybullet.DIRECT), parse_scene(scene or {"objects": []}))


def arm_q(w: SimWorld, side: str) -> np.ndarray:
    names, pos, _, _ = w.joint_state()
    return np.array([pos[names.index(n)] for n in rm.arm_joint_names(side)])


def ik(w: SimWorld, side: str, xyz: tuple[float, float, float], yaw: float = 0.0) -> dict[str, float]:
    """Joint angles placing ``<side>_gripper`` at xyz pointing down, rotated by ``yaw`` (tests only)."""
    orn = w.pb.getQuaternionFromEuler((math.pi, 0.0, yaw))
    # <side>_gripper is merged into a pybullet link: solve for that link's frame instead
    link, off_p, off_o = w.link_frame(f"{side}_gripper")
    inv_p, inv_o = w.pb.invertTransform(off_p, off_o)
    xyz, orn = w.pb.multiplyTransforms(xyz, orn, inv_p, inv_o)
    names = rm.arm_joint_names(side)
    movable = sorted(w.joint_index.values())
    lower = [
        w._joint_limits[n][0] if n in w._joint_limits else -1 for n in sorted(w.joint_index, key=w.joint_index.get)
    ]
    upper = [w._joint_limits[n][1] if n in w._joint_limits else 1 for n in sorted(w.joint_index, key=w.joint_index.get)]
    rest = list(w._q)
    sol = w.pb.calculateInverseKinematics(
        w.robot,
        link,
        xyz,
        orn,
        lowerLimits=lower,
        upperLimits=upper,
        jointRanges=[u - l for l, u in zip(lower, upper)],
        restPoses=rest,
        maxNumIterations=500,
        residualThreshold=1e-6,
    )
    by_name = {n: sol[movable.index(w.joint_index[n])] for n in names}
    return by_name


def move_to(
    w: SimWorld,
    side: str,
    xyz: tuple[float, float, float],
    yaw: float = 0.0,
    speed: float = 1.0,
    raw: bool = False,
    max_ticks: int = 1000,
) -> int:
    """Drive the arm (POSITION mode) to an IK solution, refining it twice; returns ticks used."""
    w.arm(side).set_speed_ratio(speed)
    ticks = 0
    for _ in range(3):
        target = ik(w, side, xyz, yaw)
        w.arm(side).set_positions(target, raw=raw)
        goal = np.array([target[n] for n in rm.arm_joint_names(side)])
        while ticks < max_ticks:
            w.step()
            ticks += 1
            if np.max(np.abs(arm_q(w, side) - goal)) < 0.002:
                break
    return ticks


def linear_move(
    w: SimWorld,
    side: str,
    start: tuple[float, float, float],
    end: tuple[float, float, float],
    yaw: float = 0.0,
    steps: int = 10,
) -> None:
    """Straight Cartesian path via IK waypoints (joint-space moves would sweep into objects)."""
    for k in range(1, steps + 1):
        p = tuple(a + (b - a) * k / steps for a, b in zip(start, end))
        move_to(w, side, p, yaw, max_ticks=300)  # type: ignore[arg-type]
