"""Perception configuration: crop, segmentation numbers, the type table and the marked positions.

Why data, not code: iRoPro hard-coded its three templates and the house-building rules for
``stackable``/``thin``/``flat`` (reference B.3, B.5). Here they are a table a user can edit (YAML
via :meth:`PerceptionConfig.from_dict`); defaults reproduce iRoPro's numbers. Type templates are
compared consistently: the footprint sorted (short, long) on both sides, height kept as height;
a box farther than ``unknown_threshold`` from every template is ``unknown`` instead of forced.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Mapping

from .. import tabletop
from ..world import DEFAULT_TYPES, TypeHierarchy
from .cloud import PerceptionError
from .self_filter import SELF_FILTER_PADDING

#: m: the largest self-filter padding a config may set ("a few cm at most").
MAX_SELF_FILTER_PADDING = 0.05

UNKNOWN = "unknown"
POSITION = "position"


@dataclass(frozen=True)
class TypeSpec:
    """A perceivable object type: template box (x, y, z m) and its symbolic properties.

    ``stackable_on`` lists types (or ancestors, e.g. ``element``) this type may be stacked on.
    """

    dims: tuple[float, float, float]
    flat: bool = False
    thin: bool = False
    stackable_on: tuple[str, ...] = ()

    def key(self) -> tuple[float, float, float]:
        a, b = sorted(self.dims[:2])
        return (a, b, self.dims[2])


#: The tabletop's object types (reference B.3 dims, B.5 properties; flat = a flat top).
DEFAULT_TYPE_TABLE: dict[str, TypeSpec] = {
    t.perception_type: TypeSpec(t.dims, flat=t.flat_top, thin=t.thin, stackable_on=t.stackable_on)
    for t in tabletop.OBJECT_TYPES.values()
}
#: iRoPro's world_positions (reference B.2) as (name, x, y).
DEFAULT_POSITIONS: tuple[tuple[str, float, float], ...] = tuple((p.name, p.x, p.y) for p in tabletop.DEFAULT_POSITIONS)


@dataclass(frozen=True)
class PerceptionConfig:
    """All numbers of the pipeline (base frame, metres). The world's facts (types, positions, mark
    size, ``on`` radius) default to :mod:`iropro_baxter.core.tabletop`; a YAML config overrides them."""

    crop_min: tuple[float, float, float] = (0.0, -0.65, -0.5)  # iRoPro's crop box (reference B.1)
    crop_max: tuple[float, float, float] = (1.0, 0.60, 2.0)
    table_max_tilt_deg: float = 10.0
    table_max_dist: float = 0.01  # plane inlier distance
    table_min_points: int = 5000
    margin_above_table: float = 0.01  # points lower than this belong to the table
    max_object_height: float = 0.4
    cluster_cell: float = 0.004  # occupancy grid cell; gaps wider than ~1 cell separate objects
    min_cluster_points: int = 100
    fragment_points: int = 400  # clusters this small merge into a neighbour within fragment_gap
    fragment_gap: float = 0.012
    colour_window: float = 0.008  # height window compared below/above a candidate seam
    colour_threshold: float = 30.0  # degrees of hue between two objects that marks a seam
    min_layer: float = 0.015  # thinnest object that can be perceived in a stack
    seam_trim: float = 0.003  # ignore points this close to a seam when fitting a layer's footprint
    stack_tolerance: float = 0.008  # a layer k× a type's height ± this is split into k objects
    occluder_distance: float = 0.14  # clusters closer than this (XY) and nearer the camera may occlude
    unknown_threshold: float = 0.02  # m, distance to the nearest template beyond which → unknown
    on_distance: float = tabletop.ON_RADIUS  # on(obj, pos) XY radius (reference B.4 variance)
    position_dims: tuple[float, float, float] = tabletop.MARK_DIMS
    position_flat: bool = True
    positions: tuple[tuple[str, float, float], ...] = DEFAULT_POSITIONS
    type_table: Mapping[str, TypeSpec] = field(default_factory=lambda: dict(DEFAULT_TYPE_TABLE))
    type_parents: Mapping[str, str | None] = field(default_factory=lambda: {**DEFAULT_TYPES, UNKNOWN: "object"})
    same_object_distance: float = 0.02  # an object that moved less than this keeps its name
    max_points: int = 307_200  # a larger cloud is thinned to this many valid points (see bounds.py)
    self_filter_padding: float = SELF_FILTER_PADDING  # m round the arms' solids (see self_filter.py)
    seed: int = 0

    def __post_init__(self) -> None:
        if not (0.0 <= self.self_filter_padding <= MAX_SELF_FILTER_PADDING):
            raise PerceptionError(
                f"self_filter_padding must be between 0 and {MAX_SELF_FILTER_PADDING} m, got "
                f"{self.self_filter_padding}: more would remove the objects next to a gripper"
            )
        h = self.hierarchy
        for t in list(self.type_table) + [UNKNOWN, POSITION]:
            h.check(t, "perception type")
        for t, spec in self.type_table.items():
            for s in spec.stackable_on:
                h.check(s, f"type_table.{t}.stackable_on")

    @property
    def hierarchy(self) -> TypeHierarchy:
        return TypeHierarchy(dict(self.type_parents))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any] | None) -> PerceptionConfig:
        """Build from a YAML mapping; unknown keys are an error naming the key.

        ``type_table: {name: {dims: [x, y, z], flat:, thin:, stackable_on: [...]}}`` replaces
        the defaults; ``positions: [{name, x, y}, ...]``; ``types: {child: parent}`` adds types.
        """
        d = dict(d or {})
        known = {f.name for f in fields(cls)} | {"types"}
        bad = sorted(set(d) - known)
        if bad:
            raise PerceptionError(f"unknown perception parameter(s) {bad}; known: {sorted(known)}")
        cfg = cls()
        kw: dict[str, Any] = {}
        if "type_table" in d:
            kw["type_table"] = {
                str(k): TypeSpec(
                    tuple(float(x) for x in v["dims"]),  # type: ignore[arg-type]
                    bool(v.get("flat", False)),
                    bool(v.get("thin", False)),
                    tuple(v.get("stackable_on", ())),
                )
                for k, v in d.pop("type_table").items()
            }
        if "positions" in d:
            kw["positions"] = tuple((str(p["name"]), float(p["x"]), float(p["y"])) for p in d.pop("positions"))
        parents = dict(cfg.type_parents)
        parents.update({str(k): (None if v is None else str(v)) for k, v in (d.pop("types", None) or {}).items()})
        for t in kw.get("type_table", {}):
            parents.setdefault(t, "object")
        kw["type_parents"] = parents
        for k, v in d.items():
            cur = getattr(cfg, k)
            kw[k] = tuple(float(x) for x in v) if isinstance(cur, tuple) else type(cur)(v)
        return replace(cfg, **kw)


def classify(
    dims: tuple[float, float, float], table: Mapping[str, TypeSpec], threshold: float, occluded: bool = False
) -> tuple[str, float]:
    """Nearest template by Euclidean distance of (short, long, height); ``unknown`` beyond ``threshold``.

    ``occluded``: something in front may hide part of the footprint, so a footprint side shorter
    than the template's is not counted against it (occlusion only ever shrinks what is seen).
    """
    a0, b0 = sorted(dims[:2])
    best, best_d = UNKNOWN, math.inf
    for name, spec in table.items():
        k = spec.key()
        dist = math.sqrt((a0 - k[0]) ** 2 + (b0 - k[1]) ** 2 + (dims[2] - k[2]) ** 2)
        if dist < best_d:
            best, best_d = name, dist
    if best_d <= threshold or not occluded:
        return (best if best_d <= threshold else UNKNOWN), best_d
    for name, spec in table.items():  # only if nothing fits as seen: allow hidden parts, least growth first
        k = spec.key()
        a, b = max(a0, k[0]), max(b0, k[1])
        dist = math.sqrt((a - k[0]) ** 2 + (b - k[1]) ** 2 + (dims[2] - k[2]) ** 2)
        score = dist + 0.25 * ((k[0] - a0) + (k[1] - b0))
        if dist <= threshold and score < best_d:
            best, best_d = name, score
    return (best if best_d <= threshold else UNKNOWN), best_d
