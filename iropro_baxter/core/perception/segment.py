"""Tabletop segmentation: base-frame points → table plane → clusters → one box per stacked object.

Why this pipeline (and not iRoPro's): surface_perception returned one box per cluster, so a
stack was one tall box and was then forced into a template. Here a cluster is cut into layers
along its height profile: where the colour of the side walls changes (a seam between two
objects), and where a layer is k times as tall as a known type with that type's footprint
(identical objects stacked). Layers below the top are partly hidden by the object they carry,
so their footprint is completed by mirroring their visible walls through the stack's axis.

Everything is numpy/OpenCV, seeded, and works on any organised or unorganised cloud.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from .cloud import PerceptionError


@dataclass(frozen=True)
class Plane:
    """``normal · p + offset = 0``, normal pointing up (unit)."""

    normal: tuple[float, float, float]
    offset: float
    inliers: int
    rect: tuple[tuple[float, float], tuple[float, float], float]  # cv2 min-area rect of the inliers (XY)

    def height(self, pts: np.ndarray) -> np.ndarray:
        return pts @ np.asarray(self.normal) + self.offset

    def z_at(self, x: float, y: float) -> float:
        a, b, c = self.normal
        return -(a * x + b * y + self.offset) / c


@dataclass(frozen=True)
class Box:
    """An oriented box resting on the plane (yaw about base z; dims = short, long, height)."""

    center: tuple[float, float, float]
    yaw: float
    dims: tuple[float, float, float]
    bottom: float  # height above the plane of the box's bottom face (m)
    points: int
    #: For a lower stack layer: bounding box of its visible points alone, along ``yaw``'s axes, or None.
    visible: Box | None = None
    #: For a ``visible`` box: whether a wall of points lies on each edge (short-axis low, high, long-axis low, high).
    walls: tuple[bool, bool, bool, bool] = (False, False, False, False)


def transform(xyz: np.ndarray, rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    return (xyz @ rotation.T.astype(np.float32) + translation.astype(np.float32)).astype(np.float32)


def fit_table(
    pts: np.ndarray,
    rng: np.random.Generator,
    max_tilt_deg: float,
    max_dist: float,
    min_points: int,
    iterations: int = 80,
    sample: int = 20000,
) -> tuple[Plane, np.ndarray]:
    """Seeded RANSAC for the largest near-horizontal plane, refined by least squares.

    Returns the plane and the inlier mask; raises :class:`PerceptionError` when no plane has
    ``min_points`` inliers.
    """
    if len(pts) < 3:
        raise PerceptionError(
            f"no table found: only {len(pts)} points left after cropping; check the crop box and camera pose"
        )
    sub = pts[rng.choice(len(pts), size=min(sample, len(pts)), replace=False)]
    cos_tol = math.cos(math.radians(max_tilt_deg))
    best_n, best_d, best_count = None, 0.0, -1
    for _ in range(iterations):
        a, b, c = sub[rng.choice(len(sub), 3, replace=False)]
        n = np.cross(b - a, c - a)
        norm = float(np.linalg.norm(n))
        if norm < 1e-9:
            continue
        n = n / norm
        if n[2] < 0:
            n = -n
        if n[2] < cos_tol:
            continue
        d = -float(n @ a)
        count = int((np.abs(sub @ n + d) < max_dist).sum())
        if count > best_count:
            best_n, best_d, best_count = n, d, count
    if best_n is None:
        raise PerceptionError(
            f"no table found: no plane within {max_tilt_deg}° of horizontal; is the camera pose (TF) right?"
        )
    mask = np.abs(pts @ best_n + best_d) < max_dist
    if mask.sum() < min_points:
        raise PerceptionError(
            f"no table found: best horizontal plane has {int(mask.sum())} points, need {min_points}; "
            "is the table in view and inside the crop box?"
        )
    inl = pts[mask].astype(np.float64)
    A = np.c_[inl[:, 0], inl[:, 1], np.ones(len(inl))]
    (ax, by, c0), *_ = np.linalg.lstsq(A, inl[:, 2], rcond=None)
    n = np.array([-ax, -by, 1.0])
    n /= np.linalg.norm(n)
    d = -c0 * n[2]
    mask = np.abs(pts @ n + d) < max_dist
    rect = cv2.minAreaRect(pts[mask][:, :2].astype(np.float32))
    return Plane(tuple(map(float, n)), float(d), int(mask.sum()), rect), mask  # type: ignore[arg-type]


def inside_rect(xy: np.ndarray, rect: tuple, shrink: float = 0.0) -> np.ndarray:
    """Which XY points lie inside a cv2 rotated rect (optionally shrunk by ``shrink`` m a side)."""
    (cx, cy), (w, h), ang = rect
    t = math.radians(ang)
    u = (xy[:, 0] - cx) * math.cos(t) + (xy[:, 1] - cy) * math.sin(t)
    v = -(xy[:, 0] - cx) * math.sin(t) + (xy[:, 1] - cy) * math.cos(t)
    return (np.abs(u) <= w / 2 - shrink) & (np.abs(v) <= h / 2 - shrink)


def cluster(xy: np.ndarray, cell: float, min_points: int) -> list[np.ndarray]:
    """Connected components of an occupancy grid of ``cell`` m (8-connected, one-cell gaps bridged); index arrays, largest first."""
    if len(xy) == 0:
        return []
    ij = np.floor((xy - xy.min(axis=0)) / cell).astype(np.int32)
    grid = np.zeros((ij[:, 0].max() + 1, ij[:, 1].max() + 1), dtype=np.uint8)
    grid[ij[:, 0], ij[:, 1]] = 1
    grid = cv2.dilate(grid, np.ones((2, 2), np.uint8))  # bridge single-cell dropouts (sensor edges)
    _, labels = cv2.connectedComponents(grid, connectivity=8)
    lab = labels[ij[:, 0], ij[:, 1]]
    order = np.argsort(lab, kind="stable")
    bounds = np.flatnonzero(np.diff(lab[order])) + 1
    groups = [g for g in np.split(order, bounds) if len(g) >= min_points]
    return sorted(groups, key=len, reverse=True)


def merge_fragments(xy: np.ndarray, groups: list[np.ndarray], max_points: int, gap: float) -> list[np.ndarray]:
    """Fold small clusters into a bigger one within ``gap`` m: an object's end sticking out under
    an object it carries can be cut off from the rest of the stack by the occluded strip."""
    big = [g for g in groups if len(g) > max_points]
    for g in (g for g in groups if len(g) <= max_points):
        best, best_d = None, gap
        for k, b in enumerate(big):
            sample = b[:: max(1, len(b) // 2000)]
            d = float(np.min(np.linalg.norm(xy[sample][:, None, :] - xy[g][None, ::4, :], axis=2)))
            if d < best_d:
                best, best_d = k, d
        if best is None:
            big.append(g)
        else:
            big[best] = np.concatenate([big[best], g])
    return sorted(big, key=len, reverse=True)


def _rect_of(xy: np.ndarray) -> tuple[tuple[float, float], float, float, float]:
    """Min-area rectangle → (centre, yaw, short side, long side), yaw of the short side's axis in (-π/2, π/2]."""
    (cx, cy), (w, h), ang = cv2.minAreaRect(xy.astype(np.float32))
    yaw = math.radians(ang)
    if w > h:
        w, h, yaw = h, w, yaw + math.pi / 2
    yaw = (yaw + math.pi / 2) % math.pi - math.pi / 2
    return (float(cx), float(cy)), yaw, float(w), float(h)


def hue_sat(rgb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hue (degrees) and saturation (0-1) per point: hue survives shading and white highlights."""
    if len(rgb) == 0:  # nothing above the table: OpenCV refuses an empty image
        return np.zeros(0, dtype=np.float32), np.zeros(0, dtype=np.float32)
    hsv = cv2.cvtColor(np.ascontiguousarray(rgb, dtype=np.uint8).reshape(-1, 1, 3), cv2.COLOR_RGB2HSV_FULL)
    return hsv[:, 0, 0].astype(np.float32) * (360.0 / 256.0), hsv[:, 0, 1].astype(np.float32) / 255.0


def mean_hue(hue: np.ndarray) -> float:
    t = np.radians(hue)
    return float(np.degrees(np.arctan2(np.sin(t).mean(), np.cos(t).mean())) % 360.0)


def hue_diff(a: np.ndarray | float, b: float) -> np.ndarray:
    d = np.abs(np.asarray(a) - b) % 360.0
    return np.minimum(d, 360.0 - d)


def colour_cuts(
    h: np.ndarray,
    hue: np.ndarray,
    sat: np.ndarray,
    top: float,
    window: float,
    threshold: float,
    min_layer: float,
    min_sat: float = 0.25,
    step: float = 0.0025,
) -> list[float]:
    """Heights of colour seams: the mean hue below and above differs by more than ``threshold``°.

    Each seam is then refined to the height that best separates the two hues (fewest points on
    the wrong side), so an exposed top face just under the seam does not drag it upwards.
    """
    col = sat >= min_sat
    hh, hu = h[col], hue[col]
    scores: list[tuple[float, float, float, float]] = []
    for cut in np.arange(min_layer, top - min_layer + 1e-9, step):
        lo = hu[(hh >= cut - window) & (hh < cut)]
        hi = hu[(hh >= cut) & (hh < cut + window)]
        if len(lo) < 8 or len(hi) < 8:
            continue
        m_lo, m_hi = mean_hue(lo), mean_hue(hi)
        scores.append((float(hue_diff(m_lo, m_hi)), float(cut), m_lo, m_hi))
    cuts: list[float] = []
    for score, cut, m_lo, m_hi in sorted(scores, reverse=True):  # strongest first, then suppress neighbours
        if score < threshold:
            break
        near = np.abs(hh - cut) < min_layer
        order = np.argsort(hh[near])
        z, upper = hh[near][order], (hue_diff(hu[near][order], m_hi) < hue_diff(hu[near][order], m_lo))
        # errors if the seam is just below z[i]: upper points below it + lower points above it
        errs = np.concatenate([[0], np.cumsum(upper)]) + np.concatenate([np.cumsum((~upper)[::-1])[::-1], [0]])
        i = int(np.argmin(errs))
        refined = float((z[i - 1] + z[i]) / 2) if 0 < i < len(z) else cut
        if all(abs(refined - o) >= min_layer for o in cuts):
            cuts.append(refined)
    return sorted(cuts)


def _aligned_box(xy: np.ndarray, yaw: float, plane: Plane, lo: float, hi: float, points: int) -> Box:
    """Bounding box of ``xy`` along the axes of ``yaw`` (not the min-area one: that of an L of
    two walls is a diagonal rectangle, which says nothing about where the walls are)."""
    u = np.array([math.cos(yaw), math.sin(yaw)])
    v = np.array([-u[1], u[0]])
    pu, pv = xy @ u, xy @ v
    (u0, u1), (v0, v1) = np.percentile(pu, (2, 98)), np.percentile(pv, (2, 98))  # stray returns
    cx, cy = (u0 + u1) / 2 * u + (v0 + v1) / 2 * v
    z = plane.z_at(cx, cy) + (lo + hi) / 2 / plane.normal[2]

    def wall(across: np.ndarray, edge: float, along: np.ndarray) -> bool:
        near = np.abs(across - edge) < WALL_BAND
        return bool(near.sum() >= 20 and np.ptp(np.percentile(along[near], (10, 90))) >= WALL_LENGTH)

    walls = (wall(pu, u0, pv), wall(pu, u1, pv), wall(pv, v0, pu), wall(pv, v1, pu))
    return Box((float(cx), float(cy), z), yaw, (float(u1 - u0), float(v1 - v0), hi - lo), lo, points, None, walls)


#: m: points this close to a bounding-box edge belong to a wall on it, if they run ``WALL_LENGTH`` along it.
WALL_BAND = 0.004
WALL_LENGTH = 0.02
#: m: a visible extent this close to the type's size is taken as seen in full (the 2/98 % bounds fall short).
FULL_TOLERANCE = 0.006


def layer_boxes(
    pts: np.ndarray,
    h: np.ndarray,
    hue: np.ndarray,
    sat: np.ndarray,
    plane: Plane,
    cuts: list[float],
    top: float,
    trim: float,
    min_sat: float = 0.25,
    max_hue_diff: float = 25.0,
) -> list[Box]:
    """One box per layer between ``cuts`` (bottom first).

    A layer's footprint uses its own points: within its height range (``trim`` away from seams)
    and, when the layer is coloured, of its hue (so a lower object's exposed top face, at the
    seam height, does not widen the object on it). Lower layers are mirrored through the centre
    of the layer above, which hides their far half; ``Box.visible`` keeps the bounding box of
    the visible points alone along the same axes (see :func:`complete_hidden`: mirroring gives
    every layer the XY of the one above).
    """
    edges = [0.0] + cuts + [top]
    boxes: list[Box] = []
    above_centre: tuple[float, float] | None = None
    for i in range(len(edges) - 2, -1, -1):  # top layer first: its footprint is fully visible
        lo, hi = edges[i], edges[i + 1]
        rng_all = (h >= lo) & (h <= hi)
        sel = (h >= lo + (trim if i > 0 else 0.0)) & (h <= hi - (trim if i < len(edges) - 2 else 0.0))
        if sel.sum() < 5:
            sel = rng_all
        coloured = sel & (sat >= min_sat)
        if coloured.sum() >= 10:
            m = mean_hue(hue[coloured])
            sel = coloured & (hue_diff(hue, m) < max_hue_diff)
        xy = pts[sel][:, :2]
        if len(xy) < 3:
            continue
        c, yaw, w, l = _rect_of(xy)
        visible = None
        if above_centre is not None:
            c, yaw, w, l = _rect_of(np.vstack([xy, 2.0 * np.asarray(above_centre) - xy]))
            visible = _aligned_box(xy, wall_yaw(xy), plane, lo, hi, int(rng_all.sum()))
        z = plane.z_at(*c) + (lo + hi) / 2 / plane.normal[2]
        boxes.append(Box((c[0], c[1], z), yaw, (w, l, hi - lo), lo, int(rng_all.sum()), visible))
        above_centre = c
    return boxes[::-1]


def complete_hidden(b: Box, short: float, long_: float, eye: tuple[float, float]) -> Box:
    """Box of a lower stack layer of known footprint ``short`` × ``long_``, from its visible walls.

    Why not the mirrored box alone: mirroring through the layer above gives every layer that
    layer's XY (and a skewed yaw when it sits off-centre or turned), so a CUBE under one placed
    1-2 cm off-centre was reported 1-2 cm off, and a side grasp then went that much too deep.
    What the camera sees of a carrier are some of its walls (its top is covered, its far walls
    face away, the object above may shade parts of the near ones). ``b.visible`` is their
    bounding box along the walls' own axes, with which edges carry a wall. Along each axis the
    true box must contain the visible one, so the centre lies in ``[hi - size/2, lo + size/2]``;
    a wall on the edge facing ``eye`` (the camera) is a true edge and fixes the centre; with
    none, the mirrored centre clamped into that range is the best remaining guess.
    """
    vis = b.visible or b
    u = np.array([math.cos(vis.yaw), math.sin(vis.yaw)])
    v = np.array([-u[1], u[0]])
    ext = np.array(vis.dims[:2])
    # which axis is the long one: the visible extent when it says so, else the mirrored box's long axis
    long_on_v = abs(float(np.array([-math.sin(b.yaw), math.cos(b.yaw)]) @ v)) >= math.sqrt(0.5)
    if ext[0] > short + 0.01:
        long_on_v = False
    elif ext[1] > short + 0.01:
        long_on_v = True
    sizes = (short, long_) if long_on_v else (long_, short)
    centre = np.zeros(2)
    c0, guess = np.asarray(vis.center[:2]), np.asarray(b.center[:2])
    for axis, seen, size, (wall_lo, wall_hi) in (
        (u, ext[0], sizes[0], vis.walls[:2]),
        (v, ext[1], sizes[1], vis.walls[2:]),
    ):
        lo, hi = float(c0 @ axis) - seen / 2, float(c0 @ axis) + seen / 2
        first, last = hi - size / 2, lo + size / 2
        camera_low = float(np.asarray(eye) @ axis) < (lo + hi) / 2
        if seen >= size - FULL_TOLERANCE:  # seen in full (or wider: noise): the middle
            mid = (lo + hi) / 2
        elif wall_lo and camera_low:  # a wall faces the camera; the box extends away from it
            mid = last
        elif wall_hi and not camera_low:
            mid = first
        else:
            mid = float(np.clip(guess @ axis, first, last))
        centre += mid * axis
    yaw = vis.yaw if long_on_v else vis.yaw + math.pi / 2  # Box.yaw is the short side's axis
    yaw = (yaw + math.pi / 2) % math.pi - math.pi / 2
    return Box(
        (float(centre[0]), float(centre[1]), b.center[2]), yaw, (short, long_, b.dims[2]), b.bottom, b.points, b.visible
    )


def wall_yaw(xy: np.ndarray, steps: int = 90) -> float:
    """Yaw of the box whose edges the points ``xy`` lie on, in [0, π/2).

    Why not the min-area rectangle: the visible part of a covered box is one or two walls, and
    the min-area rectangle of an L of two equal walls is a diagonal one. Here each candidate
    yaw's bounding box is scored by how far the points lie from its nearest edge (walls lie on
    edges), on a 1° grid refined once to 0.1°; all candidates of a grid at once (:func:`_edge_scores`).
    """
    sample = xy[:: max(1, len(xy) // 1500)].astype(np.float64)
    coarse = np.arange(steps) * (math.pi / 2) / steps
    best = float(coarse[int(np.argmin(_edge_scores(sample, coarse)))])
    fine = best + np.arange(-10, 11) * math.radians(0.1)
    return float(fine[int(np.argmin(_edge_scores(sample, fine)))]) % (math.pi / 2)


def _edge_scores(sample: np.ndarray, yaws: np.ndarray) -> np.ndarray:
    """Per yaw: the mean distance of the points to the nearest edge of their 2-98 % box in that
    frame (one row per yaw, so each row's mean and percentiles are those of one yaw alone)."""
    c, s = np.cos(yaws)[:, None], np.sin(yaws)[:, None]
    x, y = sample[:, 0][None, :], sample[:, 1][None, :]
    pu, pv = x * c + y * s, y * c - x * s
    (u0, u1), (v0, v1) = np.percentile(pu, (2, 98), axis=1), np.percentile(pv, (2, 98), axis=1)
    du = np.minimum(np.abs(pu - u0[:, None]), np.abs(u1[:, None] - pu))
    dv = np.minimum(np.abs(pv - v0[:, None]), np.abs(v1[:, None] - pv))
    return np.asarray(np.minimum(du, dv).mean(axis=1))


def footprint(pts: np.ndarray) -> tuple[float, float]:
    """Short and long side of the min-area rectangle of ``pts`` (XY)."""
    _, _, w, l = _rect_of(pts[:, :2])
    return w, l
