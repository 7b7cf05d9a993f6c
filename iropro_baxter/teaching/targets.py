"""Assisted teaching targets: where the gripper should go to be above, at or placing on a landmark.

Why: a novice dragging a 6-DOF gizmo onto a 4 cm BASE took tens of minutes (issue 16). A taught
program only needs the *saved* poses to be right, so the GUI offers "move above it", "go down to
grasp height" and "place on it" for a landmark the user picks, plus nudges of 1 cm and quarter
turns. This module computes those poses (pure maths, no robot); the GUI tries them in order with
IK and moves through the collision-checked teleoperation.

Conventions: poses are (xyz, quaternion xyzw) in the robot base frame; a landmark's top is its
origin plus half its height (:func:`~iropro_baxter.core.poses.landmark_pose`). The grasp depths and
place gaps are the shipped scenarios' (README "Poses and grasps"): the suction cup sits on the
top face; the claw's fingers hold a CUBE 2 cm and a ROOF 3.2 cm below the top (on its vertical
walls, below the gable). At yaw 0 the claw closes along base y, so the yaw is chosen to close
across the object's narrow side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Optional, Sequence

from ..core.actions.program import PoseKeyframe, Step, held_reference
from ..core.errors import IroproInputError
from ..core.geometry import Pose, rotate, top_down, turned_about_vertical
from ..core.tabletop import TABLE
from ..core.world import Landmark

#: m above the top of what the gripper is over ("move above it"); also what is carried clears it.
ABOVE = 0.10
#: m below an object's top the endpoint goes to grasp it, per (gripper kind, object type).
GRASP_DEPTH: dict[tuple[str, str], float] = {
    ("suction", "base"): 0.0,
    ("suction", "cube"): 0.0,
    ("electric", "cube"): 0.02,
    ("electric", "roof"): 0.032,
    ("electric", "base"): 0.02,
}
#: m between a carried object's bottom and the top it is put on, per gripper kind (it drops that far).
PLACE_GAP: dict[str, float] = {"suction": 0.005, "electric": 0.005}
#: m of one nudge, rad of one turn (the GUI's buttons).
NUDGE = 0.01
TURN = math.pi / 2


class TargetError(IroproInputError, ValueError):
    """An assisted target cannot be computed; the message says what to choose instead."""


@dataclass(frozen=True)
class Held:
    """What the gripper carries: the object's name and height, and where the endpoint holds it
    (``grip_z``: m of the endpoint above the object's top at the grasp, negative for a claw)."""

    name: str
    height: float
    grip_z: float

    def bottom(self, endpoint_z: float) -> float:
        """The z of the carried object's bottom with the endpoint at ``endpoint_z``."""
        return endpoint_z - self.grip_z - self.height


def top_z(lm: Landmark) -> float:
    """The z of a landmark's top face (a position: its mark's top)."""
    return lm.position[2] + lm.dims[2] / 2


def heading(q: Sequence[float]) -> float:
    """The yaw (rad) of a gripper's x axis in the table plane (0 along base x)."""
    x = rotate(q, (1.0, 0.0, 0.0))
    return math.atan2(x[1], x[0])


def wrap(a: float) -> float:
    """An angle in (-pi, pi]."""
    a = math.fmod(a + math.pi, 2 * math.pi)
    return a + math.pi if a <= 0 else a - math.pi


def grasp_depth(kind: str, lm: Landmark) -> float:
    """How far below ``lm``'s top the endpoint grasps it (m). Raises TargetError for a position
    (nothing to grasp) or a ROOF with suction (its gable lets no cup seal)."""
    if lm.type == "position":
        raise TargetError(f"{lm.name} is a position, not an object: choose an object to grasp, or 'place on it'")
    if kind == "suction" and lm.type == "roof":
        raise TargetError(
            f"a suction cup cannot seal on {lm.name} (a ROOF: its top is a ridge); teach it with the left arm's claw"
        )
    if (kind, lm.type) in GRASP_DEPTH:
        return GRASP_DEPTH[(kind, lm.type)]
    return 0.0 if kind == "suction" else min(0.02, lm.dims[2] / 2)  # an unknown box: its measured height


def _orderly(yaws: Sequence[float], now: float) -> list[float]:
    """``yaws`` (wrapped, without repeats), the one closest to the current heading first."""
    out: list[float] = []
    for y in sorted((wrap(y) for y in yaws), key=lambda y: abs(wrap(y - now))):
        if all(abs(wrap(y - o)) > 1e-6 for o in out):
            out.append(y)
    return out


def grip_yaws(lm: Optional[Landmark], kind: str, now: float) -> list[float]:
    """Top-down yaws to try for reaching ``lm``, best first: a claw closes across the object's
    narrow side (a CUBE: any quarter turn); a suction cup, or a position, takes any quarter turn
    starting from the current heading ``now`` (the wrist turns least)."""
    quarter = [now + k * TURN for k in (0, 1, -1, 2)]
    if lm is None or kind != "electric" or lm.type == "position":
        return _orderly(quarter, now)
    yaw = heading(lm.orientation)
    dx, dy = lm.dims[0], lm.dims[1]
    if abs(dx - dy) < 0.005:  # square: every quarter turn grips it the same
        return _orderly([yaw + k * TURN for k in range(4)], now)
    narrow = yaw if dx < dy else yaw + TURN
    return _orderly([narrow - TURN, narrow + TURN], now)  # closing axis (yaw + 90 deg) along the narrow side


def above_targets(lm: Landmark, kind: str, q_now: Sequence[float], held: Optional[Held] = None) -> list[Pose]:
    """'Move above it': ABOVE over ``lm``'s top, pointing down; with ``held``, so that the carried
    object's bottom is ABOVE over it (keeping the held object's heading first)."""
    z = top_z(lm) + ABOVE + (held.height + held.grip_z if held is not None else 0.0)
    yaws = _held_yaws(q_now) if held is not None else grip_yaws(lm, kind, heading(q_now))
    return [((lm.position[0], lm.position[1], z), top_down(y)) for y in yaws]


def grasp_targets(lm: Landmark, kind: str, q_now: Sequence[float]) -> list[Pose]:
    """'Go down to grasp height': the endpoint at ``lm``'s grasp height, pointing down."""
    z = top_z(lm) - grasp_depth(kind, lm)
    return [((lm.position[0], lm.position[1], z), top_down(y)) for y in grip_yaws(lm, kind, heading(q_now))]


def place_targets(lm: Landmark, kind: str, q_now: Sequence[float], held: Optional[Held]) -> list[Pose]:
    """'Place on it': the carried object's bottom PLACE_GAP above ``lm``'s top, centred on it."""
    if held is None:
        raise TargetError("nothing is held: grasp an object first (go down to grasp height, then Close gripper)")
    if lm.name == held.name:
        raise TargetError(f"{lm.name} is the object being carried: choose where to put it")
    z = top_z(lm) + PLACE_GAP.get(kind, 0.005) + held.height + held.grip_z
    return [((lm.position[0], lm.position[1], z), top_down(y)) for y in _held_yaws(q_now)]


def _held_yaws(q_now: Sequence[float]) -> list[float]:
    """A carried object keeps its heading (a half turn leaves a box's footprint the same)."""
    now = heading(q_now)
    return _orderly([now, now + math.pi], now)


#: Where "point down" pulls the gripper in when it cannot point down where it is: above the table
#: on the arm's side (y sign of the gripper), within every arm's reach pointing down.
READY = (0.65, 0.35, 0.10)


def down_targets(pose: Pose, pull_in: int = 4) -> list[Pose]:
    """'Point the gripper straight down' here: the current heading first, then quarter turns (the
    start pose cannot reach down at every heading; yaw 0 alone failed in issue 16). Then the same
    at points pulled in towards READY in ``pull_in`` steps: at the start pose the arm is stretched
    out to its side (0.64, -0.84, 0.14) and cannot point down there at any heading."""
    now = heading(pose[1])
    yaws = _orderly([now + k * TURN for k in (0, 1, -1, 2)], now)
    (x, y, z) = pose[0]
    ready = (READY[0], math.copysign(READY[1], y), READY[2])
    out: list[Pose] = []
    for k in range(pull_in + 1):
        t = k / pull_in if pull_in else 0.0
        p = (x + (ready[0] - x) * t, y + (ready[1] - y) * t, z + (ready[2] - z) * t)
        out += [(p, top_down(a)) for a in yaws]
    return out


def nudged(pose: Pose, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> Pose:
    """``pose`` moved along the base (table) axes, same orientation."""
    (x, y, z), q = pose
    return ((x + dx, y + dy, z + dz), q)


def turned(pose: Pose, angle: float) -> Pose:
    """``pose`` turned by ``angle`` about the vertical through the endpoint (a quarter-turn button)."""
    return (pose[0], turned_about_vertical(pose[1], angle))


def held_now(steps: Sequence[Step], landmarks: Mapping[str, Landmark]) -> Optional[Held]:
    """What the demonstration holds after ``steps`` (from its grasp keyframe), or None."""
    held = held_reference(steps)
    if held is None or held[0] not in landmarks:
        return None
    grasp = next(s for s in reversed(steps) if isinstance(s, PoseKeyframe) and s.reference == held[0])
    return Held(held[0], landmarks[held[0]].dims[2], float(grasp.pose[0][2]))


def surface_below(
    xy: Sequence[float], landmarks: Mapping[str, Landmark], exclude: Sequence[str] = (), table_z: float = TABLE.top_z
) -> tuple[float, Optional[str]]:
    """(z, name) of the highest top under ``xy`` (an object or position whose footprint holds it),
    else the table (name None): where the drop line ends."""
    best: tuple[float, Optional[str]] = (table_z, None)
    for lm in landmarks.values():
        if lm.name in exclude:
            continue
        if abs(xy[0] - lm.position[0]) <= lm.dims[0] / 2 and abs(xy[1] - lm.position[1]) <= lm.dims[1] / 2:
            if top_z(lm) > best[0]:
                best = (top_z(lm), lm.name)
    return best


def cm(d: float) -> str:
    return f"{d * 100:.1f} cm"


def where_in_words(point: Sequence[float], landmarks: Mapping[str, Landmark], held: Optional[Held] = None) -> str:
    """The gripper (or what it carries) relative to the nearest landmark, as a sentence:
    "The gripper is 10.0 cm above base1 (BASE), 0.4 cm off its centre." Nearest is horizontal
    distance to the landmark's centre; the carried object itself is not a candidate."""
    cands = [lm for lm in landmarks.values() if held is None or lm.name != held.name]
    if not cands:
        return "No landmark detected yet: press 'Start demonstration'."
    lm = min(cands, key=lambda l: (math.hypot(point[0] - l.position[0], point[1] - l.position[1]), l.name))
    side = math.hypot(point[0] - lm.position[0], point[1] - lm.position[1])
    what = f"{lm.name} ({'position' if lm.type == 'position' else lm.type.upper()})"
    if held is not None:
        up = held.bottom(point[2]) - top_z(lm)
        subject = f"Holding {held.name}: its bottom is"
    else:
        up = point[2] - top_z(lm)
        subject = "The gripper is"
    vert = f"{cm(up)} above" if up >= 0 else f"{cm(-up)} below the top of"
    return f"{subject} {vert} {what}, {cm(side)} off its centre."


__all__ = [
    "ABOVE",
    "GRASP_DEPTH",
    "PLACE_GAP",
    "NUDGE",
    "TURN",
    "Held",
    "TargetError",
    "top_z",
    "heading",
    "grasp_depth",
    "grip_yaws",
    "above_targets",
    "grasp_targets",
    "place_targets",
    "down_targets",
    "nudged",
    "turned",
    "held_now",
    "surface_below",
    "where_in_words",
    "cm",
]
