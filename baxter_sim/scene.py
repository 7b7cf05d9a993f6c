"""Scene description for the pybullet Baxter emulator: YAML schema -> frozen dataclasses.

Why a separate, validated schema: scenes are written by hand (and by benchmark/test authors), so a
typo must fail loudly with the field path and the fix instead of silently spawning a wrong world.

All coordinates are in the robot ``base`` frame (the simulator puts ``base`` at the world origin).
Every default (table, marked positions, object types BASE/CUBE/ROOF) comes from
:mod:`iropro_baxter.core.tabletop`, the one place for them; a scene file overrides only what it
states (``table:``, ``positions:``, ``object_types:``).

Example::

    table: {size: [0.6, 1.2]}          # the rest of the table as the default
    objects:
      - {name: obj1, type: BASE, at: posA}
      - {name: obj2, type: CUBE, xy: [0.70, 0.10], yaw: 0.3, color: [0.1, 0.4, 0.9, 1]}
      - {name: obj3, type: ROOF, on: obj1}
    seed: 0
    gravity: -9.81
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping

from iropro_baxter.core import tabletop
from iropro_baxter.core.names import NameError_, check_name
from iropro_baxter.core.safe_yaml import InputFileError, load_yaml, read_text
from iropro_baxter.core.tabletop import ObjectType, Position, Table

Vec = tuple[float, ...]


class SceneError(ValueError):
    """A scene file is invalid; the message names the field path and how to fix it."""


@dataclass(frozen=True)
class SceneObject:
    name: str
    type: str
    at: str | None = None  # a position name
    xy: tuple[float, float] | None = None
    on: str | None = None  # another object's name (stack)
    yaw: float = 0.0
    color: tuple[float, float, float, float] | None = None


@dataclass(frozen=True)
class Scene:
    table: Table = Table()
    positions: tuple[Position, ...] = ()
    object_types: Mapping[str, ObjectType] = field(default_factory=dict)
    objects: tuple[SceneObject, ...] = ()
    seed: int = 0
    gravity: float = -9.81
    jitter: float = 0.0  # seeded uniform xy noise (m) added to every object placed with at/xy

    def position(self, name: str) -> Position:
        return next(p for p in self.positions if p.name == name)


DEFAULT_POSITIONS: tuple[Position, ...] = tabletop.DEFAULT_POSITIONS
DEFAULT_TYPES: dict[str, ObjectType] = dict(tabletop.OBJECT_TYPES)
_SHAPES = ("box", "roof")
#: Bounds of what a scene may state: a value past them is a typo (or an attack), not a world
#: pybullet can simulate (a 1e308 m table). Lengths and coordinates in m, masses in kg.
MAX_COORD_M = 10.0
MAX_DIM_M = 2.0
MAX_MASS_KG = 100.0
MAX_GRAVITY = 100.0
MAX_JITTER_M = 0.5
MAX_SEED = 2**31 - 1
MAX_SCENE_BYTES = 256 * 1024


def _show(v: Any, limit: int = 60) -> str:
    """``repr`` of a value from the file, cut short (a message stays one line)."""
    text = repr(v) if not isinstance(v, int) or abs(v) < 10**30 else f"a {len(str(v))}-digit number"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _num(v: Any, path: str, limit: float = MAX_COORD_M) -> float:
    """A finite number with ``|v| <= limit`` (an int past float range is not one: OverflowError)."""
    x = None
    if not isinstance(v, bool) and isinstance(v, (int, float)):
        try:
            x = float(v)
        except OverflowError:
            raise SceneError(f"{path}: must be a finite number, got {_show(v)}") from None
    if x is None:
        raise SceneError(f"{path}: expected a number, got {_show(v)}")
    if x != x or abs(x) == float("inf"):
        raise SceneError(f"{path}: must be a finite number, got {_show(v)}")
    if abs(x) > limit:
        raise SceneError(f"{path}: {x:g} is out of range; use a value from {-limit:g} to {limit:g}")
    return x


def _vec(v: Any, n: int, path: str, positive: bool = False, limit: float = MAX_COORD_M) -> Vec:
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise SceneError(f"{path}: expected a list of {n} numbers, got {_show(v)}")
    out = tuple(_num(x, f"{path}[{i}]", limit) for i, x in enumerate(v))
    if positive and any(x <= 0 for x in out):
        raise SceneError(f"{path}: all values must be > 0, got {list(out)}")
    return out


def _map(v: Any, path: str, allowed: set[str]) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise SceneError(f"{path}: expected a mapping, got {type(v).__name__}")
    unknown = sorted(_show(k, 30) if not isinstance(k, str) else k for k in set(v) - allowed)
    if unknown:
        raise SceneError(f"{path}: unknown key {unknown[0]!r}; allowed keys are {', '.join(sorted(allowed))}")
    return v


def _name(v: Any, path: str) -> str:
    """Object, position and type names reach PDDL and the GUI: they must be names."""
    try:
        return check_name(v, path)
    except NameError_ as e:
        raise SceneError(str(e)) from None


def _color(v: Any, path: str) -> tuple[float, float, float, float]:
    c = _vec(v, 4, path) if isinstance(v, (list, tuple)) and len(v) == 4 else _vec(v, 3, path) + (1.0,)
    if any(not 0.0 <= x <= 1.0 for x in c):
        raise SceneError(f"{path}: colour components must be in [0, 1], got {list(c)}")
    return c  # type: ignore[return-value]


def _table(d: Any) -> Table:
    d = _map(d, "table", {"size", "center_xy", "top_z", "floor_z"})
    t = Table()
    size = _vec(d.get("size", t.size), 2, "table.size", positive=True)
    top = _num(d.get("top_z", t.top_z), "table.top_z")
    floor = _num(d.get("floor_z", t.floor_z), "table.floor_z")
    if top <= floor:
        raise SceneError(f"table.top_z: {top} must be above table.floor_z ({floor}); raise top_z")
    return Table((size[0], size[1]), _vec(d.get("center_xy", t.center_xy), 2, "table.center_xy"), top, floor)  # type: ignore[arg-type]


def _types(d: Any) -> dict[str, ObjectType]:
    types = dict(DEFAULT_TYPES)
    for name, spec in _map(d, "object_types", set(d) if isinstance(d, dict) else set()).items():
        path = f"object_types.{_name(name, f'object_types key {_show(name)}')}"
        spec = _map(spec, path, {"dims", "shape", "mass", "color"})
        base = types.get(name, ObjectType(name, (0.05, 0.05, 0.05)))
        shape = spec.get("shape", base.shape)
        if not isinstance(shape, str) or shape not in _SHAPES:
            raise SceneError(f"{path}.shape: {_show(shape)} is not a known shape; use one of {', '.join(_SHAPES)}")
        mass = _num(spec.get("mass", base.mass), f"{path}.mass", MAX_MASS_KG)
        if mass <= 0:
            raise SceneError(f"{path}.mass: must be > 0 kg, got {mass}")
        dims = _vec(spec.get("dims", base.dims), 3, f"{path}.dims", positive=True, limit=MAX_DIM_M)
        col = _color(spec["color"], f"{path}.color") if "color" in spec else base.color
        types[name] = replace(base, dims=dims, shape=shape, mass=mass, color=col)  # type: ignore[arg-type]
    return types


def _positions(d: Any) -> tuple[Position, ...]:
    if not isinstance(d, list):
        raise SceneError(f"positions: expected a list of {{name, x, y}}, got {type(d).__name__}")
    out: list[Position] = []
    for i, p in enumerate(d):
        p = _map(p, f"positions[{i}]", {"name", "x", "y"})
        for k in ("name", "x", "y"):
            if k not in p:
                raise SceneError(f"positions[{i}].{k}: missing; every position needs name, x and y")
        name = _name(p["name"], f"positions[{i}].name")
        if any(q.name == name for q in out):
            raise SceneError(f"positions[{i}].name: duplicate {name!r}; position names must be unique")
        out.append(Position(name, _num(p["x"], f"positions[{i}].x"), _num(p["y"], f"positions[{i}].y")))
    return tuple(out)


def _objects(d: Any, types: Mapping[str, ObjectType], positions: tuple[Position, ...]) -> tuple[SceneObject, ...]:
    if not isinstance(d, list):
        raise SceneError(f"objects: expected a list of objects, got {type(d).__name__}")
    out: list[SceneObject] = []
    pos_names = [p.name for p in positions]
    for i, o in enumerate(d):
        path = f"objects[{i}]"
        if isinstance(o, dict) and True in o:  # YAML 1.1 reads a bare `on:` key as the boolean True
            o = {("on" if k is True else k): v for k, v in o.items()}
        o = _map(o, path, {"name", "type", "at", "xy", "on", "yaw", "color"})
        if "name" not in o:
            raise SceneError(f"{path}.name: missing; give every object a unique name (e.g. obj{i + 1})")
        name = _name(o["name"], f"{path}.name")
        if any(q.name == name for q in out):
            raise SceneError(f"{path}.name: duplicate {name!r}; object names must be unique")
        typ = o.get("type")
        if not isinstance(typ, str) or typ not in types:
            raise SceneError(f"{path}.type: {_show(typ)} is not a known type; use one of {', '.join(sorted(types))}")
        placements = [k for k in ("at", "xy", "on") if k in o]
        if len(placements) != 1:
            raise SceneError(f"{path}: give exactly one of at/xy/on (got {placements or 'none'})")
        at, xy, on = o.get("at"), None, o.get("on")
        if at is not None and (not isinstance(at, str) or at not in pos_names):
            raise SceneError(
                f"{path}.at: {_show(at)} is not a position; use one of {', '.join(pos_names)} or xy: [x, y]"
            )
        if "xy" in o:
            xy = _vec(o["xy"], 2, f"{path}.xy")
        if on is not None and (not isinstance(on, str) or on not in [q.name for q in out]):
            raise SceneError(
                f"{path}.on: {_show(on)} is not an object listed before this one; list the supporting object first"
            )
        col = _color(o["color"], f"{path}.color") if "color" in o else None
        out.append(SceneObject(name, typ, at, xy, on, _num(o.get("yaw", 0.0), f"{path}.yaw"), col))  # type: ignore[arg-type]
    return tuple(out)


def parse_scene(d: Mapping[str, Any] | None) -> Scene:
    """Validate a scene mapping (as loaded from YAML) and return a frozen :class:`Scene`.

    Raises :class:`SceneError` naming the offending field (``objects[2].type``) and the fix.
    """
    d = _map(
        dict(d) if isinstance(d, Mapping) else {} if d is None else d,
        "scene",
        {"table", "positions", "object_types", "objects", "seed", "gravity", "jitter"},
    )
    seed = d.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        raise SceneError(f"seed: expected a non-negative integer up to {MAX_SEED}, got {_show(seed)}")
    jitter = _num(d.get("jitter", 0.0), "jitter", MAX_JITTER_M)
    if jitter < 0:
        raise SceneError(f"jitter: must be >= 0 m, got {jitter}")
    types = _types(d.get("object_types", {}))
    positions = _positions(d["positions"]) if "positions" in d else DEFAULT_POSITIONS
    return Scene(
        _table(d.get("table", {})),
        positions,
        types,
        _objects(d.get("objects", []), types, positions),
        seed,
        _num(d.get("gravity", -9.81), "gravity", MAX_GRAVITY),
        jitter,
    )


def load_scene(path: str | Path) -> Scene:
    """Load and validate a scene YAML file (errors are prefixed with the file name).

    Read like a scenario (:mod:`iropro_baxter.core.safe_yaml`): a regular UTF-8 file of at most
    :data:`MAX_SCENE_BYTES`, YAML without aliases and with bounded nesting; one-line errors.
    """
    path = Path(path)
    try:
        data = load_yaml(read_text(path, MAX_SCENE_BYTES, "scene file"))
    except InputFileError as exc:
        text = str(exc)
        raise SceneError(text if text.startswith(f"{path}:") else f"{path}: {text}") from None
    try:
        return parse_scene(data)
    except SceneError as exc:
        raise SceneError(f"{path}: {exc}") from exc


def scene_path(name: str) -> Path:
    """Path of a bundled scene (``default``, ``six_objects``)."""
    return Path(__file__).parent / "scenes" / f"{name}.yaml"
