"""The tabletop model (the one place for it): the table, iRoPro's marked positions, the object
types BASE / CUBE / ROOF, and the geometric rules that say what is ``on`` what and what is ``clear``.

Why one module: the same facts used to be written in the simulator's scene defaults, its bundled
scene file, the perception defaults, the test bed's ground truth and the GUI, and they had
drifted (two sizes for a marked position, two sets of ``on`` thresholds). Everything that needs
a tabletop fact imports it from here; a scene file or a perception YAML may still override it
for one world. ``tests/core/test_single_source.py`` fails if a literal comes back elsewhere.

All coordinates are in the robot ``base`` frame (metres). Pure: no ROS, no simulator.

Table height: the top at ``z = -0.22`` is low enough that each arm reaches the marked positions
on its own side with the gripper pointing straight down (not all four: the claw arm does not
reach posA, the suction arm reaches posC only 9 cm above the table; README "Positions and
reach"), high enough that the CUBE top (-0.17) is reached without the elbows hitting the edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Collection, Mapping, Optional, Sequence

from .world import Atom

RGBA = tuple[float, float, float, float]


@dataclass(frozen=True)
class Table:
    """The table: a box from the floor up to ``top_z``."""

    size: tuple[float, float] = (0.7, 1.5)  # x, y extent
    center_xy: tuple[float, float] = (0.75, 0.0)
    top_z: float = -0.22  # table top (see the module docstring for why this height)
    floor_z: float = -0.93  # floor (Baxter's base frame is ~0.93 m above the floor)


@dataclass(frozen=True)
class Position:
    """A marked table position: a name and its centre on the table top."""

    name: str
    x: float
    y: float


@dataclass(frozen=True)
class ObjectType:
    """A kind of object on the table, as the simulator builds it and perception expects it.

    ``dims`` is the x, y, z box (the ROOF's bounding box). ``shape`` is ``box`` or ``roof``: a
    roof has vertical walls for its bottom half (the claw squeezes its 0.04 m width) and a gable
    ridge on top, so a suction cup cannot seal on it. ``thin`` and ``stackable_on`` are iRoPro's
    symbolic properties (reference B.5); ``stackable_on`` names perception types (lower case).
    """

    name: str
    dims: tuple[float, float, float]
    shape: str = "box"
    mass: float = 0.08  # kg
    color: RGBA = (0.8, 0.8, 0.8, 1.0)
    thin: bool = False
    stackable_on: tuple[str, ...] = ()

    @property
    def flat_top(self) -> bool:
        """Whether the top face is flat (a suction cup seals on it, iRoPro's ``flat``)."""
        return self.shape == "box"

    @property
    def perception_type(self) -> str:
        """The type name perception and the planner use (``base`` for ``BASE``)."""
        return self.name.lower()


TABLE = Table()

#: iRoPro's world_positions (reference B.2), in the order the simulator and perception list them.
DEFAULT_POSITIONS: tuple[Position, ...] = (
    Position("posC", 0.656, 0.25),
    Position("posM", 0.656, -0.02),
    Position("posA", 0.656, -0.33),
    Position("posB", 0.76, -0.01),
)

#: The size of a marked position (x, y, z): the 5 cm square, 5 mm thick marker perception reports
#: as the position's landmark and the GUI draws. Its origin is on the table top.
MARK_DIMS: tuple[float, float, float] = (0.05, 0.05, 0.005)

#: Reference B.3 dims; B.5 properties (flat: base and cube; thin: roof; cube and roof stack on
#: anything but a roof; base only on a base or a position).
OBJECT_TYPES: dict[str, ObjectType] = {
    "BASE": ObjectType(
        "BASE", (0.04, 0.11, 0.04), "box", 0.06, (0.9, 0.2, 0.2, 1.0), stackable_on=("base", "position")
    ),
    "CUBE": ObjectType(
        "CUBE", (0.066, 0.066, 0.05), "box", 0.08, (0.2, 0.4, 0.9, 1.0), stackable_on=("base", "cube", "position")
    ),
    "ROOF": ObjectType(
        "ROOF",
        (0.04, 0.067, 0.05),
        "roof",
        0.05,
        (0.2, 0.8, 0.3, 1.0),
        thin=True,
        stackable_on=("base", "cube", "position"),
    ),
}

#: How far (m) an object's bottom face may be from the surface below it and still rest on it.
#: 0.02 = half the thinnest object (BASE, 0.04 m): the largest tolerance that can never put an
#: object on the wrong layer of a stack (the surfaces it could rest on are >= 0.04 m apart), and
#: loose enough for contact margins and a slightly tilted object settled on an off-centre carrier.
REST_TOLERANCE = 0.02

#: XY radius (m) of ``on``: an object rests on a position when its centre is within this of the
#: position's (iRoPro's 0.07 m "variance", reference B.4), and on an object below when their
#: centres are within it. One radius for both: the nearest support wins, so the radius only says
#: whether there is one at all; 0.07 covers a CUBE or ROOF placed at the end of a BASE's 0.11 m
#: long side (centre up to 0.055 m off), which stands on it. The perception test scenes' older
#: 0.01 / 0.04 m and the test bed's 0.02 / 0.07 m gave the same truth on every scene the tests
#: and the perception benchmark build; the test bed's scenario checks were tuned with 0.02 / 0.07.
ON_RADIUS = 0.07


def position_xy(positions: Sequence[Position] = DEFAULT_POSITIONS) -> dict[str, tuple[float, float]]:
    """``{name: (x, y)}`` of ``positions`` (the form the test bed and the GUI use)."""
    return {p.name: (p.x, p.y) for p in positions}


@dataclass(frozen=True)
class Body:
    """What the ``on`` rules need to know of an object: its box centre and its height."""

    center: tuple[float, float, float]
    height: float

    @property
    def bottom(self) -> float:
        return self.center[2] - self.height / 2

    @property
    def top(self) -> float:
        return self.center[2] + self.height / 2


def support(
    name: str,
    bodies: Mapping[str, Body],
    positions: Mapping[str, Sequence[float]],
    table_z: float,
    *,
    on_radius: float = ON_RADIUS,
    rest_tolerance: float = REST_TOLERANCE,
) -> Optional[str]:
    """What object ``name`` rests on: an object, a position, or None (in the air, or on the table
    away from every position).

    An object below counts when its top is within ``rest_tolerance`` of this bottom and its centre
    within ``on_radius`` (XY); the nearest such object wins (ties: the name that sorts first).
    Otherwise, resting on the table (bottom within ``rest_tolerance`` of ``table_z``), the
    nearest position if it is within ``on_radius``. Objects are checked first so that an object
    on a thin plate is on the plate, not on the table.
    """
    me = bodies[name]
    x, y = me.center[0], me.center[1]
    below = sorted(
        (math.hypot(x - b.center[0], y - b.center[1]), n)
        for n, b in bodies.items()
        if n != name and abs(me.bottom - b.top) <= rest_tolerance
    )
    if below and below[0][0] <= on_radius:
        return below[0][1]
    if abs(me.bottom - table_z) > rest_tolerance or not positions:
        return None
    d, pos = min((math.hypot(x - float(p[0]), y - float(p[1])), n) for n, p in positions.items())
    return pos if d <= on_radius else None


def on_clear_atoms(
    bodies: Mapping[str, Body],
    positions: Mapping[str, Sequence[float]],
    table_z: float,
    held: Collection[str] = (),
    *,
    on_radius: float = ON_RADIUS,
    rest_tolerance: float = REST_TOLERANCE,
) -> frozenset[Atom]:
    """The ``on`` and ``clear`` atoms of a tabletop, from object poses (the ground-truth rules).

    ``on(a, s)`` for every object a not in ``held`` with a :func:`support` s (a held object is on
    nothing; what rests on it is still on it). ``clear(e)`` for every object and position that
    nothing is on. Used by the simulator's perception test scenes and the test bed's ground
    truth, so both judge a world by the same rules.
    """
    atoms: set[Atom] = set()
    for name in sorted(bodies):
        if name in held:
            continue
        s = support(name, bodies, positions, table_z, on_radius=on_radius, rest_tolerance=rest_tolerance)
        if s is not None:
            atoms.add(Atom("on", (name, s)))
    supported = {a.args[1] for a in atoms}
    atoms |= {Atom("clear", (e,)) for e in list(positions) + list(bodies) if e not in supported}
    return frozenset(atoms)
