"""JSON forms of the library's objects, with strict checks on the way in.

JSON comes from our own database and from files users import (possibly hand-edited or foreign),
so :func:`from_json` functions check every field's presence and type and name the path of the
first problem (``actions[2].program.steps[0].pose``) instead of failing deep inside.
"""

from __future__ import annotations

import json
from typing import Any, Callable, Mapping

from ..actions.program import GripperStep, JointKeyframe, PoseKeyframe, Program, Step, TaughtAction
from ..actions.schema import ActionSchema, Parameter
from ..domain import Problem
from ..errors import IroproInputError
from ..world import Atom, Literal, PredicateSig, State, TypeHierarchy

FORMAT = "iropro-domain"
FORMAT_VERSION = 1
#: Largest JSON document accepted by import (a domain is a few kB; this leaves ample room).
MAX_IMPORT_BYTES = 2_000_000


class FormatError(IroproInputError, ValueError):
    """A JSON document does not have the expected shape; the message names the field."""


def _get(d: Any, key: str, typ: type | tuple[type, ...], path: str) -> Any:
    if not isinstance(d, dict):
        raise FormatError(f"{path or 'document'}: expected an object, got {type(d).__name__}")
    if key not in d:
        raise FormatError(f"{path}.{key}: missing" if path else f"{key}: missing")
    v = d[key]
    if typ is float:
        typ = (int, float)
    if not isinstance(v, typ) or (isinstance(v, bool) and typ is not bool):
        want = typ.__name__ if isinstance(typ, type) else "/".join(t.__name__ for t in typ)
        raise FormatError(
            f"{path}.{key}: expected {want}, got {type(v).__name__}"
            if path
            else f"{key}: expected {want}, got {type(v).__name__}"
        )
    return v


def _nums(v: Any, n: int, path: str) -> tuple[float, ...]:
    if (
        not isinstance(v, list)
        or len(v) != n
        or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
    ):
        raise FormatError(f"{path}: expected a list of {n} numbers, got {v!r:.60}")
    return tuple(float(x) for x in v)


def _joints(v: Any, path: str) -> dict[str, float]:
    if not isinstance(v, dict) or not all(isinstance(k, str) and isinstance(x, (int, float)) for k, x in v.items()):
        raise FormatError(f"{path}: expected an object of joint name → angle")
    return {k: float(x) for k, x in v.items()}


def _strs(v: Any, path: str) -> tuple[str, ...]:
    if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
        raise FormatError(f"{path}: expected a list of names")
    return tuple(v)


def _list(d: Any, key: str, path: str, item: Callable[[Any, str], Any]) -> list[Any]:
    return [item(x, f"{path}.{key}[{i}]") for i, x in enumerate(_get(d, key, list, path))]


# ----------------------------------------------------------------- atoms and states
def atom_json(a: Atom) -> list[str]:
    return [a.predicate, *a.args]


def atom_from(v: Any, path: str) -> Atom:
    s = _strs(v, path)
    if not s:
        raise FormatError(f"{path}: an atom is [predicate, arg, ...]")
    return Atom(s[0], s[1:])


def literal_json(l: Literal) -> dict[str, Any]:
    return {"atom": atom_json(l.atom), "positive": l.positive}


def literal_from(v: Any, path: str) -> Literal:
    return Literal(atom_from(_get(v, "atom", list, path), path + ".atom"), _get(v, "positive", bool, path))


def state_json(s: State) -> dict[str, Any]:
    return {"objects": dict(sorted(s.objects.items())), "atoms": [atom_json(a) for a in sorted(s.atoms)]}


def state_from(v: Any, path: str) -> State:
    objs = _get(v, "objects", dict, path)
    if not all(isinstance(k, str) and isinstance(t, str) for k, t in objs.items()):
        raise FormatError(f"{path}.objects: expected an object of name → type")
    return State(dict(objs), frozenset(_list(v, "atoms", path, atom_from)))


# ------------------------------------------------------------------- domain parts
def types_json(t: TypeHierarchy) -> dict[str, str | None]:
    return dict(t.parents)


def types_from(v: Any, path: str) -> TypeHierarchy:
    if not isinstance(v, dict) or not all(
        isinstance(k, str) and (p is None or isinstance(p, str)) for k, p in v.items()
    ):
        raise FormatError(f"{path}: expected an object of type → parent (null for the root)")
    return TypeHierarchy(dict(v))


def predicates_json(p: Mapping[str, PredicateSig]) -> dict[str, list[str]]:
    return {n: list(s.arg_types) for n, s in p.items()}


def predicates_from(v: Any, path: str) -> dict[str, PredicateSig]:
    if not isinstance(v, dict):
        raise FormatError(f"{path}: expected an object of predicate → argument types")
    return {n: PredicateSig(n, _strs(a, f"{path}.{n}")) for n, a in v.items()}


def schema_json(s: ActionSchema) -> dict[str, Any]:
    return {
        "name": s.name,
        "parameters": [{"name": p.name, "type": p.type} for p in s.parameters],
        "preconditions": [literal_json(l) for l in sorted(s.preconditions)],
        "add_effects": [atom_json(a) for a in sorted(s.add_effects)],
        "del_effects": [atom_json(a) for a in sorted(s.del_effects)],
    }


def schema_from(v: Any, path: str) -> ActionSchema:
    params = _list(v, "parameters", path, lambda p, pp: Parameter(_get(p, "name", str, pp), _get(p, "type", str, pp)))
    return ActionSchema(
        _get(v, "name", str, path),
        tuple(params),
        frozenset(_list(v, "preconditions", path, literal_from)),
        frozenset(_list(v, "add_effects", path, atom_from)),
        frozenset(_list(v, "del_effects", path, atom_from)),
    )


def step_json(s: Step) -> dict[str, Any]:
    if isinstance(s, PoseKeyframe):
        return {
            "kind": "pose",
            "reference": s.reference,
            "position": list(s.pose[0]),
            "orientation": list(s.pose[1]),
            "seed": dict(s.seed),
        }
    if isinstance(s, GripperStep):
        return {"kind": "gripper", "close": s.close}
    return {"kind": "joints", "joints": dict(s.joints), "duration": s.duration}


def step_from(v: Any, path: str) -> Step:
    kind = _get(v, "kind", str, path)
    if kind == "pose":
        return PoseKeyframe(
            _get(v, "reference", str, path),
            (
                _nums(v.get("position"), 3, path + ".position"),  # type: ignore[arg-type]
                _nums(v.get("orientation"), 4, path + ".orientation"),
            ),
            _joints(v.get("seed", {}), path + ".seed"),
        )
    if kind == "gripper":
        return GripperStep(_get(v, "close", bool, path))
    if kind == "joints":
        return JointKeyframe(
            _joints(_get(v, "joints", dict, path), path + ".joints"), float(_get(v, "duration", float, path))
        )
    raise FormatError(f"{path}.kind: {kind!r} is not a step kind; use pose, gripper or joints")


def program_json(p: Program) -> dict[str, Any]:
    return {"arm": p.arm, "steps": [step_json(s) for s in p.steps]}


def program_from(v: Any, path: str) -> Program:
    return Program(_get(v, "arm", str, path), tuple(_list(v, "steps", path, step_from)))


def action_json(a: TaughtAction) -> dict[str, Any]:
    return {"schema": schema_json(a.schema), "program": program_json(a.program)}


def action_from(v: Any, path: str) -> TaughtAction:
    return TaughtAction(
        schema_from(_get(v, "schema", dict, path), path + ".schema"),
        program_from(_get(v, "program", dict, path), path + ".program"),
    )


def problem_json(p: Problem) -> dict[str, Any]:
    return {"name": p.name, "init": state_json(p.init), "goals": [literal_json(g) for g in sorted(p.goals)]}


def problem_from(v: Any, path: str) -> Problem:
    return Problem(
        _get(v, "name", str, path),
        state_from(_get(v, "init", dict, path), path + ".init"),
        frozenset(_list(v, "goals", path, literal_from)),
    )


def dumps(v: Any) -> str:
    return json.dumps(v, sort_keys=True, separators=(",", ":"))


def loads_limited(text: str | bytes, what: str = "document") -> Any:
    """Parse JSON no larger than :data:`MAX_IMPORT_BYTES`; errors name the line."""
    if len(text) > MAX_IMPORT_BYTES:
        raise FormatError(
            f"{what}: {len(text)} bytes is larger than the {MAX_IMPORT_BYTES}-byte limit; "
            "is this really an exported iRoPro domain?"
        )
    try:
        return json.loads(text)
    except (ValueError, UnicodeDecodeError) as e:
        raise FormatError(f"{what}: not valid JSON ({e})") from None
    except RecursionError:
        raise FormatError(
            f"{what}: lists or objects are nested too deeply to be an exported iRoPro domain; export the domain again"
        ) from None
