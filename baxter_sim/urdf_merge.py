"""Merging a URDF's fixed links into their moving parents, keeping every original frame.

Why: the Baxter URDF has 34 fixed links (cameras, IMUs, gripper tips, ...). As separate pybullet
links they cost step time for nothing; pybullet's own ``URDF_MERGE_FIXED_LINKS`` moves the parent's
centre of mass, which changes the dynamics. :func:`merge_fixed_links` moves collision and visual
shapes onto the host link with their composed offsets, combines inertias exactly, and returns
each removed link's frame as (host link, offset position, offset quaternion xyzw).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np

Frame = tuple[str, tuple[float, float, float], tuple[float, float, float, float]]


def _rpy_matrix(rpy: Any) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _matrix_rpy(m: np.ndarray) -> tuple[float, float, float]:
    pitch = math.atan2(-m[2, 0], math.hypot(m[0, 0], m[1, 0]))
    if math.hypot(m[0, 0], m[1, 0]) < 1e-9:  # gimbal lock: put all of the yaw/roll in roll
        return math.atan2(-m[1, 2], m[1, 1]), pitch, 0.0
    return math.atan2(m[2, 1], m[2, 2]), pitch, math.atan2(m[1, 0], m[0, 0])


def _matrix_quat(m: np.ndarray) -> tuple[float, float, float, float]:
    """Rotation matrix -> (x, y, z, w), numerically robust (Shepperd)."""
    t = m[0, 0] + m[1, 1] + m[2, 2]
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        q = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s)
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = (0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s)
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = ((m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s)
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = ((m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s)
    n = math.sqrt(sum(c * c for c in q))
    return tuple(float(c / n) for c in q)  # type: ignore[return-value]


def _origin(el: Any) -> tuple[np.ndarray, np.ndarray]:
    """(R, p) of an element's <origin> (identity when absent)."""
    o = el.find("origin") if el is not None else None
    xyz = [float(v) for v in o.get("xyz", "0 0 0").split()] if o is not None else [0.0, 0.0, 0.0]
    rpy = [float(v) for v in o.get("rpy", "0 0 0").split()] if o is not None else [0.0, 0.0, 0.0]
    return _rpy_matrix(rpy), np.array(xyz)


def _set_origin(el: Any, rot: np.ndarray, pos: np.ndarray) -> None:
    o = el.find("origin")
    if o is None:
        o = ET.Element("origin")
        el.insert(0, o)
    o.set("xyz", " ".join(repr(float(v)) for v in pos))
    o.set("rpy", " ".join(repr(float(v)) for v in _matrix_rpy(rot)))


def merge_fixed_links(urdf: str, keep: set[str]) -> tuple[str, dict[str, Frame]]:
    """Fold every link hanging on a fixed joint into its nearest moving (or root, or ``keep``) ancestor.

    Why ourselves and not ``pybullet.URDF_MERGE_FIXED_LINKS``: pybullet's merge drops the parent's
    inertial offset and orientation (e.g. the lower shoulder's COM moves by 7 cm), changing the
    dynamics. Here visuals/collisions move over with their composed origins and inertias are
    combined exactly (parallel-axis theorem). Returns the new URDF and, for every original link,
    (surviving link, position, quaternion xyzw) of its frame in the surviving link's frame.
    """
    root = ET.fromstring(urdf)
    links = {l.get("name"): l for l in root.findall("link")}
    joints = root.findall("joint")
    parent_joint = {j.find("child").get("link"): j for j in joints}
    top = next(n for n in links if n not in parent_joint)
    real: dict[str, str] = {top: top}
    rel: dict[str, tuple[np.ndarray, np.ndarray]] = {top: (np.eye(3), np.zeros(3))}
    children: dict[str, list[Any]] = {}
    for j in joints:
        children.setdefault(j.find("parent").get("link"), []).append(j)
    order = [top]
    for name in order:  # breadth first: parents before children
        for j in children.get(name, []):
            child = j.find("child").get("link")
            order.append(child)
            if j.get("type") != "fixed" or child in keep:
                real[child], rel[child] = child, (np.eye(3), np.zeros(3))
            else:
                pr, pp = rel[name]
                jr, jp = _origin(j)
                real[child], rel[child] = real[name], (pr @ jr, pr @ jp + pp)
    # combine inertias and move geometry
    acc: dict[str, list[tuple[float, np.ndarray, np.ndarray]]] = {}
    for name in order:
        link, target = links[name], real[name]
        r, p = rel[name]
        inertial = link.find("inertial")
        if inertial is not None and target != top:
            ir, ip = _origin(inertial)
            m = float(inertial.find("mass").get("value"))
            i = inertial.find("inertia")
            g = {k: float(i.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            tensor = np.array(
                [[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]], [g["ixz"], g["iyz"], g["izz"]]]
            )
            rot = r @ ir
            acc.setdefault(target, []).append((m, r @ ip + p, rot @ tensor @ rot.T))
        if target == name:
            continue
        dest = links[target]
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                er, ep = _origin(el)
                _set_origin(el, r @ er, r @ ep + p)
                dest.append(el)
    merged_into = {real[n] for n in order if real[n] != n}
    for target, parts in acc.items():
        if target not in merged_into:
            continue  # nothing merged in: keep the original inertial verbatim
        mass = sum(m for m, _, _ in parts)
        com = sum(m * c for m, c, _ in parts) / mass
        tensor = sum(
            t + m * (float(np.dot(c - com, c - com)) * np.eye(3) - np.outer(c - com, c - com)) for m, c, t in parts
        )
        link = links[target]
        for el in link.findall("inertial"):
            link.remove(el)
        el = ET.SubElement(link, "inertial")
        ET.SubElement(el, "origin", xyz=" ".join(repr(float(v)) for v in com), rpy="0 0 0")
        ET.SubElement(el, "mass", value=repr(float(mass)))
        ET.SubElement(
            el,
            "inertia",
            ixx=repr(float(tensor[0, 0])),
            ixy=repr(float(tensor[0, 1])),
            ixz=repr(float(tensor[0, 2])),
            iyy=repr(float(tensor[1, 1])),
            iyz=repr(float(tensor[1, 2])),
            izz=repr(float(tensor[2, 2])),
        )
    for j in joints:
        child, par = j.find("child").get("link"), j.find("parent").get("link")
        if real[child] != child:
            root.remove(j)
        elif real[par] != par:
            pr, pp = rel[par]
            jr, jp = _origin(j)
            _set_origin(j, pr @ jr, pr @ jp + pp)
            j.find("parent").set("link", real[par])
    for name, link in links.items():
        if real[name] != name:
            root.remove(link)
    frames = {n: (real[n], tuple(float(v) for v in rel[n][1]), _matrix_quat(rel[n][0])) for n in order}
    return ET.tostring(root, encoding="unicode"), frames  # type: ignore[return-value]
