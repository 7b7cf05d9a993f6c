"""Goals by arranging the scene: snap a dragged object proxy onto a position or onto another
object, and read the goal facts off the arrangement with the tabletop's ``on`` rules.

Why: iRoPro's goal form (element · predicate · element) makes a first-time user translate a
picture in their head into facts; dragging the objects to where they should end up and reading
back "base1 is on posB" is the picture itself (issue 16 item 3). The facts are judged by the
same rules as the ground truth and the perception test scenes
(:func:`iropro_baxter.core.tabletop.on_clear_atoms`), so an arrangement means what a detection
of that arrangement would mean.

Pure: numpy only; objects are :class:`~iropro_baxter.core.scene_model.SceneObject` values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable, Mapping, Optional, Sequence

from .errors import IroproInputError
from .scene_model import SceneObject
from .tabletop import ON_RADIUS, Body, on_clear_atoms, support
from .world import Atom

#: Whether the first object may be put on the second (the domain's ``stackable`` facts).
Stackable = Callable[[str, str], bool]


class ArrangeError(IroproInputError, ValueError):
    """Invalid arrangement input; the message names the field and the fix."""


@dataclass(frozen=True)
class Drop:
    """The outcome of dropping ``name``: what it now stands on (None: the bare table, or put back)
    and the sentence the GUI shows."""

    name: str
    support: Optional[str]
    message: str
    put_back: bool = False


def _bodies(objects: Mapping[str, SceneObject]) -> dict[str, Body]:
    return {n: Body(o.center, o.dims[2]) for n, o in objects.items() if o.shape != "mark"}


def _marks(objects: Mapping[str, SceneObject]) -> dict[str, tuple[float, float]]:
    return {n: (o.center[0], o.center[1]) for n, o in objects.items() if o.shape == "mark"}


def supports_of(objects: Mapping[str, SceneObject], table_z: float) -> dict[str, Optional[str]]:
    """What each object rests on by the tabletop rules (None: the table away from every mark, or
    in the air)."""
    bodies, marks = _bodies(objects), _marks(objects)
    return {n: support(n, bodies, marks, table_z) for n in sorted(bodies)}


def riders(objects: Mapping[str, SceneObject], name: str, table_z: float) -> list[str]:
    """Everything resting on ``name``, directly or on top of that (it moves with it)."""
    sup = supports_of(objects, table_z)
    out: list[str] = []
    frontier = [name]
    while frontier:
        cur = frontier.pop()
        for n, s in sorted(sup.items()):
            if s == cur and n not in out and n != name:
                out.append(n)
                frontier.append(n)
    return out


def _stack_top(objects: Mapping[str, SceneObject], base: str, skip: set[str], table_z: float) -> str:
    """The topmost object of the stack standing on ``base`` (``base`` itself if nothing is on it)."""
    sup = supports_of(objects, table_z)
    cur = base
    for _ in range(len(objects) + 1):
        above = sorted(n for n, s in sup.items() if s == cur and n not in skip)
        if not above:
            return cur
        cur = above[0]
    raise ArrangeError(f"objects: the stack on {base!r} has a cycle; reset the arrangement")


def drop(
    objects: Mapping[str, SceneObject],
    name: str,
    xy: Sequence[float],
    table_z: float,
    *,
    stackable: Optional[Stackable] = None,
    radius: float = ON_RADIUS,
) -> tuple[dict[str, SceneObject], Drop]:
    """Drop ``name`` (and what rests on it) with its centre at ``xy`` on the table plane.

    It snaps onto the nearest position or object top within ``radius`` (XY; a position with a
    stack on it means the top of that stack); with none in reach it lands on the bare table. A
    support ``stackable`` refuses puts it back where it was. Returns the new arrangement and
    what happened.
    """
    if name not in objects or objects[name].shape == "mark":
        raise ArrangeError(
            f"name: {name!r} is not an object of the arrangement; drag one of {sorted(_bodies(objects))}"
        )
    if len(xy) < 2 or not all(math.isfinite(float(c)) for c in xy[:2]):
        raise ArrangeError(f"xy: expected a finite (x, y), got {tuple(xy)!r}")
    x, y = float(xy[0]), float(xy[1])
    me = objects[name]
    carried = [name] + riders(objects, name, table_z)
    skip = set(carried)
    targets: list[tuple[float, str]] = []
    for n, o in objects.items():
        if n in skip:
            continue
        d = math.hypot(o.center[0] - x, o.center[1] - y)
        if d <= radius:
            targets.append((d, n))
    target: Optional[str] = None
    if targets:
        nearest = min(targets)[1]
        target = _stack_top(objects, nearest, skip, table_z)
    if target is not None and stackable is not None and not stackable(name, target):
        t = objects[target]
        return dict(objects), Drop(
            name,
            None,
            f"{name} ({me.type.upper()}) cannot be stacked on {target}"
            f"{'' if t.shape == 'mark' else f' ({t.type.upper()})'}: put back",
            True,
        )
    if target is None:
        cx, cy, bottom = x, y, table_z
        words = f"{name} is on the table, on no position: the goal says nothing about it"
    else:
        t = objects[target]
        cx, cy = t.center[0], t.center[1]
        bottom = table_z if t.shape == "mark" else t.center[2] + t.dims[2] / 2
        words = f"{name} is on {target}"
    dz = bottom + me.dims[2] / 2 - me.center[2]
    dx, dy = cx - me.center[0], cy - me.center[1]
    out = dict(objects)
    out[name] = replace(me, center=(cx, cy, bottom + me.dims[2] / 2), held_by=None)
    for n in carried[1:]:  # what rests on it keeps its offset
        o = objects[n]
        out[n] = replace(o, center=(o.center[0] + dx, o.center[1] + dy, o.center[2] + dz), held_by=None)
    return out, Drop(name, target, words)


def goal_atoms(start: Mapping[str, SceneObject], now: Mapping[str, SceneObject], table_z: float) -> list[Atom]:
    """The goal an arrangement says: the ``on`` facts of ``now`` that ``start`` does not have
    (what the user changed), by the tabletop rules, sorted. An object left where it was adds
    nothing, so the goal does not pin down what the user did not touch."""
    before = on_clear_atoms(_bodies(start), _marks(start), table_z)
    after = on_clear_atoms(_bodies(now), _marks(now), table_z)
    return sorted(a for a in after - before if a.predicate == "on")
