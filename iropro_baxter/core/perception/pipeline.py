"""The perception pipeline: a PointCloud2 (any source) + camera pose → :class:`Perceived`.

Why a stateful :class:`Perceiver`: names must stay stable across detections (action inference
compares the state before and after a demonstration by object name), so the previous landmarks
are kept. Everything else is a pure function of the cloud, the transform and the config; the
RANSAC generator is re-seeded every call so the same cloud always gives the same answer.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from ..geometry import Pose, quat_from_euler, quat_to_matrix
from ..world import Landmark, Perceived
from . import segment as sg
from .bounds import MAX_CLUSTERS, check_deadline, thin
from .cloud import PerceptionError, frame_of, unpack_xyzrgb
from .model import POSITION, UNKNOWN, PerceptionConfig, classify
from .robot_body import Shape
from .self_filter import inside
from .state import Placed, assign_names, build_state, infer_atoms, position_landmarks


@dataclass
class Timings:
    """Seconds spent in each stage of the last detection (benchmarks)."""

    unpack: float = 0.0
    segmentation: float = 0.0
    inference: float = 0.0
    self_filter: float = 0.0  # part of segmentation: removing the robot's own points
    self_points: int = 0  # how many points the self-filter removed


@dataclass
class Perceiver:
    """Detects the tabletop world state; keeps the last landmarks to keep names stable."""

    config: PerceptionConfig = field(default_factory=PerceptionConfig)
    target_frame: str = "base"
    previous: dict[str, Landmark] = field(default_factory=dict)
    timings: Timings = field(default_factory=Timings)

    def forget(self) -> None:
        """Drop the name memory (next detection names objects afresh)."""
        self.previous = {}

    def detect(
        self,
        cloud: Any,
        transforms: Mapping[str, Pose],
        stamp: float = 0.0,
        deadline: float | None = None,
        robot: Sequence[Shape] = (),
    ) -> Perceived:
        """``transforms[frame]`` is the pose of the cloud's frame in ``target_frame``; ``robot``
        the arms' solids at the cloud's moment (:meth:`RobotBody.shapes`, in ``target_frame``):
        points inside them, grown by ``config.self_filter_padding``, are removed first.

        Raises :class:`PerceptionError` for an empty or all-NaN cloud, a frame with no
        transform, a scene without a table, or when the monotonic clock passes ``deadline``
        (checked between stages; see :mod:`.bounds`). A table with nothing on it is a world
        with no objects and every position clear.
        """
        t0 = time.perf_counter()
        frame = frame_of(cloud)
        if frame == self.target_frame:
            pose: Pose = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
        elif frame in transforms:
            pose = transforms[frame]
        else:
            raise PerceptionError(
                f"unknown frame {frame!r}: no transform to {self.target_frame!r} "
                f"(have {sorted(transforms) or 'none'}); is the camera TF published?"
            )
        xyz, rgb = unpack_xyzrgb(cloud)
        self.timings.unpack = time.perf_counter() - t0
        return self.detect_points(xyz, rgb, pose, stamp, deadline, robot)

    def detect_points(
        self,
        xyz: np.ndarray,
        rgb: np.ndarray,
        pose: Pose,
        stamp: float = 0.0,
        deadline: float | None = None,
        robot: Sequence[Shape] = (),
    ) -> Perceived:
        """Same as :meth:`detect` for (N, 3) points already unpacked (camera frame ``pose``)."""
        t0 = time.perf_counter()
        cfg = self.config
        if not all(math.isfinite(float(v)) for v in (*pose[0], *pose[1])):
            raise PerceptionError(f"the camera transform {pose} is not finite; check the camera TF")
        xyz, rgb = xyz.reshape(-1, 3), rgb.reshape(-1, 3)
        if len(xyz) == 0:
            raise PerceptionError("empty point cloud (0 points); is the camera publishing? check the cloud topic")
        ok = np.isfinite(xyz).all(axis=1)
        if not ok.any():
            raise PerceptionError(
                f"point cloud has {len(xyz)} points but all are NaN/inf; is the sensor covered "
                "or too close to the scene?"
            )
        xyz, col = thin(xyz[ok], rgb[ok], cfg.max_points)  # bounded work per cloud
        pts = sg.transform(xyz, quat_to_matrix(pose[1]), np.asarray(pose[0]))
        box = np.all((pts >= np.asarray(cfg.crop_min)) & (pts <= np.asarray(cfg.crop_max)), axis=1)
        pts, col = pts[box], col[box]
        ts = time.perf_counter()
        own = inside(pts, robot, cfg.self_filter_padding) if robot else np.zeros(len(pts), dtype=bool)
        pts, col = pts[~own], col[~own]
        self.timings.self_filter, self.timings.self_points = time.perf_counter() - ts, int(own.sum())
        plane, _ = sg.fit_table(
            pts, np.random.default_rng(cfg.seed), cfg.table_max_tilt_deg, cfg.table_max_dist, cfg.table_min_points
        )
        check_deadline(deadline, "after finding the table")
        h = plane.height(pts)
        above = (h > cfg.margin_above_table) & (h < cfg.max_object_height) & sg.inside_rect(pts[:, :2], plane.rect)
        pts, col, h = pts[above], col[above], h[above]
        hue, sat = sg.hue_sat(col)
        placed: list[Placed] = []
        groups = sg.cluster(pts[:, :2], cfg.cluster_cell, cfg.min_cluster_points)
        if len(groups) > MAX_CLUSTERS:
            raise PerceptionError(
                f"{len(groups)} separate things above the table, at most {MAX_CLUSTERS} are "
                "perceived: is the sensor noisy, or is the table plane wrong (check the crop box "
                "and the camera TF)?"
            )
        clusters = sg.merge_fragments(pts[:, :2], groups, cfg.fragment_points, cfg.fragment_gap)
        centres = [pts[idx, :2].mean(axis=0) for idx in clusters]
        eye = np.asarray(pose[0][:2])
        for s, idx in enumerate(clusters):
            check_deadline(deadline, f"while typing object {s + 1} of {len(clusters)}")
            # another cluster close by and nearer to the camera may hide part of this one
            occ = any(
                k != s
                and np.linalg.norm(c - centres[s]) < cfg.occluder_distance
                and np.linalg.norm(c - eye) < np.linalg.norm(centres[s] - eye)
                for k, c in enumerate(centres)
            )
            for lvl, (b, t) in enumerate(
                self._stack(pts[idx], h[idx], hue[idx], sat[idx], plane, occ, (float(eye[0]), float(eye[1])))
            ):
                placed.append(Placed(t, b.center, quat_from_euler(0.0, 0.0, b.yaw), b.dims, s, lvl))
        t1 = time.perf_counter()
        self.timings.segmentation = t1 - t0
        out = self._state(placed, plane, stamp)
        self.timings.inference = time.perf_counter() - t1
        return out

    def _stack(
        self,
        pts: np.ndarray,
        h: np.ndarray,
        hue: np.ndarray,
        sat: np.ndarray,
        plane: sg.Plane,
        occluded: bool = False,
        eye: tuple[float, float] = (0.0, 0.0),
    ) -> list[tuple[sg.Box, str]]:
        """Cut a cluster into layers (colour seams, then repeated identical objects) and type them."""
        cfg = self.config
        top = float(np.percentile(h, 99.8))
        cuts = sg.colour_cuts(h, hue, sat, top, cfg.colour_window, cfg.colour_threshold, cfg.min_layer)
        boxes = sg.layer_boxes(pts, h, hue, sat, plane, cuts, top, cfg.seam_trim)
        extra: list[float] = []
        for b in boxes:  # identical objects stacked show no seam: k × a type's height with its footprint
            _, alone = classify(b.dims, cfg.type_table, cfg.unknown_threshold)
            best_k, best_d = 1, alone
            for spec in cfg.type_table.values():
                k = int(round(b.dims[2] / spec.dims[2]))
                if k < 2 or abs(b.dims[2] - k * spec.dims[2]) > cfg.stack_tolerance * k:
                    continue
                _, d = classify((b.dims[0], b.dims[1], b.dims[2] / k), {"t": spec}, cfg.unknown_threshold)
                if d < best_d:
                    best_k, best_d = k, d
            extra += [b.bottom + j * b.dims[2] / best_k for j in range(1, best_k)]
        if extra:
            cuts = sorted(cuts + extra)
            boxes = sg.layer_boxes(pts, h, hue, sat, plane, cuts, top, cfg.seam_trim)
        out: list[tuple[sg.Box, str]] = []
        for i, b in enumerate(boxes):
            t = classify(b.dims, cfg.type_table, cfg.unknown_threshold, occluded and i == len(boxes) - 1)[0]
            carries = i < len(boxes) - 1  # something stands on this layer
            if carries:
                # A carrier has a flat top and its footprint is partly hidden by what it carries
                # (and inflated when that was placed off-centre: a CUBE then passes for a BASE),
                # so its height decides the type whenever it singles one out.
                ct, cb = self._carrier_type(b, eye)
                if ct != UNKNOWN:
                    t, b = ct, cb
            out.append((b, t))
        return out

    def _carrier_type(self, b: sg.Box, eye: tuple[float, float]) -> tuple[str, sg.Box]:
        """Type a lower stack layer whose footprint is hidden by the object on it.

        Mirroring its visible walls through the centre of the object above inflates the footprint
        when that object was placed a centimetre or two off-centre. What is still certain: the
        layer carries something, so its type has a flat top, and its height is seen in full. If
        exactly one flat-topped type has that height, that is the type (with the type's size),
        and its centre comes from its visible walls (:func:`segment.complete_hidden`).

        Two flat types can both fit the height (BASE 4 cm and CUBE 5 cm are 1 cm apart, and a
        layer under an off-centre object measures in between). Its visible walls then decide: a
        type whose footprint is smaller than what is seen of the layer cannot be it (a BASE's
        walls show 11 cm, no CUBE is that wide). If several types still fit, the nearest height.
        """
        cfg = self.config
        fits = [
            (n, spec)
            for n, spec in cfg.type_table.items()
            if spec.flat and abs(spec.dims[2] - b.dims[2]) <= cfg.stack_tolerance
        ]
        if len(fits) > 1:
            seen = sorted((b.visible or b).dims[:2])
            fits = [
                (n, spec)
                for n, spec in fits
                if all(s <= d + cfg.stack_tolerance for s, d in zip(seen, sorted(spec.dims[:2])))
            ]
        if not fits:
            return UNKNOWN, b
        name, spec = min(fits, key=lambda f: abs(f[1].dims[2] - b.dims[2]))
        short, long_ = sorted(spec.dims[:2])
        return name, sg.complete_hidden(b, short, long_, eye)

    def _state(self, placed: list[Placed], plane: sg.Plane, stamp: float) -> Perceived:
        cfg = self.config
        (cx, cy), _, ang = plane.rect
        table_z = plane.z_at(cx, cy)
        landmarks = position_landmarks(cfg, table_z, quat_from_euler(0.0, 0.0, 0.0))
        for name, *_ in cfg.positions:
            x, y = landmarks[name].position[:2]
            landmarks[name] = Landmark(
                name, POSITION, (x, y, plane.z_at(x, y)), landmarks[name].orientation, landmarks[name].dims
            )
        names = assign_names(placed, self.previous, cfg.same_object_distance)
        stacks: dict[str, tuple[int, int]] = {}
        for n, p in zip(names, placed):
            landmarks[n] = Landmark(n, p.type, p.center, p.orientation, p.dims)
            stacks[n] = (p.stack, p.level)
        objects = {n: lm.type for n, lm in landmarks.items()}
        atoms = infer_atoms(objects, landmarks, stacks, cfg)
        self.previous = {n: lm for n, lm in landmarks.items() if lm.type != POSITION}
        return Perceived(build_state(objects, atoms), landmarks, stamp)
