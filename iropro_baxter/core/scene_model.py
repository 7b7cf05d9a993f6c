"""What the GUI's 3-D view draws of the world: each object as its perceived shape, and where it
is *now* (the latest detection moved by the planning scene: a carried object in the gripper).

Why one function between the detection and the drawing: the first-time user of issue 16 saw a
held object stay at its old place, a ROOF drawn as a barely visible box, and nothing on the
table before the first detection of a demonstration. :func:`scene_objects` gives the drawing
the same shapes the planning scene checks motions against (a type's template box turned to the
measured footprint, a ROOF as its prism, an ``unknown`` object as its measured box, positions as
flat marks) and the poses the motion layer tracks (:mod:`iropro_baxter.core.carrying`).

Pure: numpy only; poses in the robot ``base`` frame, quaternions xyzw.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Optional, Sequence

import numpy as np

from .geometry import Pose, Quat, Vec3, compose
from .planning_scene import DEFAULT_TYPE_DIMS, PlanningScene, typed_dims
from .tabletop import MARK_DIMS, OBJECT_TYPES
from .world import Landmark

#: Colours (RGB 0-255) per perceived type: far apart in hue and lightness, so that a BASE, a
#: CUBE and a ROOF next to each other are told apart at a glance (and by most colour-blind
#: users: blue / orange / magenta differ in lightness too); user types and ``unknown`` grey.
TYPE_COLORS: dict[str, tuple[int, int, int]] = {
    "base": (40, 100, 220),
    "cube": (245, 150, 20),
    "roof": (200, 30, 140),
    "position": (250, 250, 250),
    "unknown": (120, 120, 120),
}
#: Shapes per perceived type (anything else is a box).
SHAPES: dict[str, str] = {t.perception_type: t.shape for t in OBJECT_TYPES.values()}


@dataclass(frozen=True)
class SceneObject:
    """One thing to draw: ``shape`` is ``box``, ``roof`` (a gable prism, ridge along its longer
    horizontal side) or ``mark`` (a flat position mark); ``held_by`` the arm carrying it."""

    name: str
    type: str
    center: Vec3
    orientation: Quat
    dims: Vec3
    shape: str
    held_by: Optional[str] = None

    @property
    def top(self) -> Vec3:
        """The top centre (where its label points)."""
        return (self.center[0], self.center[1], self.center[2] + self.dims[2] / 2)

    def label(self) -> str:
        """The name as the panels show it: ``cube1 (CUBE)``, a position by its name only."""
        if self.shape == "mark":
            return self.name
        return f"{self.name} ({self.type.upper()})" + (" held" if self.held_by else "")


def drawn_dims(lm: Landmark, type_dims: Mapping[str, Sequence[float]] = DEFAULT_TYPE_DIMS) -> Vec3:
    """The box a landmark is drawn as: a known type's template turned to the measured footprint
    (as the planning scene), an unknown object its measured box (at least 5 mm a side)."""
    if lm.type == "position":
        d = lm.dims if any(lm.dims) else MARK_DIMS
        return (float(d[0]), float(d[1]), float(d[2]))
    if lm.type in type_dims and lm.type != "unknown":
        return typed_dims(lm.dims, type_dims[lm.type])
    a, b, c = (max(float(v), 0.005) for v in lm.dims)
    return (a, b, c)


def scene_objects(
    landmarks: Mapping[str, Landmark],
    scene: Optional[PlanningScene] = None,
    ee_poses: Optional[Mapping[str, Pose]] = None,
) -> list[SceneObject]:
    """The landmarks as drawn, moved to where the planning ``scene`` has them: an object the scene
    has put somewhere else since the detection is drawn there, an attached one at its grasp pose
    relative to its arm's endpoint in ``ee_poses`` (not drawn when that pose is unknown rather
    than drawn where it no longer is). Sorted by name."""
    out = []
    for name in sorted(landmarks):
        lm = landmarks[name]
        center, q = lm.position, lm.orientation
        held = None
        if scene is not None and name in scene.attached:
            att = scene.attached[name]
            if ee_poses is None or att.arm not in ee_poses:
                continue
            center, q = compose(ee_poses[att.arm], att.T_ee_obj)
            held = att.arm
        elif scene is not None and name in scene.objects:
            box = scene.objects[name]
            center, q = box.center, box.orientation
        shape = "mark" if lm.type == "position" else SHAPES.get(lm.type, "box")
        c = (float(center[0]), float(center[1]), float(center[2]))
        qq = (float(q[0]), float(q[1]), float(q[2]), float(q[3]))
        out.append(SceneObject(name, lm.type, c, qq, drawn_dims(lm), shape, held))
    return out


def roof_mesh(dims: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (10, 3), faces (16, 3)) of a ROOF's prism centred on its bounding box: vertical
    walls up to mid-height, then a gable whose ridge runs along the longer horizontal side (the
    simulator's ROOF, turned with its footprint). Faces are wound outwards."""
    dx, dy, dz = (float(d) / 2 for d in dims)
    along_y = dy >= dx
    a, b = (dx, dy) if along_y else (dy, dx)  # a: half the short side, b: half the ridge
    section = [(-a, -dz), (a, -dz), (a, 0.0), (0.0, dz), (-a, 0.0)]
    verts = []
    for t in (-b, b):
        for s, z in section:
            verts.append((s, t, z) if along_y else (t, s, z))
    v = np.asarray(verts, dtype=np.float32)
    faces = [(0, 1, 2), (0, 2, 3), (0, 3, 4), (5, 7, 6), (5, 8, 7), (5, 9, 8)]
    for i in range(5):
        j = (i + 1) % 5
        faces += [(i, j + 5, j), (i, i + 5, j + 5)]
    f = np.asarray(faces, dtype=np.int32)
    centre = v.mean(axis=0)
    for k, (i, j, m) in enumerate(f):  # wind every face away from the centroid
        n = np.cross(v[j] - v[i], v[m] - v[i])
        if float(n @ ((v[i] + v[j] + v[m]) / 3 - centre)) < 0:
            f[k] = (i, m, j)
    return v, f
