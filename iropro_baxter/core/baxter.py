"""Baxter robot model (the one place for it): arm and joint names, limits, named poses, gripper geometry, and the URDF that the simulator, `/robot_description`, the GUI and motion planning use.

The URDF comes from the PyPI package ``example-robot-data`` (the real Baxter URDF and DAE meshes).
That copy mounts an electric gripper on both arms and names a few links with a ``_link`` suffix
that the robot's own URDF does not have. :func:`build_urdf` rewrites it so that link names match
the real robot's TF tree (``left_hand``, ``left_gripper_base``, ...) and each arm carries the
gripper the scene asks for: ``electric`` (claw), ``suction`` (pneumatic cup, endpoint 0.08 m
past the hand) or ``none`` (endpoint 0.025 m past the hand, as in the static URDF).
"""

from __future__ import annotations

import copy
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, Sequence

GripperKind = Literal["electric", "suction", "none"]
SIDES: tuple[str, str] = ("left", "right")
ARM_SUFFIXES: tuple[str, ...] = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")

#: The 17 names the real robot publishes on /robot/joint_states, alphabetical.
ROBOT_JOINT_NAMES: tuple[str, ...] = tuple(
    sorted(["head_nod", "head_pan", "torso_t0"] + [f"{s}_{j}" for s in SIDES for j in ARM_SUFFIXES])
)

#: Joint limits from baxter_description (identical for both arms): lower, upper, velocity, effort.
ARM_LIMITS: dict[str, tuple[float, float, float, float]] = {
    "s0": (-1.70167993878, 1.70167993878, 1.5, 50.0),
    "s1": (-2.147, 1.047, 1.5, 100.0),
    "e0": (-3.05417993878, 3.05417993878, 1.5, 50.0),
    "e1": (-0.05, 2.618, 1.5, 50.0),
    "w0": (-3.059, 3.059, 4.0, 15.0),
    "w1": (-1.57079632679, 2.094, 4.0, 15.0),
    "w2": (-3.059, 3.059, 4.0, 15.0),
}
HEAD_PAN_LIMITS: tuple[float, float] = (-1.57079632679, 1.57079632679)

#: Named arm poses (order s0..w2) from the SDK.
NEUTRAL: tuple[float, ...] = (0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0)

#: Left-arm IK seeds (s0..w2) that keep the elbow out to the side: the SDK's untucked pose, and
#: the upper arm rolled outward. A seed near the current joints can converge to an elbow raised
#: into the head's collision spheres (1 in 5 of random gripper-down poses over the table, from
#: the stock seeds); from one of these the same pose is solved clear of the body in every such
#: case measured (benchmarks/bench_motion.py, "body-aware IK").
ELBOW_OUT_SEEDS: tuple[tuple[float, ...], ...] = (
    (-0.08, -1.0, -1.19, 1.94, 0.67, 1.03, -0.50),
    (0.0, 0.3, -1.5, 1.5, 1.5, 1.5, 0.0),
)
#: Mirroring a left configuration through the sagittal plane negates the roll joints (s0, e0, w0, w2).
ROLL_MIRROR: tuple[float, ...] = (-1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0)


def for_side(side: str, left: Sequence[float]) -> tuple[float, ...]:
    """A left-arm configuration (s0..w2) as the same pose of ``side``'s arm (mirrored for right)."""
    if side not in SIDES:
        raise ValueError(f"side must be one of {SIDES}, got {side!r}")
    return tuple(float(q) if side == "left" else float(q) * m for q, m in zip(left, ROLL_MIRROR))


#: Electric-gripper finger travel (prismatic, metres per finger).
FINGER_TRAVEL: float = 0.020833

#: Extra outward mounting offset of each electric finger (metres, the "slot"). The stock URDF
#: mounting gives a 0.016..0.058 m aperture, too narrow for iRoPro's 0.066 m CUBE; 0.010 gives
#: 0.036 m closed (below the 0.04 m ROOF) .. 0.078 m open (CUBE + 12 mm margin).
FINGER_SLOT_OFFSET: float = 0.010

#: Distance from ``<side>_hand`` to the endpoint ``<side>_gripper`` per gripper kind (metres).
ENDPOINT_OFFSET: dict[str, float] = {"electric": 0.025 + 0.1327, "suction": 0.08, "none": 0.025}


def arm_joint_names(side: str) -> list[str]:
    """The 7 arm joint names of ``side`` in SDK order (s0, s1, e0, e1, w0, w1, w2)."""
    if side not in SIDES:
        raise ValueError(f"side must be 'left' or 'right', got {side!r}")
    return [f"{side}_{j}" for j in ARM_SUFFIXES]


def finger_joint_names(side: str) -> list[str]:
    """Finger joint names of the electric gripper on ``side`` (as in the URDF)."""
    p = side[0]
    return [f"{p}_gripper_l_finger_joint", f"{p}_gripper_r_finger_joint"]


def joint_limits(name: str) -> tuple[float, float, float, float]:
    """(lower, upper, max velocity, max effort) of an arm joint by name."""
    return ARM_LIMITS[name.split("_")[-1]]


def description_dir() -> Path:
    """Folder of example-robot-data's ``baxter_description`` (URDF and meshes)."""
    for entry in sys.path:
        cand = Path(entry) / "cmeel.prefix/share/example-robot-data/robots/baxter_description"
        if (cand / "urdf/baxter.urdf").is_file():
            return cand
    raise FileNotFoundError(
        "example-robot-data is not installed (no cmeel.prefix/share/example-robot-data/robots/"
        "baxter_description on sys.path): run `make setup` or `pip install example-robot-data`"
    )


@dataclass(frozen=True)
class RobotConfig:
    """Which gripper each arm carries. iRoPro's Baxter: claw on the left, suction on the right."""

    left: GripperKind = "electric"
    right: GripperKind = "suction"

    def gripper(self, side: str) -> GripperKind:
        return self.left if side == "left" else self.right


_RENAMES_SUFFIX = (
    "_hand_link",
    "_hand_camera_link",
    "_hand_camera_axis_link",
    "_hand_range_link",
    "_hand_accelerometer_link",
    "_gripper_base_link",
)


def _real_name(link: str) -> str:
    if link == "head_camera_link":
        return "head_camera"
    for suf in _RENAMES_SUFFIX:
        if link.endswith(suf):
            return link[: -len("_link")]
    return link


def _sub(el: ET.Element, tag: str) -> ET.Element:
    """The ``<tag>`` child of ``el``; a URDF without it is not the Baxter URDF this module edits."""
    found = el.find(tag)
    if found is None:
        raise ValueError(f"URDF: <{el.tag} name={el.get('name')!r}> has no <{tag}>")
    return found


def _child_link(joint: ET.Element) -> str:
    """The child link's name of a URDF ``<joint>`` ('' when it has none)."""
    child = joint.find("child")
    return "" if child is None else child.get("link", "")


def _strip_fingers(root: ET.Element, side: str) -> None:
    p = side[0]
    finger_links = {f"{p}_gripper_{f}_finger{t}" for f in "lr" for t in ("", "_tip")}
    for el in list(root):
        name = el.get("name", "")
        if el.tag == "link" and name in finger_links:
            root.remove(el)
        elif el.tag == "joint" and _child_link(el) in finger_links:
            root.remove(el)
        elif el.tag == "transmission" and any(j.get("name", "").startswith(f"{p}_gripper_") for j in el.iter("joint")):
            root.remove(el)
        elif el.tag == "gazebo" and el.get("reference", "").startswith(f"{p}_gripper_"):
            root.remove(el)


def _set_gripper_base_geometry(root: ET.Element, side: str, kind: GripperKind) -> None:
    link = next(l for l in root.iter("link") if l.get("name") == f"{side}_gripper_base")
    for tag in ("visual", "collision"):
        for el in list(link.findall(tag)):
            link.remove(el)
    if kind == "none":
        return
    # Suction cup: a short cylinder from the gripper base to the endpoint, rubber cup at the end.
    length = ENDPOINT_OFFSET["suction"] - 0.025
    for tag in ("visual", "collision"):
        el = ET.SubElement(link, tag)
        ET.SubElement(el, "origin", xyz=f"0 0 {length / 2:.4f}", rpy="0 0 0")
        geom = ET.SubElement(el, "geometry")
        ET.SubElement(geom, "cylinder", length=f"{length:.4f}", radius="0.02")
        if tag == "visual":
            mat = ET.SubElement(el, "material", name="suction_grey")
            ET.SubElement(mat, "color", rgba="0.25 0.25 0.25 1")


def _shift_finger_slots(root: ET.Element, side: str, offset: float) -> None:
    """Move the l finger mount by +offset and the r finger by -offset along the finger axis (y)."""
    p = side[0]
    for j in root.findall("joint"):  # top-level only: <transmission> also holds <joint> tags
        for finger, sign in (("l", 1.0), ("r", -1.0)):
            if j.get("name") == f"{p}_gripper_{finger}_finger_joint":
                origin = _sub(j, "origin")
                x, y, z = (float(v) for v in origin.get("xyz", "0 0 0").split())
                origin.set("xyz", f"{x} {y + sign * offset:.6f} {z}")


def build_urdf(
    config: RobotConfig = RobotConfig(),
    mesh_uri: Literal["path", "file"] = "path",
    finger_slot_offset: float = FINGER_SLOT_OFFSET,
) -> str:
    """Return the Baxter URDF text for ``config``.

    Args:
        config: gripper per arm.
        mesh_uri: ``"path"`` writes absolute file paths (pybullet cannot resolve ``package://``);
            ``"file"`` writes ``file://`` URIs, which rviz and yourdfpy both resolve.
        finger_slot_offset: outward shift of each electric finger's mount (see FINGER_SLOT_OFFSET).
    """
    ddir = description_dir()
    tree = ET.parse(ddir / "urdf/baxter.urdf")
    root = copy.deepcopy(tree.getroot())
    for el in root.iter():
        for attr in ("name", "link"):
            if el.tag in ("link", "parent", "child") and attr in el.attrib:
                el.set(attr, _real_name(el.get(attr, "")))
        if el.tag == "mesh":
            fn = el.get("filename", "")
            prefix = "package://example-robot-data/robots/baxter_description/"
            if fn.startswith(prefix):
                path = ddir / fn[len(prefix) :]
                el.set("filename", str(path) if mesh_uri == "path" else f"file://{path}")
    for side in SIDES:
        kind = config.gripper(side)
        if kind == "electric":
            _shift_finger_slots(root, side, finger_slot_offset)
            continue
        _strip_fingers(root, side)
        _set_gripper_base_geometry(root, side, kind)
        endpoint = next(j for j in root.iter("joint") if _child_link(j) == f"{side}_gripper")
        _sub(endpoint, "origin").set("xyz", f"0 0 {ENDPOINT_OFFSET[kind] - 0.025:.4f}")
    for link in root.iter("link"):  # massless frames: a tiny inertia keeps pybullet from warning
        if link.find("inertial") is None:
            inertial = ET.SubElement(link, "inertial")
            ET.SubElement(inertial, "mass", value="0.0001")
            ET.SubElement(inertial, "inertia", ixx="1e-8", ixy="0", ixz="0", iyy="1e-8", iyz="0", izz="1e-8")
    return ET.tostring(root, encoding="unicode")


def write_urdf(path: Path, config: RobotConfig = RobotConfig(), mesh_uri: Literal["path", "file"] = "path") -> Path:
    """Write :func:`build_urdf` output to ``path`` (pybullet loads URDFs from files)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(build_urdf(config, mesh_uri))
    return path
