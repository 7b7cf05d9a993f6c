"""The scenario file format: parse and validate a YAML scenario into frozen dataclasses.

A scenario is what a user would do in the GUI, written down so that it can be replayed without
one: the world to start from, the operations in order (demonstrate an action, edit its
conditions, change a parameter type, copy an action, create a problem, solve, execute) and what
must hold at the end. Every mistake is reported with the path of the field and how to fix it,
e.g. ``operations[2].demonstrate.arm: 'middle' is not an arm; use left or right``.

The file is read by :mod:`iropro_baxter.core.safe_yaml` (regular files only, size-capped, UTF-8;
no YAML aliases, bounded nesting) and every value is checked for its type: booleans must be
``true``/``false`` (the text ``"no"`` is not false), names must be names, numbers finite and in
range. Each refusal is one line: ``FILE: FIELD: what is wrong; what to write instead``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from iropro_baxter.core.baxter import SIDES
from iropro_baxter.core.errors import IroproInputError
from iropro_baxter.core.names import NameError_, check_name
from iropro_baxter.core.planning.diagnosis import FindingCode
from iropro_baxter.core.safe_yaml import InputFileError, load_yaml, read_text
from iropro_baxter.core.world import DEFAULT_PREDICATES, DEFAULT_TYPES, WorldError
from iropro_baxter.core.world import parse_literal as read_literal

MAX_FILE_BYTES = 256 * 1024
#: Largest seed: seeds reach ROS parameters (XML-RPC integers are 32-bit signed).
MAX_SEED = 2**31 - 1
#: Largest pose offset from its landmark along each axis (m): Baxter reaches about 1.2 m.
MAX_OFFSET_M = 2.0
MAX_YAW = 6.2832  # rad (2 pi)


class ScenarioError(IroproInputError, ValueError):
    """A scenario file is invalid; the message names the field and the fix."""


@dataclass(frozen=True)
class LiteralSpec:
    predicate: str
    args: tuple[str, ...]
    positive: bool = True

    def __str__(self) -> str:
        core = " ".join((self.predicate,) + self.args)
        return core if self.positive else f"not {core}"


@dataclass(frozen=True)
class PoseStep:
    relative_to: str  # a landmark name (object or position) or "base"
    offset: tuple[float, float, float]  # gripper endpoint relative to the landmark's top centre (m)
    yaw: float = 0.0  # rotation of the top-down gripper about the vertical (rad)
    pitch: float = 0.0  # tool axis tilted from pointing down towards +x (π/2: side grasp)


@dataclass(frozen=True)
class GripperStep:
    close: bool


@dataclass(frozen=True)
class Demonstrate:
    name: str
    arm: str
    steps: tuple[PoseStep | GripperStep, ...]


@dataclass(frozen=True)
class EditConditions:
    action: str
    add_preconditions: tuple[LiteralSpec, ...] = ()
    remove_preconditions: tuple[LiteralSpec, ...] = ()
    add_effects: tuple[LiteralSpec, ...] = ()
    remove_effects: tuple[LiteralSpec, ...] = ()


@dataclass(frozen=True)
class ChangeType:
    action: str
    parameter: str
    type: str


@dataclass(frozen=True)
class CopyAction:
    action: str
    new_name: str


@dataclass(frozen=True)
class SolveProblem:
    name: str
    goals: tuple[LiteralSpec, ...]
    planner: str = "auto"
    execute: str = "autonomous"  # autonomous | none
    expect_plan: bool = True
    expect_length: int | None = None  # exact plan length, when given
    max_length: int | None = None
    #: finding codes (``FindingCode`` words) the diagnosis of a plan not found must all contain
    expect_diagnosis: tuple[str, ...] = ()


Operation = Demonstrate | EditConditions | ChangeType | CopyAction | SolveProblem


@dataclass(frozen=True)
class Expectations:
    goal_perceived: bool = True  # the final perceived world contains every executed goal
    goal_ground_truth: bool = True  # and the simulator's ground truth agrees
    demonstrations: int | None = None
    edits: int | None = None
    nothing_disturbed: bool = True  # no object a step did not move moved, tilted or fell (scenario/disturbed.py)


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    scene: Mapping[str, Any]  # a baxter_sim scene (see baxter_sim/scene.py), validated there
    operations: tuple[Operation, ...]
    expect: Expectations = field(default_factory=Expectations)
    noise: bool = True  # Kinect-like depth noise, seeded by the run's seed
    seed: int = 0

    @property
    def demonstrations(self) -> int:
        return sum(isinstance(o, Demonstrate) for o in self.operations)

    @property
    def edits(self) -> int:
        return sum(isinstance(o, (EditConditions, ChangeType, CopyAction)) for o in self.operations)


def _show(value: Any, limit: int = 60) -> str:
    """``repr`` of a user's value cut short, so that a message stays one readable line."""
    text = repr(value) if not isinstance(value, int) or abs(value) < 10**30 else f"a {len(str(value))}-digit number"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _at(path: str) -> str:
    return f"{path}: " if path else ""


def _map(value: Any, path: str, allowed: set[str], required: frozenset[str] | set[str] = frozenset()) -> dict[str, Any]:
    if not isinstance(value, dict):
        where = "" if path else " at the top of the file"
        raise ScenarioError(f"{_at(path)}expected a mapping (key: value){where}, got {type(value).__name__}")
    for k in value:
        if isinstance(k, bool):
            raise ScenarioError(
                f"{_at(path)}key {k!r}: YAML reads a bare yes/no/on/off/true/false as a boolean; "
                f"quote the key or use one of {sorted(allowed)}"
            )
        if not isinstance(k, str):
            raise ScenarioError(f"{_at(path)}key {_show(k)} is not a name; use one of {sorted(allowed)}")
    unknown = sorted(set(value) - allowed)
    if unknown:
        raise ScenarioError(
            f"{_at(path)}unknown key(s) {[_show(k, 30)[1:-1] for k in unknown[:5]]}; allowed: {sorted(allowed)}"
        )
    missing = sorted(required - set(value))
    if missing:
        raise ScenarioError(f"{_at(path)}missing {missing}")
    return value


def _bool(value: Any, path: str) -> bool:
    """Strictly a YAML boolean: the text ``"no"`` or ``"false"`` used to read as true."""
    if not isinstance(value, bool):
        raise ScenarioError(f"{path}: expected true or false, got {_show(value)}; write true or false (no quotes)")
    return value


def _text(value: Any, path: str) -> str:
    if not isinstance(value, str):
        raise ScenarioError(f"{path}: expected text, got {type(value).__name__}; quote it")
    return value


def _name(value: Any, path: str) -> str:
    try:
        return check_name(value, path)
    except NameError_ as e:
        raise ScenarioError(str(e)) from None


def parse_literal(text: Any, path: str) -> LiteralSpec:
    """``"on c2 c1"``, ``"not clear ?to"`` (or PDDL's ``(on c2 c1)``) → :class:`LiteralSpec`, read by
    the core's literal reader (:func:`iropro_baxter.core.world.parse_literal`: same rules and
    messages as everywhere else) over the default predicates."""
    try:
        lit = read_literal(text, path, DEFAULT_PREDICATES)
    except (WorldError, NameError_) as e:
        raise ScenarioError(str(e)) from None
    return LiteralSpec(lit.atom.predicate, lit.atom.args, positive=lit.positive)


def _literals(value: Any, path: str) -> tuple[LiteralSpec, ...]:
    if value is None:
        return ()
    if not isinstance(value, list):
        raise ScenarioError(f"{path}: expected a list of conditions")
    return tuple(parse_literal(v, f"{path}[{i}]") for i, v in enumerate(value))


def _number(value: Any, path: str, limit: float = float("inf"), unit: str = "") -> float:
    """A finite number (a float, or an int that fits one) with ``|x| <= limit``."""
    x = None
    if not isinstance(value, bool) and isinstance(value, (int, float)):
        try:
            x = float(value)
        except OverflowError:  # an integer beyond float range
            x = None
    if x is None or x != x or abs(x) == float("inf"):
        raise ScenarioError(f"{path}: expected a finite number, got {_show(value)}")
    if abs(x) > limit:
        raise ScenarioError(f"{path}: {x:g}{unit} is out of range; use a value from {-limit:g} to {limit:g}{unit}")
    return x


def _demo(d: Any, path: str) -> Demonstrate:
    d = _map(d, path, {"name", "arm", "steps"}, {"name", "arm", "steps"})
    if not isinstance(d["arm"], str) or d["arm"] not in SIDES:
        raise ScenarioError(f"{path}.arm: {_show(d['arm'])} is not an arm; use left (claw) or right (suction)")
    if not isinstance(d["steps"], list) or not d["steps"]:
        raise ScenarioError(f"{path}.steps: give the demonstration's steps (gripper: open/close, pose: ...)")
    steps: list[PoseStep | GripperStep] = []
    for i, st in enumerate(d["steps"]):
        sp = f"{path}.steps[{i}]"
        st = _map(st, sp, {"gripper", "pose"})
        if len(st) != 1:
            raise ScenarioError(f"{sp}: one of 'gripper' or 'pose' per step")
        if "gripper" in st:
            if st["gripper"] not in ("open", "close"):
                raise ScenarioError(f"{sp}.gripper: {_show(st['gripper'])}; use open or close")
            steps.append(GripperStep(st["gripper"] == "close"))
        else:
            p = _map(st["pose"], f"{sp}.pose", {"relative_to", "offset", "yaw", "pitch"}, {"relative_to"})
            off = p.get("offset", [0.0, 0.0, 0.0])
            if not isinstance(off, list) or len(off) != 3:
                raise ScenarioError(f"{sp}.pose.offset: expected [x, y, z] in metres")
            ref = p["relative_to"] if p["relative_to"] == "base" else _name(p["relative_to"], f"{sp}.pose.relative_to")
            offset = tuple(_number(v, f"{sp}.pose.offset", MAX_OFFSET_M, " m") for v in off)
            steps.append(
                PoseStep(
                    ref,
                    offset,
                    _number(p.get("yaw", 0.0), f"{sp}.pose.yaw", MAX_YAW, " rad"),  # type: ignore[arg-type]
                    _pitch(p.get("pitch", 0.0), f"{sp}.pose.pitch"),
                )
            )
    return Demonstrate(_name(d["name"], f"{path}.name"), d["arm"], tuple(steps))


def _pitch(v: Any, path: str) -> float:
    x = _number(v, path)
    if not 0.0 <= x <= 1.75:
        raise ScenarioError(
            f"{path}: {x} rad is not a gripper tilt; use 0 (pointing down) to 1.5708 (horizontal, a side grasp)"
        )
    return x


def _operation(op: Any, path: str) -> Operation:
    kinds = {"demonstrate", "edit", "change_type", "copy", "solve"}
    op = _map(op, path, kinds)
    if len(op) != 1:
        raise ScenarioError(f"{path}: one operation per list item, one of {sorted(kinds)}")
    kind, body = next(iter(op.items()))
    p = f"{path}.{kind}"
    if kind == "demonstrate":
        return _demo(body, p)
    if kind == "edit":
        changes = ("add_preconditions", "remove_preconditions", "add_effects", "remove_effects")
        b = _map(body, p, {"action", *changes}, {"action"})
        edit = EditConditions(_name(b["action"], f"{p}.action"), *(_literals(b.get(k), f"{p}.{k}") for k in changes))
        if not any((edit.add_preconditions, edit.remove_preconditions, edit.add_effects, edit.remove_effects)):
            raise ScenarioError(
                f"{p}: changes nothing; give at least one of {', '.join(changes)} (e.g. add_preconditions: [clear ?to])"
            )
        return edit
    if kind == "change_type":
        b = _map(body, p, {"action", "parameter", "type"}, {"action", "parameter", "type"})
        typ = b["type"].lower() if isinstance(b["type"], str) else None
        if typ not in DEFAULT_TYPES:  # a scenario's domain has iRoPro's type hierarchy
            raise ScenarioError(f"{p}.type: {_show(b['type'])} is not a type; use one of {sorted(DEFAULT_TYPES)}")
        return ChangeType(_name(b["action"], f"{p}.action"), _name(b["parameter"], f"{p}.parameter"), typ)
    if kind == "copy":
        b = _map(body, p, {"action", "as"}, {"action", "as"})
        return CopyAction(_name(b["action"], f"{p}.action"), _name(b["as"], f"{p}.as"))
    b = _map(
        body,
        p,
        {"name", "goals", "planner", "execute", "expect_plan", "expect_length", "max_length", "expect_diagnosis"},
        {"name", "goals"},
    )
    goals = _literals(b["goals"], f"{p}.goals")
    if not goals:
        raise ScenarioError(f"{p}.goals: give at least one goal, e.g. 'on obj1 posB'")
    if b.get("planner", "auto") not in ("auto", "ff", "optimal"):
        raise ScenarioError(f"{p}.planner: {_show(b['planner'])}; use auto, ff or optimal")
    if b.get("execute", "autonomous") not in ("autonomous", "none"):
        raise ScenarioError(f"{p}.execute: {_show(b['execute'])}; use autonomous or none")
    for k in ("expect_length", "max_length"):
        if k in b and (not isinstance(b[k], int) or isinstance(b[k], bool) or b[k] < 0):
            raise ScenarioError(f"{p}.{k}: expected a non-negative whole number")
    expect_plan = _bool(b.get("expect_plan", True), f"{p}.expect_plan")
    codes = _diagnosis_codes(b.get("expect_diagnosis", []), f"{p}.expect_diagnosis")
    if codes and expect_plan:
        raise ScenarioError(
            f"{p}.expect_diagnosis: a diagnosis is only given when no plan is found; add 'expect_plan: false'"
        )
    return SolveProblem(
        _name(b["name"], f"{p}.name"),
        goals,
        b.get("planner", "auto"),
        b.get("execute", "autonomous"),
        expect_plan,
        b.get("expect_length"),
        b.get("max_length"),
        codes,
    )


def _diagnosis_codes(value: Any, p: str) -> tuple[str, ...]:
    """``expect_diagnosis``: one code or a list of them, each a :class:`FindingCode` word."""
    known = sorted(c.value for c in FindingCode)
    items = [value] if isinstance(value, str) else value
    if not isinstance(items, list):
        raise ScenarioError(f"{p}: expected a code or a list of codes, e.g. [out_of_reach]")
    for i, c in enumerate(items):
        if c not in known:
            raise ScenarioError(f"{p}[{i}]: {_show(c)} is not a diagnosis code; use one of {', '.join(known)}")
    return tuple(items)


def _check_scene(scene: Mapping[str, Any]) -> None:
    """Validate the scene now (``iropro check``), not only when the simulator loads it.

    baxter_sim's scene parser is pure (YAML mappings in, frozen dataclasses out); it is imported
    lazily so that this module keeps no import-time dependency on the emulator package.
    """
    from baxter_sim.scene import SceneError, parse_scene

    try:
        parse_scene(scene)
    except SceneError as e:
        text = str(e)
        raise ScenarioError("world." + text if text.startswith("scene:") else f"world.scene.{text}") from None


def parse_scenario(data: Any, source: str = "") -> Scenario:
    """Validate a loaded YAML document (``source``, if given, prefixes top-level messages)."""
    d = _map(data, source, {"name", "description", "world", "operations", "expect"}, {"name", "world", "operations"})
    w = _map(d["world"], "world", {"scene", "noise", "seed"}, {"scene"})
    if not isinstance(w["scene"], dict):
        raise ScenarioError("world.scene: expected a baxter_sim scene mapping (objects: [...], ...)")
    _check_scene(w["scene"])
    ops = d["operations"]
    if not isinstance(ops, list) or not ops:
        raise ScenarioError("operations: expected a non-empty list of operations")
    e = _map(
        d.get("expect", {}),
        "expect",
        {"goal_perceived", "goal_ground_truth", "demonstrations", "edits", "nothing_disturbed"},
    )
    for k in ("demonstrations", "edits"):
        v = e.get(k)
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 0):
            raise ScenarioError(f"expect.{k}: expected a non-negative whole number, got {_show(v)}")
    seed = w.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        raise ScenarioError(f"world.seed: expected a non-negative whole number up to {MAX_SEED}, got {_show(seed)}")
    return Scenario(
        _name(d["name"], "name"),
        _text(d.get("description", ""), "description"),
        dict(w["scene"]),
        tuple(_operation(o, f"operations[{i}]") for i, o in enumerate(ops)),
        Expectations(
            _bool(e.get("goal_perceived", True), "expect.goal_perceived"),
            _bool(e.get("goal_ground_truth", True), "expect.goal_ground_truth"),
            e.get("demonstrations"),
            e.get("edits"),
            _bool(e.get("nothing_disturbed", True), "expect.nothing_disturbed"),
        ),
        _bool(w.get("noise", True), "world.noise"),
        seed,
    )


def load_scenario(path: Path) -> Scenario:
    """Read and validate a scenario file; every refusal is one line starting with the path."""
    path = Path(path)
    try:
        text = read_text(path, MAX_FILE_BYTES, "scenario file", "check the path (shipped ones are in scenarios/)")
        data = load_yaml(text)
    except InputFileError as e:
        raise ScenarioError(str(e) if str(e).startswith(f"{path}:") else f"{path}: {e}") from None
    try:
        return parse_scenario(data)
    except ScenarioError as e:
        raise ScenarioError(f"{path}: {e}") from None
