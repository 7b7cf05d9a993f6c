"""Property: a refused library operation changes nothing a user can see or take away.

Random sequences of operations (create/delete domains, save/rename/edit/copy actions, problems,
plans, imports of mutated exports) with names and values drawn to be sometimes valid and often
not (bad characters, a trailing newline, reserved words, case twins, non-text, huge or NaN
numbers). After every operation:

* it either succeeded or raised one of the library's own error classes (never a raw
  ``sqlite3`` error, ``TypeError``, ``KeyError``...);
* if it was refused, the snapshot (every domain's JSON export and every stored plan) is
  byte-identical to the one before.
"""

from __future__ import annotations

import dataclasses
import json
import tempfile
from pathlib import Path
from typing import Any, Callable

import badkit as K
from hypothesis import given
from hypothesis import strategies as st

from iropro_baxter.core.actions import edits
from iropro_baxter.core.actions.edits import EditError
from iropro_baxter.core.library import FormatError, Library, LibraryError
from iropro_baxter.core.names import NameError_
from iropro_baxter.core.world import Atom, Literal, TypeHierarchy, WorldError

REFUSALS = (LibraryError, EditError, NameError_, WorldError, FormatError)
T = TypeHierarchy()

#: Text a user could type: valid, near-valid and invalid. The API takes names as ``str`` (a list
#: there is a caller's bug, a TypeError); only the name checks of new names see other types.
texts = st.one_of(
    st.sampled_from(
        [
            "house",
            "HOUSE",
            "garden",
            "move-base",
            "to-posm",
            "x",
            "house\n",
            "house ",
            "not",
            "define",
            "a" * 48,
            "a" * 49,
            "café",
            "a b)",
            "../x",
            "",
            "Move-Base",
            "object",
            "position",
            "base",
        ]
    ),
    st.from_regex(r"\A[a-z][a-z0-9_-]{0,10}\Z"),
    st.text(max_size=12),
)
names = st.one_of(texts, st.integers(), st.lists(st.text(max_size=3), max_size=2), st.none())
numbers = st.one_of(st.floats(allow_nan=True), st.integers(-(10**400), 10**400))
objects = st.sampled_from(sorted(K.OBJS) + ["ghost", "Base1"])
predicates = st.sampled_from(["on", "clear", "flat", "thin", "stackable", "above"])
literals = st.builds(
    lambda p, a, pos: Literal(Atom(p, tuple(a)), pos), predicates, st.lists(objects, max_size=3), st.booleans()
)
#: An action literal as the GUI builds one (``make_literal`` checks predicate, arity, parameters).
action_literals = st.tuples(
    predicates, st.lists(st.sampled_from(["obj", "from", "to", "?obj", "ghost", ""]), max_size=3), st.booleans()
)


def _mutate_export(doc: dict[str, Any], path: list[Any], value: Any) -> str:
    """The export with the value at ``path`` (followed as far as it goes) replaced by ``value``."""
    doc = json.loads(json.dumps(doc))
    node = doc
    for key in path[:-1]:
        if isinstance(node, dict) and node:
            node = node[sorted(node)[key % len(node)]] if isinstance(key, int) else node.get(key, node)
        elif isinstance(node, list) and node:
            node = node[key % len(node)] if isinstance(key, int) else node
    if isinstance(node, dict) and node:
        node[sorted(node)[path[-1] % len(node)] if isinstance(path[-1], int) else path[-1]] = value
    elif isinstance(node, list) and node:
        node[path[-1] % len(node) if isinstance(path[-1], int) else 0] = value
    return json.dumps(doc)


ops = st.one_of(
    st.tuples(st.just("create_domain"), names),
    st.tuples(st.just("delete_domain"), texts),
    st.tuples(st.just("rename_action"), texts),
    st.tuples(st.just("rename_parameter"), st.sampled_from(["obj", "from", "to", "ghost"]), texts),
    st.tuples(st.just("change_type"), st.sampled_from(["obj", "from", "to"]), texts),
    st.tuples(st.just("add_literal"), st.sampled_from(["precondition", "effect", "postcondition"]), action_literals),
    st.tuples(st.just("copy_action"), texts),
    st.tuples(st.just("delete_action"), texts),
    st.tuples(st.just("save_problem"), names, st.lists(literals, max_size=3)),
    st.tuples(st.just("add_plan"), texts, st.lists(st.text(max_size=10) | st.integers(), max_size=3)),
    st.tuples(
        st.just("import"),
        st.lists(st.integers(0, 20) | st.sampled_from(["name", "actions", "version"]), min_size=1, max_size=5),
        st.one_of(names, numbers, st.just({}), st.just([])),
    ),
    st.tuples(st.just("import_text"), st.text(max_size=40)),
)


def _apply(lib: Library, op: tuple[Any, ...]) -> None:
    kind, *a = op
    act = "move-base"
    actions: dict[str, Callable[[], Any]] = {
        "create_domain": lambda: lib.create_domain(a[0]),
        "delete_domain": lambda: lib.delete_domain(a[0]),
        "rename_action": lambda: lib.edit_action("house", act, lambda x: edits.rename_action(x, a[0], [])),
        "rename_parameter": lambda: lib.edit_action("house", act, lambda x: edits.rename_parameter(x, a[0], a[1], T)),
        "change_type": lambda: lib.edit_action("house", act, lambda x: edits.change_type(x, a[0], a[1], T)),
        "add_literal": lambda: lib.edit_action(
            "house",
            act,
            lambda x: edits.add_literal(x, a[0], edits.make_literal(a[1][0], a[1][1], a[1][2], x.schema), T),
        ),
        "copy_action": lambda: lib.copy_action("house", a[0]),
        "delete_action": lambda: lib.delete_action("house", a[0]),
        "save_problem": lambda: lib.save_problem(
            "house", dataclasses.replace(K.PROBLEM, name=a[0], goals=frozenset(a[1]))
        ),
        "add_plan": lambda: lib.add_plan("house", a[0], a[1]),
        "import": lambda: lib.import_json(_mutate_export(dict(lib.export_json("house"), name="imported"), a[0], a[1])),
        "import_text": lambda: lib.import_json(a[0]),
    }
    actions[kind]()


@given(st.lists(ops, min_size=1, max_size=6))
def test_refused_operations_leave_the_export_byte_identical(seq: list[tuple[Any, ...]]) -> None:
    with tempfile.TemporaryDirectory() as d:
        with K.fill(Library(Path(d) / "lib.db")) as lib:
            for op in seq:
                before = K.snapshot(lib)
                try:
                    _apply(lib, op)
                except REFUSALS as e:
                    assert K.snapshot(lib) == before, f"refused {op[0]} changed the library: {e}"
                    assert str(e) and "\n" not in str(e).strip(), repr(str(e))
