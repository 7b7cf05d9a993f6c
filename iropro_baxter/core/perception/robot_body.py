"""The robot's own arms as solid shapes in the base frame, from a URDF and joint angles (pure).

Why here, without pybullet or tf: perception must know where the arms are at the moment of a
cloud to remove the robot's own points (:mod:`.self_filter`) and to tell whether an arm hides a
landmark (:mod:`.occlusion`). The perception node gets the joints from ``/robot/joint_states``
(the real robot and ``baxter_sim`` both publish it; ``/tf`` of the arm links exists only where
robot_state_publisher runs, and ``iropro run`` starts none), the plan executor's process from
its robot IO; both pass plain angles in. The geometry is the URDF's collision primitives, the
same shapes the motion layer checks and the simulated Kinect draws (``baxter_sim`` loads the
URDF without visuals, so pybullet renders the collision shapes), from
:func:`iropro_baxter.core.baxter.build_urdf`, or from ``/robot_description`` on a real robot.

Only links moved by an arm joint are kept: the head, torso and pedestal stand behind the table
(outside the region segmentation looks at) and their collision shapes are meshes. Mesh and
placeholder (<= 1 mm) shapes are skipped.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Literal, Mapping, Sequence

import numpy as np

from ..baxter import SIDES, arm_joint_names

ShapeKind = Literal["box", "cylinder", "sphere"]

#: Collision spheres this small are placeholders in Baxter's URDF (head, screen, sonar ring).
PLACEHOLDER_RADIUS = 0.001


@dataclass(frozen=True)
class Shape:
    """One solid of a link, posed in the base frame.

    ``half``: half extents (box), (radius, radius, half length) (cylinder along its local z),
    or (radius, radius, radius) (sphere). ``rot`` is 3×3 (columns = the shape's axes in base).
    """

    link: str
    arm: str
    kind: ShapeKind
    half: tuple[float, float, float]
    rot: np.ndarray
    pos: np.ndarray

    @property
    def bound(self) -> float:
        """Radius of a sphere round ``pos`` containing the shape (cheap rejection)."""
        return float(np.linalg.norm(self.half)) if self.kind == "box" else math.hypot(self.half[0], self.half[2])


@dataclass(frozen=True)
class _Joint:
    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray  # 4×4
    axis: np.ndarray
    mimic: tuple[str, float, float] | None  # (joint, multiplier, offset)
    limits: tuple[float, float]


@dataclass(frozen=True)
class _LocalShape:
    link: str
    kind: ShapeKind
    half: tuple[float, float, float]
    origin: np.ndarray  # 4×4 in the link frame


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _origin(el: ET.Element | None) -> np.ndarray:
    t = np.eye(4)
    if el is not None:
        t[:3, 3] = [float(v) for v in el.get("xyz", "0 0 0").split()]
        t[:3, :3] = _rpy(*(float(v) for v in el.get("rpy", "0 0 0").split()))
    return t


def _axis_angle(axis: np.ndarray, a: float) -> np.ndarray:
    x, y, z = axis
    c, s, k = math.cos(a), math.sin(a), 1.0 - math.cos(a)
    return np.array(
        [
            [c + x * x * k, x * y * k - z * s, x * z * k + y * s],
            [y * x * k + z * s, c + y * y * k, y * z * k - x * s],
            [z * x * k - y * s, z * y * k + x * s, c + z * z * k],
        ]
    )


def _geometry(g: ET.Element) -> tuple[ShapeKind, tuple[float, float, float]] | None:
    if g.tag == "box":
        sx, sy, sz = (float(v) / 2 for v in g.get("size", "0 0 0").split())
        return "box", (sx, sy, sz)
    if g.tag == "cylinder":
        r, hl = float(g.get("radius", 0)), float(g.get("length", 0)) / 2
        return "cylinder", (r, r, hl)
    if g.tag == "sphere":
        r = float(g.get("radius", 0))
        return None if r <= PLACEHOLDER_RADIUS else ("sphere", (r, r, r))
    return None  # meshes: only the torso and pedestal have them, behind the table


def _joint(j: ET.Element) -> _Joint:
    """One URDF ``<joint>`` (ValueError naming it when it has no parent or child)."""
    parent, child = j.find("parent"), j.find("child")
    if parent is None or child is None:
        raise ValueError(f"robot description: joint {j.get('name')!r} has no <parent> or <child>")
    axis, mim, lim = j.find("axis"), j.find("mimic"), j.find("limit")
    return _Joint(
        j.get("name", ""),
        j.get("type", "fixed"),
        parent.get("link", ""),
        child.get("link", ""),
        _origin(j.find("origin")),
        np.array([float(v) for v in (axis.get("xyz", "1 0 0") if axis is not None else "1 0 0").split()]),
        None
        if mim is None
        else (mim.get("joint", ""), float(mim.get("multiplier", 1.0)), float(mim.get("offset", 0.0))),
        (0.0, 0.0) if lim is None else (float(lim.get("lower", 0.0)), float(lim.get("upper", 0.0))),
    )


class RobotBody:
    """Forward kinematics of a URDF's arms and their collision primitives.

    >>> body = RobotBody.from_urdf(build_urdf())
    >>> shapes = body.shapes({"left_s0": 0.3, ...})   # every arm link's solids in base
    """

    def __init__(self, root: str, joints: Sequence[_Joint], shapes: Sequence[_LocalShape], arm_of: Mapping[str, str]):
        self.root, self._joints, self._shapes, self.arm_of = root, list(joints), list(shapes), dict(arm_of)

    @classmethod
    def from_urdf(cls, text: str, sides: Sequence[str] = SIDES) -> RobotBody:
        """Parse ``text`` (a URDF); ValueError naming what is missing for a text that is no URDF."""
        try:
            urdf = ET.fromstring(text)
        except ET.ParseError as e:
            raise ValueError(f"robot description: not XML ({e}); give the robot's URDF text") from e
        joints = [_joint(el) for el in urdf.findall("joint")]
        children = {j.child for j in joints}
        roots = sorted({j.parent for j in joints} - children)
        if len(roots) != 1:
            raise ValueError(f"robot description: expected one root link, found {roots or 'none'}")
        # order joints parent-first and find which arm moves each link
        by_parent: dict[str, list[_Joint]] = {}
        for j in joints:
            by_parent.setdefault(j.parent, []).append(j)
        arm_joint = {n: s for s in sides for n in arm_joint_names(s)}
        ordered: list[_Joint] = []
        arm_of: dict[str, str] = {}
        stack = [roots[0]]
        while stack:
            parent = stack.pop()
            for jt in by_parent.get(parent, []):
                ordered.append(jt)
                arm = arm_of.get(parent) or arm_joint.get(jt.name, "")
                if arm:
                    arm_of[jt.child] = arm
                stack.append(jt.child)
        shapes: list[_LocalShape] = []
        for link_el in urdf.findall("link"):
            name = link_el.get("name", "")
            if name not in arm_of:
                continue
            for c in link_el.findall("collision"):
                g = c.find("geometry")
                got = _geometry(g[0]) if g is not None and len(g) else None
                if got is not None:
                    shapes.append(_LocalShape(name, got[0], got[1], _origin(c.find("origin"))))
        if not shapes:
            raise ValueError(f"robot description: no collision primitives on the arms of {list(sides)}")
        return cls(roots[0], ordered, shapes, arm_of)

    def link_poses(self, joints: Mapping[str, float]) -> dict[str, np.ndarray]:
        """4×4 pose in the root frame of every link; joints not given are at 0 (mimics follow)."""
        poses = {self.root: np.eye(4)}
        for j in self._joints:
            t = poses[j.parent] @ j.origin
            if j.kind != "fixed":
                q = float(joints.get(j.name, 0.0))
                if j.mimic is not None and j.name not in joints:
                    q = float(joints.get(j.mimic[0], 0.0)) * j.mimic[1] + j.mimic[2]
                m = np.eye(4)
                if j.kind == "prismatic":
                    m[:3, 3] = j.axis * q
                else:
                    m[:3, :3] = _axis_angle(j.axis, q)
                t = t @ m
            poses[j.child] = t
        return poses

    def unknown_fingers(self, joints: Mapping[str, float]) -> list[str]:
        """Prismatic joints (the claw's fingers) not given in ``joints``; a mimic joint (the
        other finger) is not listed, it follows the one it mimics."""
        return [j.name for j in self._joints if j.kind == "prismatic" and j.mimic is None and j.name not in joints]

    def shapes(self, joints: Mapping[str, float], arms: Sequence[str] | None = None) -> list[Shape]:
        """The arms' solids (all arms, or ``arms``) at ``joints`` (name → rad or m), in the root frame.

        A finger whose position is not given (a real Baxter publishes the claw's joint in messages
        of its own, an IO may report arm joints only) is there at both ends of its travel: an
        open claw is 4 cm wider than a closed one, more than the filter's padding.
        """
        unknown = self.unknown_fingers(joints)
        variants = [self.link_poses(joints)]
        if unknown:
            by_name = {j.name: j for j in self._joints}
            for end in (0, 1):
                variants.append(self.link_poses({**joints, **{n: by_name[n].limits[end] for n in unknown}}))
            variants = variants[1:]
        out = []
        for s in self._shapes:
            arm = self.arm_of[s.link]
            if arms is not None and arm not in arms:
                continue
            seen: list[np.ndarray] = []
            for poses in variants:
                t = poses[s.link] @ s.origin
                if any(np.allclose(t, u, atol=1e-6) for u in seen):
                    continue
                seen.append(t)
                out.append(Shape(s.link, arm, s.kind, s.half, t[:3, :3].copy(), t[:3, 3].copy()))
        return out
