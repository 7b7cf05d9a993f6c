"""Baxter's collision model for motion checking: the product URDF, two meshes made boxes.

The checker loads the same URDF text as the simulator and the GUI
(:func:`iropro_baxter.core.baxter.build_urdf`: the arms' cylinders, the gripper boxes, the head
spheres) with one change. The torso and the pedestal collide as meshes, and pybullet turns a
multibody link's mesh into its convex hull. The torso's hull has twice the torso's volume: a
slope from the shoulder mounts up to the head that held the upper-elbow link in three of four
over-table poses (measured on random gripper-down IK solutions). So both meshes are replaced by
stacks of prisms, one per height band, each the convex hull of the part of the mesh inside its
band (the mesh vertices in the band and its cross-sections at both band limits, cut with
trimesh), simplified and grown until it contains that part again plus 1.5 mm. The numbers are
fixed here so that no mesh is loaded at run time; tests/motion/test_collision.py checks
that the prisms contain every vertex of both meshes.
"""

from __future__ import annotations

import hashlib
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

from ..core import baxter as rm

#: A prism: (z low, z high, convex polygon in x, y, counter-clockwise), in the link frame (= base).
Prism = tuple[float, float, tuple[tuple[float, float], ...]]

#: Torso: below the shoulders, the shoulder plate with the arm mounts, the chest (narrow at the
#: front), the neck and the screen mount.
# fmt: off
TORSO_PRISMS: tuple[Prism, ...] = (
    (-0.062, 0.036, ((-0.204, -0.000), (-0.169, -0.213), (-0.157, -0.225), (0.015, -0.184), (0.113, -0.114), (0.185, -0.013), (0.185, 0.012), (0.113, 0.114), (0.014, 0.184), (-0.157, 0.225), (-0.169, 0.213))),
    (0.034, 0.221, ((-0.221, 0.000), (-0.199, -0.155), (-0.177, -0.223), (0.027, -0.331), (0.056, -0.339), (0.086, -0.337), (0.113, -0.323), (0.133, -0.300), (0.201, -0.070), (0.201, 0.070), (0.133, 0.300), (0.113, 0.323), (0.086, 0.336), (0.056, 0.339), (0.028, 0.331), (-0.177, 0.223), (-0.199, 0.155))),
    (0.219, 0.301, ((-0.221, 0.000), (-0.198, -0.155), (-0.179, -0.217), (-0.170, -0.227), (-0.156, -0.228), (-0.026, -0.160), (0.125, -0.041), (0.125, 0.041), (-0.026, 0.160), (-0.156, 0.228), (-0.170, 0.227), (-0.179, 0.217), (-0.198, 0.155))),
    (0.299, 0.541, ((-0.222, -0.040), (-0.199, -0.155), (-0.180, -0.219), (-0.163, -0.230), (-0.057, -0.192), (0.127, -0.042), (0.127, 0.042), (-0.057, 0.192), (-0.163, 0.230), (-0.176, 0.225), (-0.199, 0.155), (-0.222, 0.040))),
    (0.539, 0.591, ((-0.218, -0.041), (-0.162, -0.187), (-0.151, -0.189), (0.126, -0.042), (0.126, 0.042), (-0.151, 0.189), (-0.162, 0.187), (-0.218, 0.041))),
    (0.589, 0.741, ((-0.193, -0.041), (-0.157, -0.133), (0.099, -0.078), (0.124, -0.059), (0.141, -0.031), (0.147, -0.000), (0.141, 0.031), (0.124, 0.059), (0.099, 0.078), (-0.157, 0.132), (-0.193, 0.041))),
    (0.739, 0.876, ((-0.087, -0.041), (0.037, -0.081), (0.068, -0.083), (0.097, -0.075), (0.122, -0.056), (0.138, -0.030), (0.144, -0.000), (0.138, 0.030), (0.122, 0.056), (0.097, 0.075), (0.068, 0.083), (0.037, 0.081), (-0.087, 0.041))),
)
#: Pedestal: the wide foot on the floor, then the column up to the torso.
PEDESTAL_PRISMS: tuple[Prism, ...] = (
    (-0.925, -0.619, ((-0.503, -0.417), (0.419, -0.417), (0.419, 0.417), (-0.503, 0.417))),
    (-0.621, -0.060, ((-0.164, 0.000), (-0.157, -0.046), (-0.138, -0.089), (-0.107, -0.124), (-0.068, -0.149), (-0.023, -0.162), (0.023, -0.162), (0.068, -0.149), (0.107, -0.124), (0.138, -0.089), (0.157, -0.046), (0.164, 0.000), (0.157, 0.046), (0.138, 0.089), (0.107, 0.124), (0.068, 0.149), (0.023, 0.162), (-0.023, 0.162), (-0.068, 0.149), (-0.107, 0.124), (-0.138, 0.089), (-0.157, 0.046))),
)
# fmt: on
BODY_PRISMS: dict[str, tuple[Prism, ...]] = {"torso": TORSO_PRISMS, "pedestal": PEDESTAL_PRISMS}

#: Link roles of the moving arm (see collision.py): the shoulder links are checked against the
#: wrist and gripper; links moved by w1/w2 are "distal".
PROX_LINKS: tuple[str, ...] = ("upper_shoulder", "lower_shoulder")
DIST_JOINTS: tuple[str, ...] = ("w1", "w2")


def collision_urdf(config: rm.RobotConfig) -> str:
    """The product URDF for ``config`` without visuals and without the torso's and pedestal's
    meshes (the checker adds :data:`BODY_PRISMS` as bodies of their own)."""
    root = ET.fromstring(rm.build_urdf(config))
    for link in root.iter("link"):
        for el in link.findall("visual"):
            link.remove(el)
        for el in link.findall("collision"):
            sphere = el.find("geometry/sphere")
            # the torso and pedestal meshes become prisms; 1 mm placeholder spheres (head, screen,
            # sonar ring) are not geometry (the head is collision_head_link_1/2)
            if link.get("name", "") in BODY_PRISMS or (sphere is not None and float(sphere.get("radius", 1)) <= 0.001):
                link.remove(el)
    _prune_leaves(root, keep={f"{s}_gripper" for s in rm.SIDES})
    return ET.tostring(root, encoding="unicode")


def _prune_leaves(root: ET.Element, keep: set[str]) -> None:
    """Drop links that collide with nothing and carry nothing (cameras, sensors, the screen):
    pybullet recomputes every link's pose on each joint reset, so fewer links check faster."""
    while True:
        joints = root.findall("joint")
        parents = {j.find("parent").get("link") for j in joints}  # type: ignore[union-attr]
        leaves = [
            link
            for link in root.findall("link")
            if link.get("name") not in parents and link.get("name") not in keep and link.find("collision") is None
        ]
        if not leaves:
            return
        names = {link.get("name") for link in leaves}
        for link in leaves:
            root.remove(link)
        for j in joints:
            if j.find("child").get("link") in names:  # type: ignore[union-attr]
                root.remove(j)


def prism_vertices(prism: Prism) -> list[list[float]]:
    """The 2n corners of a prism (pybullet makes a convex shape of them)."""
    z0, z1, poly = prism
    return [[x, y, z] for z in (z0, z1) for x, y in poly]


def collision_urdf_file(config: rm.RobotConfig) -> Path:
    """:func:`collision_urdf` written once per content (pybullet loads URDFs from files)."""
    text = collision_urdf(config)
    digest = hashlib.sha1(text.encode()).hexdigest()[:16]
    path = Path(tempfile.gettempdir()) / "iropro_motion" / f"baxter_collision_{digest}.urdf"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{id(text)}.tmp")
        tmp.write_text(text)
        tmp.replace(path)
    return path
