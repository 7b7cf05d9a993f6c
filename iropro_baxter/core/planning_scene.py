"""The planning scene: what every arm motion is checked against, built from one detection.

Why a scene of its own (MoveIt's planning scene, issue 15): the task planner's ``on``/``clear``
atoms say nothing about where things are, so before this every motion was a fixed-height
heuristic. The scene holds the table, every perceived object as a box (its type's template box
turned to the measured footprint; an ``unknown`` object as the box that was measured, since it
still blocks motion), the marked positions (flat marks: drawn, never obstacles), the robot (its
grippers and the current joints of both arms) and the objects *attached* to a gripper while
carried (they move with it and are no longer obstacles).

A scene is an immutable value: :meth:`PlanningScene.attach`, :meth:`~PlanningScene.detach` and
:meth:`~PlanningScene.with_joints` return a new scene. That way the GUI thread can draw one
while the executor derives the next, and a collision checker can tell what changed by value.

Allowed contacts are not stored here: the object being grasped or placed on may be touched only
at the grasp or place itself, so each motion query names them (``allow={names}``).

Pure: numpy only (no pybullet, no ROS). All poses are in the robot ``base`` frame, quaternions
xyzw (see :mod:`iropro_baxter.core.geometry`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Iterable, Mapping, Protocol, Sequence

import numpy as np

from .baxter import ARM_LIMITS, ARM_SUFFIXES, NEUTRAL, SIDES, RobotConfig
from .errors import IroproInputError
from .geometry import Pose, Quat, Vec3, compose, inverse, normalize, quat_to_matrix
from .perception.model import POSITION, UNKNOWN
from .tabletop import MARK_DIMS, OBJECT_TYPES
from .tabletop import TABLE as DEFAULT_TABLE
from .world import Perceived

TABLE = "table"
#: Template box (x, y, z) per perceived type: the boxes perception types objects by.
DEFAULT_TYPE_DIMS: dict[str, tuple[float, float, float]] = {t.perception_type: t.dims for t in OBJECT_TYPES.values()}


class PlanningSceneError(IroproInputError, ValueError):
    """Invalid scene input; the message names the field and the fix."""


class TableLike(Protocol):
    """Anything describing the table (core/tabletop.py's ``Table``, a scene file's table)."""

    @property
    def top_z(self) -> float: ...

    @property
    def size(self) -> tuple[float, float]: ...

    @property
    def center_xy(self) -> tuple[float, float]: ...


@dataclass(frozen=True)
class Box:
    """An obstacle: a box of full size ``dims`` (its own x, y, z) centred at ``center``.

    ``support`` is what it stands on by the detection's ``on`` atoms (a position, another
    object, or None), kept for messages ("cube2 on posM").
    """

    name: str
    type: str
    center: Vec3
    orientation: Quat = (0.0, 0.0, 0.0, 1.0)
    dims: Vec3 = (0.0, 0.0, 0.0)
    support: str | None = None

    def corners(self) -> np.ndarray:
        """The 8 corners in base, (8, 3)."""
        half = np.asarray(self.dims, dtype=float) / 2.0
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
        return (signs * half) @ quat_to_matrix(self.orientation).T + np.asarray(self.center, dtype=float)

    @property
    def top_z(self) -> float:
        return float(self.corners()[:, 2].max())


@dataclass(frozen=True)
class Mark:
    """A marked table position: drawn and named in messages, never an obstacle."""

    name: str
    center: Vec3
    dims: Vec3 = MARK_DIMS


@dataclass(frozen=True)
class Attached:
    """An object carried by ``arm``: its box and its pose in the arm's endpoint frame
    (``<arm>_gripper``), so that it moves with the gripper: T_base_obj = T_base_ee · T_ee_obj."""

    box: Box
    arm: str
    T_ee_obj: Pose


def _vec(v: Sequence[float], n: int, what: str) -> tuple[float, ...]:
    out = tuple(float(x) for x in v)
    if len(out) != n or not all(math.isfinite(x) for x in out):
        raise PlanningSceneError(f"{what}: expected {n} finite numbers, got {tuple(v)!r}")
    return out


def _check_arm(arm: str, what: str = "arm") -> str:
    if arm not in SIDES:
        raise PlanningSceneError(f"{what}: {arm!r} is not an arm; use 'left' or 'right'")
    return arm


def check_joints(q: Sequence[float], what: str = "joints") -> tuple[float, ...]:
    """Seven finite arm angles (s0..w2) within Baxter's limits (1 mrad of slack), as a tuple."""
    out = _vec(q, 7, what)
    for name, v in zip(ARM_SUFFIXES, out):
        lo, hi = ARM_LIMITS[name][:2]
        if not lo - 1e-3 <= v <= hi + 1e-3:
            raise PlanningSceneError(
                f"{what}: joint {name} = {v:.4f} rad is outside its limits "
                f"[{lo:.3f}, {hi:.3f}]; give angles within Baxter's joint limits"
            )
    return out


def table_box(table: TableLike | None = None) -> Box:
    """The table as a box from its top down to the floor (the arm cannot pass under it either)."""
    t: TableLike = DEFAULT_TABLE if table is None else table
    top, size, cxy = float(t.top_z), tuple(t.size), tuple(t.center_xy)
    floor = float(getattr(t, "floor_z", DEFAULT_TABLE.floor_z))
    if top <= floor or min(size) <= 0:
        raise PlanningSceneError(f"table: top_z {top} must be above floor_z {floor} and size {size} positive")
    return Box(
        TABLE,
        TABLE,
        (float(cxy[0]), float(cxy[1]), (top + floor) / 2.0),
        (0.0, 0.0, 0.0, 1.0),
        (float(size[0]), float(size[1]), top - floor),
    )


def typed_dims(measured: Sequence[float], template: Sequence[float]) -> Vec3:
    """The template box turned to the measured footprint: its short side along the measured
    short side (perception compares footprints sorted, so the template's own x/y order is not
    the object's)."""
    short, long_ = sorted(float(d) for d in template[:2])
    if measured[0] <= measured[1]:
        return (short, long_, float(template[2]))
    return (long_, short, float(template[2]))


@dataclass(frozen=True)
class PlanningScene:
    """Obstacles, marks, robot and attached objects at one moment (see the module docstring)."""

    table: Box = field(default_factory=table_box)
    objects: Mapping[str, Box] = field(default_factory=dict)
    positions: Mapping[str, Mark] = field(default_factory=dict)
    robot: RobotConfig = RobotConfig()
    joints: Mapping[str, tuple[float, ...]] = field(default_factory=lambda: {s: tuple(NEUTRAL) for s in SIDES})
    attached: Mapping[str, Attached] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for side in SIDES:
            if side not in self.joints:
                raise PlanningSceneError(f"joints: no angles for the {side} arm; give joints[{side!r}] (7 angles)")
        clash = set(self.objects) & set(self.attached)
        if clash:
            raise PlanningSceneError(f"objects: {sorted(clash)} are both obstacles and attached; detach them first")
        for n, b in self.objects.items():
            if n != b.name or min(b.dims) <= 0:
                raise PlanningSceneError(f"objects[{n!r}]: needs the same name and dims > 0 (got {b.name!r}, {b.dims})")

    # ----------------------------------------------------------------- queries
    def obstacles(self) -> list[Box]:
        """What blocks motion: the table, then every object not attached (name order)."""
        return [self.table] + [self.objects[n] for n in sorted(self.objects)]

    def names(self) -> set[str]:
        """Every name a query may mention in ``allow``: obstacles, positions, attached objects."""
        return {TABLE} | set(self.objects) | set(self.positions) | set(self.attached)

    def held_by(self, arm: str) -> list[Attached]:
        """Objects attached to ``arm`` (a pile carried whole is several)."""
        return [self.attached[n] for n in sorted(self.attached) if self.attached[n].arm == arm]

    def resolve_allow(self, allow: Iterable[str]) -> frozenset[str]:
        """Obstacle names contact with which a query allows. A position stands for the table
        under it (placing on posA touches the table there). Unknown names are an error: a typo
        would otherwise silently allow nothing."""
        out: set[str] = set()
        for n in allow:
            if n in self.positions or n == TABLE:
                out.add(TABLE)
            elif n in self.objects or n in self.attached:
                out.add(n)
            else:
                raise PlanningSceneError(f"allow: {n!r} is not in the planning scene; known: {sorted(self.names())}")
        return frozenset(out)

    def describe(self, name: str) -> str:
        """Where an obstacle is, in words for messages: 'cube2 on posM', 'cube3 on cube2 on posM',
        'the table', 'cube1 (held in the left gripper)'."""
        if name == TABLE:
            return "the table"
        if name in self.attached:
            return f"{name} (held in the {self.attached[name].arm} gripper)"
        if name in self.positions:
            return name
        if name not in self.objects:
            return name
        words, seen, cur = [name], {name}, self.objects[name]
        while cur.support is not None and cur.support not in seen and len(words) < 8:
            words.append(cur.support)
            seen.add(cur.support)
            if cur.support not in self.objects:
                break
            cur = self.objects[cur.support]
        if len(words) == 1:
            x, y = cur.center[:2]
            return f"{name} at ({x:.2f}, {y:.2f})"
        return " on ".join(words)

    # ----------------------------------------------------------------- updates (new scenes)
    def with_joints(self, arm: str, q: Sequence[float]) -> PlanningScene:
        """The same scene with ``arm`` at joints ``q`` (the robot's current pose)."""
        joints = dict(self.joints)
        joints[_check_arm(arm)] = check_joints(q, f"joints[{arm!r}]")
        return replace(self, joints=joints)

    def attach(self, name: str, arm: str, T_ee_obj: Pose) -> PlanningScene:
        """``name`` is now carried by ``arm`` at ``T_ee_obj`` (object pose in the endpoint frame);
        it stops being an obstacle and moves with the gripper. See :func:`grasp_transform`."""
        _check_arm(arm)
        if name not in self.objects:
            raise PlanningSceneError(f"attach: {name!r} is not an object of the scene; known: {sorted(self.objects)}")
        p = _vec(T_ee_obj[0], 3, "attach: T_ee_obj position")
        q = normalize(_vec(T_ee_obj[1], 4, "attach: T_ee_obj orientation"))
        objects = dict(self.objects)
        box = objects.pop(name)
        # whatever stood on it loses its support in words only; it stays an obstacle where it is
        attached = dict(self.attached)
        attached[name] = Attached(box, arm, ((p[0], p[1], p[2]), q))
        return replace(self, objects=objects, attached=attached)

    def detach(self, name: str, pose: Pose, support: str | None = None) -> PlanningScene:
        """``name`` was released at ``pose`` (its box centre in base, e.g. the endpoint pose
        composed with T_ee_obj): it is an obstacle again, standing on ``support``."""
        if name not in self.attached:
            raise PlanningSceneError(f"detach: {name!r} is not attached; attached: {sorted(self.attached) or 'none'}")
        if support is not None and support not in self.objects and support not in self.positions:
            raise PlanningSceneError(f"detach: support {support!r} is not an object or position of the scene")
        p = _vec(pose[0], 3, "detach: pose position")
        q = normalize(_vec(pose[1], 4, "detach: pose orientation"))
        attached = dict(self.attached)
        box = attached.pop(name).box
        objects = dict(self.objects)
        objects[name] = replace(box, center=(p[0], p[1], p[2]), orientation=q, support=support)
        return replace(self, objects=objects, attached=attached)

    def attached_pose(self, name: str, ee_pose: Pose) -> Pose:
        """Where the attached ``name`` is when its arm's endpoint is at ``ee_pose``."""
        return compose(ee_pose, self.attached[name].T_ee_obj)


def grasp_transform(ee_pose: Pose, obj_pose: Pose) -> Pose:
    """T_ee_obj from the endpoint and object poses in base at the grasp (for :meth:`attach`)."""
    return compose(inverse(ee_pose), obj_pose)


def from_perceived(
    perceived: Perceived,
    robot: RobotConfig | None = None,
    joints: Mapping[str, Sequence[float]] | None = None,
    table: TableLike | None = None,
    type_dims: Mapping[str, Sequence[float]] | None = None,
) -> PlanningScene:
    """Build the scene of one detection.

    Args:
        perceived: landmarks (position = box centre, orientation xyzw, measured dims, type) and
            the state whose ``on`` atoms give each object's support.
        robot: grippers per arm.
        joints: current 7 angles per arm (default: both at the SDK's neutral pose).
        table: the table (default: :data:`iropro_baxter.core.tabletop.TABLE`).
        type_dims: template box per type (default: perception's BASE/CUBE/ROOF table). A type
            not listed (``unknown``, a user type without a template) keeps its measured box.
    """
    dims_of = {k: _vec(v, 3, f"type_dims[{k!r}]") for k, v in (type_dims or DEFAULT_TYPE_DIMS).items()}
    support = {a.args[0]: a.args[1] for a in perceived.state.atoms if a.predicate == "on" and len(a.args) == 2}
    objects: dict[str, Box] = {}
    marks: dict[str, Mark] = {}
    for name, lm in perceived.landmarks.items():
        where = f"landmarks[{name!r}]"
        c = _vec(lm.position, 3, f"{where}.position")
        if lm.type == POSITION:
            d = _vec(lm.dims, 3, f"{where}.dims") if any(lm.dims) else MARK_DIMS
            marks[name] = Mark(name, (c[0], c[1], c[2]), (d[0], d[1], d[2]))
            continue
        q = normalize(_vec(lm.orientation, 4, f"{where}.orientation"))
        measured = _vec(lm.dims, 3, f"{where}.dims")
        if lm.type in dims_of and lm.type != UNKNOWN:
            d = typed_dims(measured, dims_of[lm.type])
        elif min(measured) > 0:
            d = (measured[0], measured[1], measured[2])
        else:
            raise PlanningSceneError(
                f"{where}.dims: a {lm.type!r} object without a template needs its measured "
                f"box (all dims > 0), got {lm.dims}; it must block motion"
            )
        objects[name] = Box(name, lm.type, (c[0], c[1], c[2]), q, d, support.get(name))
    js = {s: check_joints(joints[s] if joints and s in joints else NEUTRAL, f"joints[{s!r}]") for s in SIDES}
    return PlanningScene(table_box(table), objects, marks, robot or RobotConfig(), js, {})
