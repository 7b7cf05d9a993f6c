"""When an arm left where it is spoils a detection: the rule the clear-view world parks by (pure).

Why a rule: parking both arms at neutral before every detection (the arms' own points are
removed by :mod:`.self_filter` now) cost ~2 s of robot time per plan step. An arm only has to
move when what perception must see is hidden by it or lies against it. Geometric and
deterministic (no timing): the camera's position, the arms' solids at their current joints
(:mod:`.robot_body`) and the landmarks that matter decide.

**The rule.** A landmark *matters* when it is a marked position or an object of the previous
or of the current detection (one made with the arms where they are: what a step moved shows
up in it, or hides a previous object or a position). For each, its box is sampled on a regular
grid (:data:`SAMPLE_SPACING`): the top face and the side faces that face the camera, i.e. what
the camera can see of it. An arm *occludes* it when

1. **contact**: any sample of the box's whole surface lies within the self-filter's padding
   of an arm solid (plus the grid spacing, so no solid slips between samples): those points
   would be filtered away with the arm (a claw still round the object it let go); or
2. **sight**: more than :data:`MAX_HIDDEN` of its visible samples have a line of sight from the
   camera that passes through an arm solid grown by :data:`SIGHT_MARGIN`.

An arm that occludes nothing is left where it is; one that occludes something is parked and the
detection repeated (:class:`iropro_baxter.robot.clear_view.ClearViewWorld`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

import numpy as np

from ..geometry import quat_to_matrix
from ..world import Landmark
from .robot_body import RobotBody, Shape
from .self_filter import SELF_FILTER_PADDING, inside, segments_hit

#: m between surface samples of a landmark (a CUBE's 5 cm face gets 6 × 6).
SAMPLE_SPACING = 0.01
#: m added to the arm's solids for lines of sight (joint encoders, the visual meshes vs the URDF
#: primitives): a sight line that close to the arm may already end on it.
SIGHT_MARGIN = 0.01
#: Fraction of a landmark's visible samples an arm may hide. Measured (the simulated Kinect
#: with its noise, 10 scenes of 1-3-object stacks, 405 claw or suction poses 5-15 cm above an
#: object, straight or 3 cm off): with the arm left in place and its points filtered, every
#: detection in which no arm touched a landmark and none hid more than 80% of one gave the same
#: world as with the arms parked (types, poses within 3 cm, every atom); wrong ones all had a
#: landmark 85-100% hidden or touched. 25% keeps a factor 3 from there. A claw 10 cm above what
#: it placed hides 3-15% of it; an arm reaching across the table hides what is under its forearm.
MAX_HIDDEN = 0.25


@dataclass(frozen=True)
class Occlusion:
    """Why ``arm`` must move before detecting: it hides or touches ``landmark``."""

    arm: str
    landmark: str
    reason: str

    def __str__(self) -> str:
        return f"the {self.arm} arm {self.reason} {self.landmark}"


def _grid(n: float) -> np.ndarray:
    """Sample coordinates in [-1, 1] along a side of length ``n`` m (both ends included)."""
    k = max(2, int(np.ceil(n / SAMPLE_SPACING)) + 1)
    return np.linspace(-1.0, 1.0, k)


def box_faces(lm: Landmark) -> list[tuple[np.ndarray, np.ndarray]]:
    """(outward normal, (M, 3) samples) of each of the landmark box's six faces, in base."""
    rot = quat_to_matrix(lm.orientation)
    c, half = np.asarray(lm.position, dtype=np.float64), np.asarray(lm.dims, dtype=np.float64) / 2
    faces = []
    for axis in range(3):
        u, v = [k for k in range(3) if k != axis]
        gu, gv = np.meshgrid(_grid(2 * half[u]), _grid(2 * half[v]))
        for sign in (1.0, -1.0):
            local = np.zeros((gu.size, 3))
            local[:, axis] = sign * half[axis]
            local[:, u], local[:, v] = gu.ravel() * half[u], gv.ravel() * half[v]
            normal = rot[:, axis] * sign
            faces.append((normal, c + local @ rot.T))
    return faces


def visible_samples(
    lm: Landmark, eye: Sequence[float], faces: list[tuple[np.ndarray, np.ndarray]] | None = None
) -> np.ndarray:
    """Samples of the faces of ``lm`` that face ``eye`` (its top always: it gives the height);
    ``faces``: :func:`box_faces` of ``lm`` if already made."""
    e = np.asarray(eye, dtype=np.float64)
    c = np.asarray(lm.position, dtype=np.float64)
    out = []
    for normal, pts in faces if faces is not None else box_faces(lm):
        centre = pts.mean(axis=0)
        top = normal[2] > 0.9
        if top or (abs(normal[2]) < 0.5 and float(np.dot(normal, e - centre)) > 0.0):
            out.append(pts)
    return np.concatenate(out) if out else c[None, :]


@functools.lru_cache(maxsize=256)
def _samples(
    position: tuple[float, float, float],
    orientation: tuple[float, float, float, float],
    dims: tuple[float, float, float],
    eye: tuple[float, float, float],
) -> tuple[np.ndarray, np.ndarray]:
    """(whole surface, visible) samples of a landmark box, kept: the clear-view world asks about
    the same landmarks for every swing it tries (read-only arrays)."""
    lm = Landmark("", "", position, orientation, dims)
    faces = box_faces(lm)
    whole, visible = np.concatenate([pts for _, pts in faces]), visible_samples(lm, eye, faces)
    whole.flags.writeable = visible.flags.writeable = False
    return whole, visible


def occlusions(
    eye: Sequence[float],
    shapes: Sequence[Shape],
    landmarks: Iterable[Landmark],
    padding: float = SELF_FILTER_PADDING,
    max_hidden: float = MAX_HIDDEN,
) -> list[Occlusion]:
    """Every (arm, landmark) where an arm of ``shapes`` occludes a landmark (see the module rule),
    sorted by arm then landmark name; empty when the arms may stay where they are.

    All landmarks' samples go through the contact and sight tests in one call per arm (the
    per-call cost of the vectorised tests, not the samples, dominated: 10 landmarks took ~45 ms
    one by one, and the clear-view world asks this up to 17 times when it swings an arm)."""
    if not 0.0 <= max_hidden < 1.0:
        raise ValueError(f"max_hidden must be a fraction in [0, 1), got {max_hidden}")
    by_arm: dict[str, list[Shape]] = {}
    for s in shapes:
        by_arm.setdefault(s.arm, []).append(s)
    lms = sorted(landmarks, key=lambda m: m.name)
    if not lms or not by_arm:
        return []
    surfaces, seen = [], []
    for lm in lms:
        whole, visible = _samples(lm.position, lm.orientation, lm.dims, tuple(float(v) for v in eye))
        surfaces.append(whole)
        seen.append(visible)
    surface_at = np.cumsum([0] + [len(p) for p in surfaces])
    seen_at = np.cumsum([0] + [len(p) for p in seen])
    all_surface, all_seen = np.concatenate(surfaces), np.concatenate(seen)
    found: list[Occlusion] = []
    for arm in sorted(by_arm):
        solids = by_arm[arm]
        near = inside(all_surface, solids, padding + SAMPLE_SPACING)
        hid = segments_hit(eye, all_seen, solids, SIGHT_MARGIN)
        for k, lm in enumerate(lms):
            if near[surface_at[k] : surface_at[k + 1]].any():
                found.append(Occlusion(arm, lm.name, f"is within {padding * 100:.0f} cm of"))
                continue
            hidden = float(hid[seen_at[k] : seen_at[k + 1]].mean())
            if hidden > max_hidden:
                found.append(Occlusion(arm, lm.name, f"hides {hidden:.0%} of"))
    return sorted(found, key=lambda o: (o.arm, o.landmark))


@dataclass(frozen=True)
class ArmView:
    """The camera's position and the robot's arms: what the clear-view world asks the rule.

    ``eye``: the camera's optical centre in base (its TF); ``body``: the arms' kinematics and
    solids (the robot's URDF); ``max_hidden``: see :data:`MAX_HIDDEN`.
    """

    body: RobotBody
    eye: tuple[float, float, float]
    max_hidden: float = MAX_HIDDEN

    def occlusions(
        self, joints: Mapping[str, float], landmarks: Iterable[Landmark], arms: Sequence[str] | None = None
    ) -> list[Occlusion]:
        """:func:`occlusions` of the arms (all, or ``arms``) at ``joints``, duplicates dropped
        (the same name in two detections)."""
        seen: set[tuple[str, ...]] = set()
        unique = []
        for lm in landmarks:
            key = (lm.name, *(f"{v:.4f}" for v in (*lm.position, *lm.orientation, *lm.dims)))
            if key not in seen:
                seen.add(key)
                unique.append(lm)
        found = occlusions(self.eye, self.body.shapes(joints, arms), unique, max_hidden=self.max_hidden)
        out: list[Occlusion] = []
        for o in found:
            if not out or (out[-1].arm, out[-1].landmark) != (o.arm, o.landmark):
                out.append(o)
        return out
