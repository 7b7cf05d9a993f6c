"""Where the 3-D view's name labels go so that none overlaps another, and the standard views.

Why a layout: a label drawn straight above each object overlaps its neighbours as soon as two
objects line up along the view (posM behind posB, a CUBE on posA next to it): the first-time user
of issue 16 could not read which name was whose. The GUI's labels have a constant on-screen size
(viser: a 12 px em in an 800 px tall viewport, scaled with the viewport's height), and a
perspective camera maps a world point to the screen in units of the viewport's height
independently of its width. So the layout can be computed exactly for a camera (pose and
vertical field of view) in *viewport-height units* and holds for any window size.

Each label is moved, if it must, in the plane through its anchor facing the camera (offsets
along the camera's right and up axes keep the depth, so a screen offset is an exact world
offset); the GUI draws a leader line from the anchor (the object's top) to the moved label.

Pure: numpy only. Points are in the robot ``base`` frame (m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from .errors import IroproInputError
from .tabletop import TABLE

Vec3 = tuple[float, float, float]
#: A box on screen: (left, bottom, right, top) in viewport-height units, origin at the centre, v up.
ScreenBox = tuple[float, float, float, float]

#: viser's default vertical field of view (rad).
DEFAULT_FOV = 1.3089969389957472
#: One em of a screen-size label, in viewport heights (12 px of 800).
EM = 12.0 / 800.0
#: Average advance of one character, in ems (system sans-serif, mixed case and digits), kept
#: generous so that the estimate is never narrower than what the browser draws.
CHAR_EM = 0.62
#: Label background: the line (1.25 em) plus padding, and the side padding, in ems.
BOX_HEIGHT_EM = 1.5
BOX_PAD_EM = 0.6
#: Gap kept between two labels (viewport heights).
GAP = 0.004


class LayoutError(IroproInputError, ValueError):
    """Invalid layout input; the message names the field and the fix."""


@dataclass(frozen=True)
class View:
    """A camera: where it is, what it looks at, its up direction and vertical field of view."""

    name: str
    position: Vec3
    look_at: Vec3
    up: Vec3 = (0.0, 0.0, 1.0)
    fov: float = DEFAULT_FOV

    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(forward, right, up) unit vectors of the camera in the world."""
        f = np.subtract(self.look_at, self.position).astype(float)
        n = float(np.linalg.norm(f))
        if not math.isfinite(n) or n < 1e-9:
            raise LayoutError(f"view {self.name!r}: position and look_at coincide; give two different points")
        f /= n
        r = np.cross(f, np.asarray(self.up, float))
        if float(np.linalg.norm(r)) < 1e-9:
            raise LayoutError(f"view {self.name!r}: looks along its up direction; tilt it or change up")
        r /= np.linalg.norm(r)
        return f, r, np.cross(r, f)

    @property
    def focal(self) -> float:
        """Screen units (viewport heights) per unit of (lateral offset / depth)."""
        return 1.0 / (2.0 * math.tan(self.fov / 2.0))

    def project(self, p: Sequence[float]) -> tuple[float, float, float]:
        """(u, v, depth): screen position in viewport heights (centre 0, v up) and depth (m)."""
        f, r, u = self.axes()
        d = np.asarray(p, float) - np.asarray(self.position, float)
        z = float(d @ f)
        if z <= 1e-6:
            raise LayoutError(f"view {self.name!r}: the point {tuple(p)} is behind the camera")
        return float(d @ r) / z * self.focal, float(d @ u) / z * self.focal, z


def _table_views() -> dict[str, View]:
    cx, cy = TABLE.center_xy
    top = TABLE.top_z
    far = cx + TABLE.size[0] / 2
    return {
        # the user's side: opposite the robot, the marked positions in the middle, the robot behind
        "front": View("front", (far + 0.6, cy, top + 0.55), (cx - 0.07, cy, top - 0.08)),
        # from above, the robot at the top of the screen
        "top": View("top", (cx + 0.02, cy, top + 1.35), (cx, cy, top)),
        # above and behind the robot's head (clear of it), as the robot looks at the table
        "robot": View("robot", (-0.15, cy, top + 1.45), (cx + 0.05, cy, top)),
    }


#: The standard views of the GUI's view buttons; ``front`` is the default camera.
VIEWS: dict[str, View] = _table_views()
DEFAULT_VIEW = VIEWS["front"]


@dataclass(frozen=True)
class Placement:
    """Where a label goes: ``position`` (its bottom centre, world), the ``anchor`` it names (the
    object's top), its box on screen in the layout's view, and whether it was moved (a leader
    line is drawn from the anchor to it then)."""

    name: str
    text: str
    anchor: Vec3
    position: Vec3
    box: ScreenBox
    moved: bool


def label_size(text: str, em: float = EM) -> tuple[float, float]:
    """(width, height) of a label's background on screen, in viewport heights."""
    return (len(text) * CHAR_EM + BOX_PAD_EM) * em, BOX_HEIGHT_EM * em


def overlaps(a: ScreenBox, b: ScreenBox, gap: float = 0.0) -> bool:
    """Whether two screen boxes come closer than ``gap``."""
    return a[0] < b[2] + gap and b[0] < a[2] + gap and a[1] < b[3] + gap and b[1] < a[3] + gap


def _candidates(w: float, h: float, rings: int) -> list[tuple[float, float]]:
    """Screen offsets (du, dv) of a label from just above its anchor, cheapest first: straight
    up in half-rows, then also sideways by half-widths (a label may never go below its anchor)."""
    out = []
    for i in range(rings * 2 + 1):
        for j in range(-rings, rings + 1):
            du, dv = j * w * 0.55, i * h * 0.5
            out.append((abs(du) * 1.3 + dv, du, dv))
    out.sort()
    return [(du, dv) for _, du, dv in out]


def layout_labels(
    anchors: Mapping[str, tuple[Sequence[float], str]],
    view: View = DEFAULT_VIEW,
    *,
    em: float = EM,
    lift: float = 0.01,
    gap: float = GAP,
) -> dict[str, Placement]:
    """Place one label per anchor so that no two overlap in ``view``.

    Args:
        anchors: name → (the point the label names, e.g. the object's top centre; its text).
        view: the camera the layout is for (the GUI's default or the last standard view chosen).
        em: one em in viewport heights (the labels' font size).
        lift: the gap (viewport heights) between an anchor and its label when not moved.
        gap: the smallest gap between two labels.

    Labels nearer the bottom of the screen are placed first (they are in front); each takes the
    cheapest offset (up, then sideways) where it overlaps no placed label and covers no other
    anchor. When every offset is taken (a very crowded view) it goes above all placed labels.
    """
    f, r, u = view.axes()
    proj: dict[str, tuple[float, float, float]] = {}
    for n, (p, _) in anchors.items():
        if len(p) != 3 or not all(math.isfinite(float(c)) for c in p):
            raise LayoutError(f"anchors[{n!r}]: expected a finite point (x, y, z), got {tuple(p)!r}")
        proj[n] = view.project(p)
    order = sorted(anchors, key=lambda n: (proj[n][1], proj[n][0], n))
    placed: list[ScreenBox] = []
    out: dict[str, Placement] = {}
    for n in order:
        text = anchors[n][1]
        w, h = label_size(text, em)
        u0, v0, depth = proj[n]
        others = [(proj[m][0], proj[m][1]) for m in anchors if m != n]

        def box_at(du: float, dv: float) -> ScreenBox:
            cu, bv = u0 + du, v0 + lift + dv
            return (cu - w / 2, bv, cu + w / 2, bv + h)

        def free(b: ScreenBox, strict: bool) -> bool:
            if any(overlaps(b, q, gap) for q in placed):
                return False
            return not strict or not any(b[0] <= a <= b[2] and b[1] <= c <= b[3] for a, c in others)

        choice = None
        cands = _candidates(w, h, 4)
        for strict in (True, False):
            choice = next(((du, dv) for du, dv in cands if free(box_at(du, dv), strict)), None)
            if choice is not None:
                break
        if choice is None:  # crowded: above everything placed so far
            top = max(q[3] for q in placed)
            choice = (0.0, top + gap * 2 - (v0 + lift))
        du, dv = choice
        b = box_at(du, dv)
        scale = depth / view.focal  # metres per viewport height at this depth
        a = np.asarray(anchors[n][0], float)
        world = a + r * du * scale + u * (dv + lift) * scale
        out[n] = Placement(
            n,
            text,
            (float(a[0]), float(a[1]), float(a[2])),
            (float(world[0]), float(world[1]), float(world[2])),
            b,
            bool(du != 0.0 or dv != 0.0),
        )
        placed.append(b)
    return out


def screen_boxes(placements: Mapping[str, Placement], view: View, em: float = EM) -> dict[str, ScreenBox]:
    """The boxes of ``placements`` re-projected from their world positions in ``view`` (what the
    browser draws; tests compare them pairwise)."""
    out = {}
    for n, pl in placements.items():
        u0, v0, _ = view.project(pl.position)
        w, h = label_size(pl.text, em)
        out[n] = (u0 - w / 2, v0, u0 + w / 2, v0 + h)
    return out
