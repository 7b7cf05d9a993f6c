"""The scenario check "nothing else is disturbed", from the simulator's ground truth.

Why: a scenario's goal checks only say that the objects the plan was about ended where they
should. A swept arm that knocks a neighbour 2 cm, a tower top nudged by a passing CUBE or a
ROOF tipped over by the wrist passes them all, and on a real Baxter that is a swept table. So
after every demonstration and every executed plan step, every object that the step did not move
must be where it was (within :data:`TOLERANCE_XY` in xy and :data:`TOLERANCE_Z` in z), upright
(tilt below :data:`MAX_TILT_DEG`), and no object may lie below the table top.

"Moved by a step" is decided by the caller (the session): the step's object that its ``on`` add
effect relocates, or the object a demonstration moved. Whatever rides on a moved object (stacked
on it, directly or through other riders, in the ground truth before the step) moves with it: a
rider is compared *relative to its support*, in the support's frame (a grip turned by a quarter
turn turns the pile with it). The moved objects themselves are only checked for falling to the
floor.

The pure part (:class:`Frame`, :func:`compare`) is unit-tested with fake ground truth; the
:class:`DisturbanceWatch` reads the simulator through an injected callable and keeps the
findings of one run. TESTS AND BENCHMARKS ONLY: the product never reads ground truth.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any, Callable, Collection, Iterable, Mapping, Optional, Sequence

from iropro_baxter.core.geometry import quat_conjugate, rotate
from iropro_baxter.core.tabletop import TABLE, Body, support

#: m: how far an object the step did not move may shift in xy / in z (Kinect-free ground truth;
#: a settled object creeps well under 1 mm, a brushed one moves several).
TOLERANCE_XY = 0.005
TOLERANCE_Z = 0.005
#: deg: an object tilted this far from upright (its z axis from the vertical) is knocked over.
MAX_TILT_DEG = 10.0
#: m: a perceived landmark names the ground-truth object whose centre is this close (as
#: :meth:`~iropro_testbed.scenario.session.Session.translate` matches names).
MATCH_RADIUS = 0.04

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


@dataclass(frozen=True)
class ObjectPose:
    """One object in the ground truth: box centre, orientation (xyzw) and height (m)."""

    position: Vec3
    orientation: Quat = (0.0, 0.0, 0.0, 1.0)
    height: float = 0.05


@dataclass(frozen=True)
class Frame:
    """One reading of the ground truth: every object's pose and the objects a gripper holds."""

    objects: Mapping[str, ObjectPose]
    held: frozenset[str] = frozenset()

    @classmethod
    def from_truth(cls, truth: Mapping[str, Any]) -> Frame:
        """From ``/baxter_sim/ground_truth``'s dictionary (see :func:`iropro_testbed.sim_tools.ground_truth`)."""
        objects = {
            name: ObjectPose(
                tuple(map(float, o["position"])),  # type: ignore[arg-type]
                tuple(map(float, o["orientation"])),  # type: ignore[arg-type]
                float(o["dims"][2]),
            )
            for name, o in truth["objects"].items()
        }
        held = frozenset(o for o in (truth.get("grasped") or {}).values() if o)
        return cls(objects, held)


@dataclass(frozen=True)
class Disturbance:
    """An object that a step did not move but that moved, tilted or fell to the floor."""

    object: str
    during: str  # e.g. "during step 2 (move-claw c1 posA posB)", "before demonstration m"
    moved_mm: float  # how far it moved (relative to ``relative_to`` when set)
    dxy_mm: float
    dz_mm: float
    tilt_deg: float  # its tilt from upright afterwards
    on_floor: bool = False
    relative_to: Optional[str] = None  # the support a rider was compared to

    @property
    def text(self) -> str:
        """One line for the results table: ``cube2 moved 17 mm during step 2 (...)``."""
        what = [f"moved {self.moved_mm:.0f} mm" + (f" on {self.relative_to}" if self.relative_to else "")]
        if self.tilt_deg >= MAX_TILT_DEG:
            what.append(f"tilted {self.tilt_deg:.0f}°")
        if self.on_floor:
            what.append("fell to the floor")
        return f"{self.object} {', '.join(what)} {self.during}"

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        for k in ("moved_mm", "dxy_mm", "dz_mm", "tilt_deg"):
            d[k] = round(d[k], 1)
        d["text"] = self.text
        return d


def tilt_deg(q: Sequence[float]) -> float:
    """Angle (deg) between an object's z axis and the vertical."""
    x, y, _, _ = q
    n = sum(c * c for c in q) or 1.0
    cos = 1.0 - 2.0 * (x * x + y * y) / n
    return math.degrees(math.acos(max(-1.0, min(1.0, cos))))


def riders(frame: Frame, moved: Collection[str]) -> dict[str, str]:
    """Rider → the object it rests on, for everything stacked (directly or not) on ``moved``.

    Supports are the tabletop's ``on`` rules between objects (:func:`iropro_baxter.core.tabletop.support`
    without positions), read in ``frame``, the ground truth before the step.
    """
    bodies = {n: Body(o.position, o.height) for n, o in frame.objects.items()}
    below = {n: support(n, bodies, {}, TABLE.top_z) for n in bodies if n not in frame.held}
    out: dict[str, str] = {}
    carried = set(moved) & set(bodies)
    grew = True
    while grew:
        grew = False
        for n, s in sorted(below.items()):
            if s is not None and s in carried and n not in carried:
                out[n] = s
                carried.add(n)
                grew = True
    return out


def _relative(o: ObjectPose, s: ObjectPose) -> Vec3:
    """``o``'s centre in the frame of its support ``s``."""
    d = tuple(a - b for a, b in zip(o.position, s.position))
    return rotate(quat_conjugate(s.orientation), d)


def compare(
    before: Frame,
    after: Frame,
    moved: Iterable[str],
    *,
    during: str,
    table_z: float = TABLE.top_z,
    tolerance_xy: float = TOLERANCE_XY,
    tolerance_z: float = TOLERANCE_Z,
    max_tilt_deg: float = MAX_TILT_DEG,
) -> list[Disturbance]:
    """What the step between ``before`` and ``after`` disturbed, besides ``moved`` and its riders.

    A condition already true before (an object on the floor, or tilted, since an earlier step)
    is reported again only if the object also moved now, so each finding names the step that
    caused it. Objects missing from either frame are ignored (the simulator never removes one).
    """
    moved_set = set(moved) & set(before.objects)
    ride = riders(before, moved_set)
    out: list[Disturbance] = []
    for name in sorted(set(before.objects) & set(after.objects)):
        b, a = before.objects[name], after.objects[name]
        floor_now = a.position[2] < table_z
        floor_new = floor_now and not b.position[2] < table_z
        if name in moved_set:
            if floor_new:
                out.append(_finding(name, during, b.position, a.position, a, floor_now, None))
            continue
        sup = ride.get(name)
        if sup is not None and sup in after.objects:
            rb, ra = _relative(b, before.objects[sup]), _relative(a, after.objects[sup])
        else:
            sup, rb, ra = None, b.position, a.position
        dxy = math.hypot(ra[0] - rb[0], ra[1] - rb[1])
        dz = ra[2] - rb[2]
        shifted = dxy > tolerance_xy or abs(dz) > tolerance_z
        tilt_a = tilt_deg(a.orientation)
        tilted = tilt_a >= max_tilt_deg and (tilt_deg(b.orientation) < max_tilt_deg or shifted)
        if shifted or tilted or floor_new:
            out.append(_finding(name, during, rb, ra, a, floor_now, sup))
    return out


def _finding(
    name: str, during: str, rb: Sequence[float], ra: Sequence[float], a: ObjectPose, floor: bool, sup: Optional[str]
) -> Disturbance:
    d = [x - y for x, y in zip(ra, rb)]
    return Disturbance(
        name,
        during,
        1000 * math.sqrt(sum(c * c for c in d)),
        1000 * math.hypot(d[0], d[1]),
        1000 * d[2],
        tilt_deg(a.orientation),
        floor,
        sup,
    )


def faults(
    frame: Frame, *, during: str, table_z: float = TABLE.top_z, max_tilt_deg: float = MAX_TILT_DEG
) -> list[Disturbance]:
    """Objects already on the floor or tilted in ``frame`` (the scene as it starts)."""
    return [
        Disturbance(n, during, 0.0, 0.0, 0.0, tilt_deg(o.orientation), o.position[2] < table_z)
        for n, o in sorted(frame.objects.items())
        if o.position[2] < table_z or tilt_deg(o.orientation) >= max_tilt_deg
    ]


def nearest_object(frame: Frame, xyz: Sequence[float], within: float = MATCH_RADIUS) -> Optional[str]:
    """The ground-truth object whose centre is nearest ``xyz`` (a perceived landmark), if within ``within``."""
    best = min(((math.dist(o.position, xyz), n) for n, o in frame.objects.items()), default=None)
    return best[1] if best is not None and best[0] <= within else None


def relocated_parameters(add_effects: Iterable[Any]) -> list[str]:
    """Parameter names (without ``?``) that an action's ``on`` add effects put somewhere new."""
    return sorted({a.args[0].lstrip("?") for a in add_effects if a.predicate == "on" and a.args})


@dataclass
class DisturbanceWatch:
    """Keeps "nothing else is disturbed" for one run: windows over the ground truth.

    Each :meth:`window` pair (``begin`` … ``end``) compares the ground truth before and after a
    demonstration or plan step. The time between windows (detections move an arm out of the
    camera's view, execution is set up) is checked too, with only the held objects moved, so a
    disturbance is never missed, only attributed to "before <the next step>".
    """

    read: Callable[[], Mapping[str, Any]]  # the simulator's ground truth
    table_z: float = TABLE.top_z
    found: list[Disturbance] = field(default_factory=list)
    #: every window checked, as "label: moved objects" (the run's JSON keeps it, for diagnosis)
    windows: list[str] = field(default_factory=list)
    _last: Optional[Frame] = None

    def frame(self) -> Frame:
        return Frame.from_truth(self.read())

    def start(self) -> None:
        """The first reading; an object already on the floor or tilted is reported "at the start"."""
        self._last = self.frame()
        self.found += faults(self._last, during="at the start", table_z=self.table_z)

    def begin(self, label: str) -> Frame:
        """The ground truth before ``label``; what moved since the last window is checked first."""
        return self._gap(f"before {label}")

    def _gap(self, during: str) -> Frame:
        now = self.frame()
        if self._last is None:
            self.found += faults(now, during="at the start", table_z=self.table_z)
        else:  # nothing but what a gripper holds (and what rides on it) may move here
            self.found += compare(self._last, now, self._last.held | now.held, during=during, table_z=self.table_z)
        self._last = now
        return now

    def end(self, label: str, moved: Iterable[str]) -> None:
        """The ground truth after ``label`` compared with its :meth:`begin`; ``moved`` are scene names."""
        now = self.frame()
        moved = sorted(set(moved))
        if self._last is not None:
            self.found += compare(self._last, now, moved, during=f"during {label}", table_z=self.table_z)
            self.windows.append(f"{label}: moved {', '.join(moved) or 'nothing'}")
        self._last = now

    def finish(self) -> None:
        """After the last operation: anything that moved since the last window."""
        if self._last is not None:
            self._gap("after the last operation")

    @property
    def texts(self) -> list[str]:
        return [d.text for d in self.found]


__all__ = [
    "Frame",
    "ObjectPose",
    "Disturbance",
    "DisturbanceWatch",
    "compare",
    "riders",
    "faults",
    "tilt_deg",
    "nearest_object",
    "relocated_parameters",
    "TOLERANCE_XY",
    "TOLERANCE_Z",
    "MAX_TILT_DEG",
]
