"""Robot self-filter: drop the cloud's points that lie on the robot's own arms (pure numpy).

Why: the Kinect sees the arms as well as the objects, and segmentation would take an arm over
the table for a column of objects. As ROS's robot_self_filter does, every point inside one of
the arm's collision solids (:mod:`.robot_body`), grown by :data:`SELF_FILTER_PADDING`, is
removed before the table fit and segmentation. The same solids answer whether a line of sight
crosses an arm (:func:`segments_hit`, used by :mod:`.occlusion`).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .robot_body import Shape

#: m added to every arm solid before points inside it are removed. Why 2 cm: the arm's real
#: surface differs from its URDF primitives by up to ~1 cm (the visual meshes, cables), the
#: Kinect's depth step is ~5 mm at the table's 1.1-1.3 m (structured-light disparity quantised
#: to 1/8 px), and points at an arm's silhouette are mixed depths. More would eat into an object
#: the gripper is near; such an object is seen with the arm parked instead (:mod:`.occlusion`).
SELF_FILTER_PADDING = 0.02


def _local(points: np.ndarray, s: Shape) -> np.ndarray:
    """``points`` (N, 3) in the shape's frame."""
    return (points - s.pos) @ s.rot


def _in_box(pts: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.flatnonzero(np.all((pts >= lo) & (pts <= hi), axis=1))


def inside(points: np.ndarray, shapes: Sequence[Shape], padding: float = SELF_FILTER_PADDING) -> np.ndarray:
    """Boolean mask of the (N, 3) ``points`` (base frame) inside any of ``shapes`` grown by ``padding``.

    A box grows by ``padding`` along each axis, a cylinder in radius and at both ends, a sphere in
    radius. Points outside the box round all shapes of an arm are rejected first, then those
    outside each shape's bounding box: the cost grows with the points near the arm, not with the
    cloud (a VGA cloud with no arm in it costs one pass of comparisons per arm).
    """
    if padding < 0 or not np.isfinite(padding):
        raise ValueError(f"self-filter padding must be a finite distance >= 0 m, got {padding}")
    pts = np.asarray(points).reshape(-1, 3)
    hit = np.zeros(len(pts), dtype=bool)
    by_arm: dict[str, list[Shape]] = {}
    for s in shapes:
        by_arm.setdefault(s.arm, []).append(s)
    for solids in by_arm.values():
        reach = np.array([s.bound + padding for s in solids])[:, None]
        centres = np.array([s.pos for s in solids])
        los, his = centres - reach, centres + reach
        cand = _in_box(pts, los.min(axis=0), his.max(axis=0))
        if len(cand) == 0:
            continue
        sub = pts[cand].astype(np.float64)
        for s, lo, hi in zip(solids, los, his):
            near = _in_box(sub, lo, hi)
            if len(near) == 0:
                continue
            p = _local(sub[near], s)
            hx, hy, hz = (h + padding for h in s.half)
            if s.kind == "box":
                ok = (np.abs(p[:, 0]) <= hx) & (np.abs(p[:, 1]) <= hy) & (np.abs(p[:, 2]) <= hz)
            elif s.kind == "cylinder":
                ok = (p[:, 0] ** 2 + p[:, 1] ** 2 <= hx**2) & (np.abs(p[:, 2]) <= hz)
            else:
                ok = np.sum(p**2, axis=1) <= hx**2
            hit[cand[near[ok]]] = True
    return hit


def _quadratic_interval(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where a t² + b t + c <= 0 (a >= 0): [lo, hi], empty as lo > hi; a ≈ 0 is all t or none."""
    disc = b * b - 4 * a * c
    flat = a < 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.sqrt(np.maximum(disc, 0.0))
        lo = np.where(flat, np.where(c <= 0, -np.inf, np.inf), (-b - root) / (2 * a))
        hi = np.where(flat, np.where(c <= 0, np.inf, -np.inf), (-b + root) / (2 * a))
    empty = ~flat & (disc < 0)
    return np.where(empty, np.inf, lo), np.where(empty, -np.inf, hi)


def _slab(p0: np.ndarray, d: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Where |p0 + t d| <= h along one axis (vectors over segments)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (-h - p0) / d, (h - p0) / d
    still = np.abs(d) < 1e-12
    lo = np.where(still, np.where(np.abs(p0) <= h, -np.inf, np.inf), np.minimum(t1, t2))
    hi = np.where(still, np.where(np.abs(p0) <= h, np.inf, -np.inf), np.maximum(t1, t2))
    return lo, hi


def segments_hit(start: Sequence[float], ends: np.ndarray, shapes: Sequence[Shape], margin: float = 0.0) -> np.ndarray:
    """Boolean mask of the segments ``start`` → ``ends[i]`` that pass through a shape grown by
    ``margin`` (exact for boxes, finite cylinders and spheres)."""
    a = np.asarray(start, dtype=np.float64).reshape(3)
    e = np.asarray(ends, dtype=np.float64).reshape(-1, 3)
    hit = np.zeros(len(e), dtype=bool)
    for s in shapes:
        p0 = np.broadcast_to(_local(a[None, :], s), e.shape)
        d = _local(e, s) - p0
        hx, hy, hz = (h + margin for h in s.half)
        if s.kind == "box":
            ivs = [_slab(p0[:, k], d[:, k], h) for k, h in enumerate((hx, hy, hz))]
            lo = np.max([iv[0] for iv in ivs], axis=0)
            hi = np.min([iv[1] for iv in ivs], axis=0)
        elif s.kind == "cylinder":
            qa = d[:, 0] ** 2 + d[:, 1] ** 2
            qb = 2 * (p0[:, 0] * d[:, 0] + p0[:, 1] * d[:, 1])
            qc = p0[:, 0] ** 2 + p0[:, 1] ** 2 - hx**2
            lo, hi = _quadratic_interval(qa, qb, qc)
            zlo, zhi = _slab(p0[:, 2], d[:, 2], hz)
            lo, hi = np.maximum(lo, zlo), np.minimum(hi, zhi)
        else:
            lo, hi = _quadratic_interval(
                np.sum(d * d, axis=1), 2 * np.sum(p0 * d, axis=1), np.sum(p0 * p0, axis=1) - hx**2
            )
        hit |= (lo <= hi) & (hi >= 0.0) & (lo <= 1.0)
    return hit
