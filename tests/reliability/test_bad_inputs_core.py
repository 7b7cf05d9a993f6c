"""Bad-input catalogue, Python API rows: names, edits, the library, its files and imports.

Each case is one row of docs/bad_inputs.md: the call must raise the product's own error type
(never a crash such as RecursionError or KeyError), the message must name the field and the fix
(key words, not the whole text), and the library must be exactly as before (export snapshot).
"""

from __future__ import annotations

import json
import math
import sqlite3
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable, Iterator

import badkit as K
import pytest

from iropro_baxter.core.actions import edits as E
from iropro_baxter.core.actions.program import Program
from iropro_baxter.core.domain import Problem
from iropro_baxter.core.library import Library, LibraryError
from iropro_baxter.core.library import serialize as S
from iropro_baxter.core.world import Atom, Literal, State

#: The errors the product raises for bad input (anything else is a crash).
USER = (ValueError, LibraryError)
T = K.T


@pytest.fixture
def lib(tmp_path: Path) -> Iterator[Library]:
    with Library(tmp_path / "lib.db") as l:
        K.fill(l)
        l.copy_action("house", "move-base")  # a second action: move-base-copy
        yield l


def lit(text: str, positive: bool = True) -> Literal:
    p, *args = text.split()
    return Literal(Atom(p, tuple(args)), positive)


def edit(fn: Callable[[Any], Any]) -> Callable[[Library], Any]:
    """An edit of move-base through the library (one transaction, as the GUI does it)."""
    return lambda lib: lib.edit_action("house", "move-base", fn)


def mk(pred: str, args: list[str], positive: bool = True) -> Callable[[Library], Any]:
    """The row editor's make_literal + add_literal (precondition) through the library."""
    return edit(lambda a: E.add_literal(a, "precondition", E.make_literal(pred, args, positive, a.schema), T))


def with_program(**kw: Any) -> Callable[[Library], Any]:
    """Save a new action whose program has one step replaced (pose keyframe 2)."""
    arm = kw.pop("arm", "right")

    def go(lib: Library) -> Any:
        steps = list(K.MOVE.program.steps)
        steps[1] = replace(steps[1], **kw)
        act = replace(K.MOVE, schema=replace(K.MOVE.schema, name="move2"), program=Program(arm, tuple(steps)))
        return lib.save_action("house", act)

    return go


def problem(
    objects: dict[str, str] | None = None,
    atoms: set[Atom] | None = None,
    goals: set[Literal] | None = None,
    name: str = "p2",
) -> Callable[[Library], Any]:
    objs = dict(K.OBJS) if objects is None else objects
    st = State(objs, frozenset(K.O1.atoms if atoms is None else atoms))
    g = {lit("on base1 posB")} if goals is None else goals
    return lambda lib: lib.save_problem("house", Problem(name, st, frozenset(g)))


def doc_with(**changes: Any) -> Callable[[Library], Any]:
    """Import a copy of house's export under the name h2, with fields changed."""

    def go(lib: Library) -> Any:
        doc = lib.export_json("house")
        doc["name"] = "h2"
        for k, v in changes.items():
            v = v(doc) if callable(v) else v
            if v is None:
                del doc[k]
            else:
                doc[k] = v
        return lib.import_json(json.dumps(doc))

    return go


def action_doc(mutate: Callable[[dict], None]) -> Callable[[dict], list]:
    def go(doc: dict) -> list:
        acts = json.loads(json.dumps(doc["actions"]))
        mutate(acts[0])
        return acts

    return go


def _set_param_type(a: dict) -> None:
    a["schema"]["parameters"] = "obj"


def _bad_kind(a: dict) -> None:
    a["program"]["steps"][0] = {"kind": "teleport"}


def _broken_second(doc: dict) -> list:
    acts = json.loads(json.dumps(doc["actions"]))
    acts[1]["schema"]["preconditions"].append({"atom": ["above", "?obj"], "positive": True})
    return acts


def _nan_import(lib: Library) -> Any:
    """JSON's NaN extension (Python's json reads it) in a pose: the program check must refuse it."""
    text = json.dumps(dict(lib.export_json("house"), name="h2"))
    assert '"position": [0.0, 0.0, 0.0]' in text
    return lib.import_json(text.replace('"position": [0.0, 0.0, 0.0]', '"position": [NaN, 0.0, 0.0]', 1))


NAME_ROWS = [
    pytest.param("house) (:action", ["domain name", "'('", "use only letters"], id="name-pddl-syntax"),
    pytest.param("users/bob", ["domain name", "'/'", "use only letters"], id="name-path-separator"),
    pytest.param("", ["domain name", "empty", "type a name"], id="name-empty"),
    pytest.param("define", ["domain name", "reserved", "choose another name"], id="name-reserved-word"),
    pytest.param("a" * 49, ["domain name", "49 characters", "at most 48"], id="name-too-long"),
    pytest.param(42, ["domain name", "expected a name (text)"], id="name-not-text"),
    pytest.param("café", ["domain name", "'é'", "use only letters"], id="name-non-ascii"),
    pytest.param("HOUSE", ["already exists", "choose a different name"], id="name-duplicate-other-case"),
    pytest.param("house\n", ["domain name", "'\\n'", "use only letters"], id="name-trailing-newline"),
]


@pytest.mark.parametrize("name,words", NAME_ROWS)
def test_bad_domain_name(lib: Library, name: Any, words: list[str]) -> None:
    before = K.snapshot(lib)
    K.raises_saying(USER, lambda: lib.create_domain(name), *words)
    assert K.snapshot(lib) == before


LIBRARY_ROWS = [
    # edits of a taught action (core/actions/edits.py through Library.edit_action)
    pytest.param(
        edit(lambda a: E.rename_action(a, "move base", ["move-base-copy"])),
        ["action name", "' '", "use only letters"],
        id="rename-action-space",
    ),
    pytest.param(
        edit(lambda a: E.rename_action(a, "MOVE-BASE-COPY", ["move-base-copy"])),
        ["already exists", "choose a different name"],
        id="rename-action-duplicate",
    ),
    pytest.param(
        edit(lambda a: E.rename_parameter(a, "from", "to", T)),
        ["to already exists", "choose a different name"],
        id="rename-parameter-duplicate",
    ),
    pytest.param(
        edit(lambda a: E.rename_parameter(a, "from", "x)", T)),
        ["parameter name", "')'", "use only letters"],
        id="rename-parameter-pddl-syntax",
    ),
    pytest.param(
        edit(lambda a: E.change_type(a, "obj", "cylinder", T)),
        ["'cylinder' is not a type", "choose one of", "base"],
        id="change-type-unknown-type",
    ),
    pytest.param(
        edit(lambda a: E.change_type(a, "thing", "object", T)),
        ["'thing' is not a parameter", "use one of", "obj"],
        id="change-type-unknown-parameter",
    ),
    pytest.param(
        edit(lambda a: E.change_type(a, "obj", "position", T)),
        ["obj can't be a position", "change the type"],
        id="change-type-mismatch",
    ),
    pytest.param(
        mk("above", ["obj", "to"]),
        ["'above' is not a predicate", "choose one of", "clear"],
        id="literal-unknown-predicate",
    ),
    pytest.param(mk("on", ["obj", ""]), ["'on' needs 2 element(s), 1 given", "complete"], id="literal-wrong-arity"),
    pytest.param(
        mk("on", ["obj", "elsewhere"]), ["'elsewhere' is not a parameter", "use one of"], id="literal-unknown-parameter"
    ),
    pytest.param(
        mk("stackable", ["from", "obj"]), ["argument 1", "object", "'?from' is a position"], id="literal-type-mismatch"
    ),
    pytest.param(
        mk("clear", ["obj"], positive=False),
        ["contradict", "remove one of them"],
        id="literal-contradicts-precondition",
    ),
    pytest.param(
        mk("clear", ["obj"]), ["precondition exists already", "obj is clear"], id="literal-duplicate-precondition"
    ),
    pytest.param(mk("on", ["obj", "obj"]), ["on himself", "choose two different elements"], id="literal-on-itself"),
    pytest.param(
        mk("on", ["obj", "to"]), ["one object can't be on two positions", "remove one"], id="literal-on-two-positions"
    ),
    pytest.param(
        mk("clear", ["from"]), ["clear and to have something on it", "remove one"], id="literal-clear-and-occupied"
    ),
    pytest.param(
        edit(lambda a: E.add_literal(a, "effect", lit("on ?obj ?to", False), T)),
        ["already says the opposite", "remove it before adding"],
        id="effect-opposite-exists",
    ),
    pytest.param(
        edit(lambda a: E.add_literal(a, "postcondition", lit("clear ?obj"), T)),
        ["where", "'postcondition'", "use 'precondition' or 'effect'"],
        id="literal-unknown-where",
    ),
    pytest.param(
        edit(lambda a: E.remove_literal(a, "precondition", lit("thin ?obj"), T)),
        ["obj is thin", "not a precondition", "nothing to remove"],
        id="remove-missing-literal",
    ),
    # actions and their programs (Library.save_action)
    pytest.param(
        lambda lib: lib.save_action("garden", K.MOVE),
        ["no domain 'garden'", "domains: ['house']"],
        id="save-action-unknown-domain",
    ),
    pytest.param(
        lambda lib: lib.save_action("house", K.MOVE),
        ["move-base already exists", "different name"],
        id="save-action-duplicate",
    ),
    pytest.param(
        with_program(pose=((math.nan, 0.0, 0.0), K.Q)), ["keyframe 2", "finite number"], id="program-nan-pose"
    ),
    pytest.param(
        with_program(pose=((0.0, math.inf, 0.0), K.Q)), ["keyframe 2", "finite number"], id="program-inf-pose"
    ),
    pytest.param(
        with_program(pose=((0.0, 0.0, 0.0), (1.0, 1.0, 0.0, 0.0))),
        ["keyframe 2", "unit quaternion"],
        id="program-non-unit-quaternion",
    ),
    pytest.param(
        with_program(arm="middle"), ["program arm", "'middle'", "use 'left' or 'right'"], id="program-unknown-arm"
    ),
    pytest.param(
        with_program(reference="elsewhere"),
        ["'elsewhere'", "not a parameter", "re-save that pose"],
        id="program-landmark-not-a-parameter",
    ),
    # problems and plans (Library.save_problem / add_plan)
    pytest.param(problem(goals=set()), ["goals", "add at least one goal"], id="problem-empty-goal"),
    pytest.param(
        problem(goals={lit("on ghost posB")}),
        ["goal", "'ghost' is not a known object", "known:"],
        id="problem-goal-unknown-object",
    ),
    pytest.param(
        problem(goals={lit("floats base1")}),
        ["unknown predicate 'floats'", "use one of"],
        id="problem-goal-unknown-predicate",
    ),
    pytest.param(
        problem(objects={**K.OBJS, "obj 1": "cube"}),
        ["objects['obj 1']", "use only letters"],
        id="problem-object-name-space",
    ),
    pytest.param(
        problem(objects={**K.OBJS, "cup1": "cup"}),
        ["objects['cup1'].type", "not a type", "use one of"],
        id="problem-object-unknown-type",
    ),
    pytest.param(
        problem(atoms={Atom("on", ("posA", "base1"))}),
        ["initial state", "argument 1 to be a object"],
        id="problem-init-type-mismatch",
    ),
    pytest.param(problem(name="to posB"), ["problem name", "' '", "use only letters"], id="problem-name-space"),
    pytest.param(
        lambda lib: lib.add_plan("house", "to-posm", [("move-base", "base1")]),
        ["plan steps must be text", "(move obj1 posA posB)"],
        id="plan-steps-not-text",
    ),
    pytest.param(
        lambda lib: lib.add_plan("house", "nowhere", ["(move-base base1 posa posb)"]),
        ["no problem 'nowhere'"],
        id="plan-unknown-problem",
    ),
]


@pytest.mark.parametrize("call,words", LIBRARY_ROWS)
def test_bad_library_request(lib: Library, call: Callable[[Library], Any], words: list[str]) -> None:
    before = K.snapshot(lib)
    K.raises_saying(USER, lambda: call(lib), *words)
    assert K.snapshot(lib) == before


IMPORT_ROWS = [
    pytest.param(
        lambda lib: lib.import_json(" " * (S.MAX_IMPORT_BYTES + 1)),
        ["import refused", "bytes is larger than", "limit"],
        id="import-oversized",
    ),
    pytest.param(
        lambda lib: lib.import_json("{'format': 'iropro-domain'"),
        ["import refused", "not valid JSON"],
        id="import-not-json",
    ),
    pytest.param(
        lambda lib: lib.import_json("[" * 200_000 + "]" * 200_000),
        ["import refused", "nested", "deeply"],
        id="import-nesting-bomb",
    ),
    pytest.param(
        lambda lib: lib.import_json(b"\xff\xfe\x00{"), ["import refused", "not valid JSON"], id="import-not-utf8"
    ),
    pytest.param(
        lambda lib: lib.import_json("[1, 2]"), ["import refused", "expected an object"], id="import-not-an-object"
    ),
    pytest.param(doc_with(format="pddl"), ["format", "not an exported iRoPro domain"], id="import-foreign-format"),
    pytest.param(doc_with(version=99), ["version: 99", "upgrade iropro_baxter"], id="import-newer-version"),
    pytest.param(doc_with(version=True), ["version", "expected int"], id="import-version-not-int"),
    pytest.param(doc_with(actions=None), ["actions: missing"], id="import-missing-field"),
    pytest.param(
        doc_with(actions=action_doc(_set_param_type)),
        ["actions[0].schema.parameters", "expected list"],
        id="import-wrong-field-type",
    ),
    pytest.param(
        doc_with(actions=action_doc(_bad_kind)),
        ["steps[0].kind", "use pose, gripper or joints"],
        id="import-unknown-step-kind",
    ),
    pytest.param(_nan_import, ["import refused", "actions[0]", "finite number"], id="import-nan-pose"),
    pytest.param(
        doc_with(name="HOUSE"), ["import refused", "already exists", "different name"], id="import-name-collision"
    ),
    pytest.param(
        doc_with(name="../house"), ["import refused", "domain name", "must start with a letter"], id="import-name-path"
    ),
    pytest.param(
        doc_with(predicates=lambda d: {**d["predicates"], "on)": ["element"]}),
        ["import refused", "predicates", "use only letters"],
        id="import-predicate-pddl-injection",
    ),
    pytest.param(
        doc_with(predicates=lambda d: {**d["predicates"], "above": ["cylinder"]}),
        ["import refused", "predicates['above']", "'cylinder' is not a type"],
        id="import-predicate-unknown-type",
    ),
    pytest.param(
        doc_with(types={"element": None, "a": "b", "b": "a"}),
        ["import refused", "types", "cycle"],
        id="import-type-cycle",
    ),
    pytest.param(
        doc_with(types={"element": None, "big box": "element"}),
        ["import refused", "types['big box']", "use only letters"],
        id="import-type-name-space",
    ),
    pytest.param(
        doc_with(actions=_broken_second),
        ["import refused", "nothing was changed", "actions[1]", "unknown predicate 'above'"],
        id="import-second-action-invalid",
    ),
]


@pytest.mark.parametrize("call,words", IMPORT_ROWS)
def test_bad_import(lib: Library, call: Callable[[Library], Any], words: list[str]) -> None:
    before = K.snapshot(lib)
    K.raises_saying(USER, lambda: call(lib), *words)
    assert K.snapshot(lib) == before and lib.domains() == ["house"]


def _corrupt(p: Path) -> None:
    p.write_bytes(b"SQLite format 3\x00" + bytes(range(256)) * 16)


def _foreign(p: Path) -> None:
    with sqlite3.connect(p) as db:
        db.execute("CREATE TABLE songs (title TEXT)")


def _newer(p: Path) -> None:
    Library(p).close()
    with sqlite3.connect(p) as db:
        db.execute("UPDATE schema_version SET version = 99")


FILE_ROWS = [
    pytest.param(_corrupt, ["not a readable SQLite database", "choose another file"], id="sqlite-corrupt-file"),
    pytest.param(
        lambda p: p.write_text("name,type\nbase1,base\n"),
        ["not a readable SQLite database", "choose another file"],
        id="sqlite-text-file",
    ),
    pytest.param(_foreign, ["not an iRoPro library", "songs", "choose another file"], id="sqlite-foreign-database"),
    pytest.param(_newer, ["newer iropro_baxter", "upgrade iropro_baxter"], id="sqlite-newer-schema"),
    pytest.param(lambda p: p.mkdir(), ["cannot open the library", "a file you can write"], id="library-path-directory"),
]


@pytest.mark.parametrize("make,words", FILE_ROWS)
def test_bad_library_file(tmp_path: Path, make: Callable[[Path], None], words: list[str]) -> None:
    path = tmp_path / "library.db"
    make(path)
    before = path.read_bytes() if path.is_file() else None
    K.raises_saying(LibraryError, lambda: Library(path), *words)
    assert (path.read_bytes() if path.is_file() else None) == before  # the file is left exactly as it was
