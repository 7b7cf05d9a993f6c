"""Shared pieces of the bad-input catalogue tests (imported by name: ``import badkit``).

Why a snapshot by export: "the library is unchanged" must be checked through what a user can
see and take away (every domain's export, every stored plan), not through SQLite internals, so
the check stays true whatever the storage does inside.
"""

from __future__ import annotations

import json
from typing import Any

import pytest

from iropro_baxter.core.actions.inference import infer_action
from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program, TaughtAction
from iropro_baxter.core.domain import Problem
from iropro_baxter.core.world import Atom, Literal, State, TypeHierarchy

T = TypeHierarchy()
Q = (1.0, 0.0, 0.0, 0.0)
OBJS = {"base1": "base", "posA": "position", "posB": "position", "posM": "position"}
O1 = State(
    OBJS,
    frozenset(
        {Atom("on", ("base1", "posA")), Atom("clear", ("posB",)), Atom("clear", ("posM",)), Atom("clear", ("base1",))}
    ),
)
O2 = State(
    OBJS,
    frozenset(
        {Atom("on", ("base1", "posB")), Atom("clear", ("posA",)), Atom("clear", ("posM",)), Atom("clear", ("base1",))}
    ),
)
PROG = Program(
    "right",
    (
        GripperStep(False),
        PoseKeyframe("base1", ((0, 0, 0.0), Q), {"right_s0": 0.3}),
        GripperStep(True),
        PoseKeyframe("posB", ((0, 0, 0.04), Q)),
        GripperStep(False),
    ),
)
#: A taught suction pick-and-place of a BASE (parameters obj, from, to), as inference names them.
MOVE: TaughtAction = infer_action("move-base", O1, O2, T, PROG)
PROBLEM = Problem("to-posm", O1, frozenset({Literal(Atom("on", ("base1", "posM")))}))


def snapshot(lib: Any) -> str:
    """Everything a user could export: each domain's JSON document and every stored plan."""
    out: dict[str, Any] = {}
    for d in lib.domains():
        doc = lib.export_json(d)
        doc["plans"] = {p["name"]: lib.plans(d, p["name"]) for p in doc["problems"]}
        out[d] = doc
    return json.dumps(out, sort_keys=True)


def fill(lib: Any) -> Any:
    """A library with one domain ``house``: the taught action, one problem and one plan."""
    lib.create_domain("house")
    lib.save_action("house", MOVE)
    lib.save_problem("house", PROBLEM)
    lib.add_plan("house", "to-posm", ["(move-base base1 posa posm)"])
    return lib


def assert_says(message: str, *words: str) -> None:
    """The message contains every key word (case-insensitive): the field and the fix."""
    low = message.lower()
    missing = [w for w in words if w.lower() not in low]
    assert not missing, f"message lacks {missing}: {message!r}"


def raises_saying(exc: type[BaseException] | tuple[type[BaseException], ...], fn: Any, *words: str) -> str:
    """Call ``fn``; it must raise ``exc`` whose message has every key word. Returns the message."""
    with pytest.raises(exc) as info:
        fn()
    msg = str(info.value)
    assert_says(msg, *words)
    return msg
