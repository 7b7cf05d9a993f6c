"""Helpers of the reach tests: a move action taught on one arm, scenes on iRoPro's positions.

Imported by name (``from reachkit import ...``), like the other test kits.
"""

from __future__ import annotations

from typing import Mapping, Sequence

from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program
from iropro_baxter.core.actions.schema import ActionSchema, Parameter
from iropro_baxter.core.domain import Domain, Problem
from iropro_baxter.core.geometry import top_down
from iropro_baxter.core.tabletop import OBJECT_TYPES
from iropro_baxter.core.world import Atom, Literal, Perceived
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS, TABLE_Z, perceived_from_truth

DIMS = {t.perception_type: t.dims for t in OBJECT_TYPES.values()}


def v(*a: str) -> Atom:
    return Atom(a[0], tuple("?" + x for x in a[1:]))


def move_schema(name: str, obj_type: str, to_type: str = "position") -> ActionSchema:
    """``name(obj, from, to)``: what inference makes of a pick-and-place between two positions."""
    return ActionSchema(
        name,
        (Parameter("obj", obj_type), Parameter("from", "position"), Parameter("to", to_type)),
        frozenset({Literal(v("on", "obj", "from")), Literal(v("clear", "obj")), Literal(v("clear", "to"))}),
        frozenset({v("on", "obj", "to"), v("clear", "from")}),
        frozenset({v("on", "obj", "from"), v("clear", "to")}),
    )


def move_program(arm: str, pick_z: float, place_z: float, yaw: float = 0.0) -> Program:
    """Open, grasp ``pick_z`` from the object's top, close, release ``place_z`` above ``to`` (as
    stored: without the held object's height, which execution adds back), open."""
    q = top_down(yaw)
    return Program(
        arm,
        (
            GripperStep(False),
            PoseKeyframe("obj", ((0.0, 0.0, pick_z), q)),
            GripperStep(True),
            PoseKeyframe("to", ((0.0, 0.0, place_z), q)),
            GripperStep(False),
        ),
    )


def scene(objects: Mapping[str, tuple[str, str]]) -> Perceived:
    """Objects (name → (type, position name)) on iRoPro's default positions, perceived exactly."""
    truth = {"objects": {}}
    for n, (t, at) in objects.items():
        x, y = DEFAULT_POSITIONS[at]
        d = DIMS[t]
        truth["objects"][n] = {
            "type": t.upper(),
            "position": [x, y, TABLE_Z + d[2] / 2],
            "orientation": [0.0, 0.0, 0.0, 1.0],
            "dims": list(d),
        }
    return perceived_from_truth(truth)


def problem(p: Perceived, goals: Sequence[str], name: str = "task") -> Problem:
    from iropro_baxter.core.world import parse_literal

    return Problem(name, p.state, frozenset(parse_literal(g) for g in goals))


def domain(*actions: ActionSchema) -> Domain:
    return Domain("reach", actions=actions)


def bound(steps: Sequence[object]) -> set[str]:
    """Every argument of a plan's steps."""
    return {a for s in steps for a in s.args}  # type: ignore[attr-defined]
