"""Poses and quaternions, the one place where quaternion conventions are converted.

Conventions: ROS messages and pybullet store quaternions as (x, y, z, w); viser uses
(w, x, y, z). Every function here takes and returns **xyzw** unless its name says ``wxyz``.
A pose is (position xyz, quaternion xyzw); ``T_a_b`` is the pose of frame b in frame a.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
Pose = tuple[Vec3, Quat]


def xyzw_to_wxyz(q: Sequence[float]) -> tuple[float, float, float, float]:
    """ROS/pybullet order → viser order."""
    x, y, z, w = q
    return (w, x, y, z)


def wxyz_to_xyzw(q: Sequence[float]) -> Quat:
    """viser order → ROS/pybullet order."""
    w, x, y, z = q
    return (x, y, z, w)


def normalize(q: Sequence[float]) -> Quat:
    n = math.sqrt(sum(c * c for c in q))
    if not math.isfinite(n) or n < 1e-12:
        raise ValueError(f"quaternion {tuple(q)} has no direction (norm {n}); give a unit quaternion")
    x, y, z, w = (c / n for c in q)
    return (x, y, z, w)


def quat_multiply(a: Sequence[float], b: Sequence[float]) -> Quat:
    """Hamilton product a ⊗ b (apply b first, then a)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quat_conjugate(q: Sequence[float]) -> Quat:
    x, y, z, w = q
    return (-x, -y, -z, w)


def quat_from_euler(roll: float, pitch: float, yaw: float) -> Quat:
    """Fixed-axis roll (x), pitch (y), yaw (z), applied in that order (as pybullet and tf)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def quat_to_matrix(q: Sequence[float]) -> np.ndarray:
    x, y, z, w = normalize(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def rotate(q: Sequence[float], v: Sequence[float]) -> Vec3:
    r = quat_to_matrix(q) @ np.asarray(v, dtype=float)
    return (float(r[0]), float(r[1]), float(r[2]))


def compose(a: Pose, b: Pose) -> Pose:
    """T_x_b = T_x_a · T_a_b."""
    (pa, qa), (pb, qb) = a, b
    r = rotate(qa, pb)
    return ((pa[0] + r[0], pa[1] + r[1], pa[2] + r[2]), normalize(quat_multiply(qa, qb)))


def inverse(a: Pose) -> Pose:
    p, q = a
    qi = quat_conjugate(q)
    r = rotate(qi, p)
    return ((-r[0], -r[1], -r[2]), qi)


def angle_between(a: Sequence[float], b: Sequence[float]) -> float:
    """Rotation angle (rad) between two orientations, in [0, π]."""
    dot = abs(sum(x * y for x, y in zip(normalize(a), normalize(b))))
    return 2.0 * math.acos(min(1.0, dot))


def top_down(yaw: float = 0.0) -> Quat:
    """Gripper z axis pointing straight down at the table, turned by ``yaw`` about the vertical."""
    return quat_from_euler(math.pi, 0.0, yaw)


def gripper_down_tilted(yaw: float = 0.0, pitch: float = 0.0) -> Quat:
    """:func:`top_down` with the tool axis tilted by ``pitch`` from pointing down towards +x
    (away from the robot; π/2 is a horizontal side grasp), then turned by ``yaw``. The fingers
    keep closing along the horizontal, so a side grasp pinches an object's left and right faces."""
    tilt = quat_from_euler(0.0, -pitch, 0.0)
    return quat_multiply(quat_from_euler(0.0, 0.0, yaw), quat_multiply(tilt, top_down(0.0)))


def tool_axis(q: Sequence[float]) -> Vec3:
    """The gripper's approach (z) axis in the base frame."""
    return rotate(q, (0.0, 0.0, 1.0))


def back_along_tool(pose: Pose, d: float) -> Pose:
    """``pose`` moved ``d`` back along the gripper's approach axis (up, for a top-down gripper):
    where a grasp is approached from and a released object is left along."""
    (x, y, z), q = pose
    a = tool_axis(q)
    return ((x - d * a[0], y - d * a[1], z - d * a[2]), q)


def slerp(a: Sequence[float], b: Sequence[float], t: float) -> Quat:
    """Spherical interpolation from ``a`` (t=0) to ``b`` (t=1) the short way round (xyzw).

    Straight-line moves interpolate the orientation with this so a wrist turn is spread over the
    waypoints instead of happening at the first one.
    """
    qa, qb = normalize(a), normalize(b)
    dot = sum(x * y for x, y in zip(qa, qb))
    if dot < 0.0:  # q and -q are the same rotation: take the shorter arc
        qb, dot = tuple(-c for c in qb), -dot  # type: ignore[assignment]
    if dot > 0.9995:  # nearly equal: linear interpolation is exact enough and avoids 0/0
        return normalize([x + (y - x) * t for x, y in zip(qa, qb)])
    theta = math.acos(dot)
    s = math.sin(theta)
    wa, wb = math.sin((1.0 - t) * theta) / s, math.sin(t * theta) / s
    return normalize([wa * x + wb * y for x, y in zip(qa, qb)])


def turned_about_vertical(q: Sequence[float], angle: float) -> Quat:
    """``q`` turned by ``angle`` about the base's vertical axis (e.g. π for a two-finger claw,
    which grips the same way turned half a turn)."""
    return quat_multiply(quat_from_euler(0.0, 0.0, angle), q)
