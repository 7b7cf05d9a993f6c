"""The SQLite library: transactions and rollback, durability across a kill, schema version and
migration, foreign and corrupt files, JSON/PDDL export and import."""

from __future__ import annotations

import json
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from iropro_baxter.core.actions import edits as E
from iropro_baxter.core.actions.inference import infer_action
from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program
from iropro_baxter.core.domain import Problem
from iropro_baxter.core.library import Library, LibraryError, store
from iropro_baxter.core.world import Atom, Literal, State, TypeHierarchy

T = TypeHierarchy()
Q = (1.0, 0.0, 0.0, 0.0)
OBJS = {"base1": "base", "posA": "position", "posB": "position"}
O1 = State(OBJS, frozenset({Atom("on", ("base1", "posA")), Atom("clear", ("posB",))}))
O2 = State(OBJS, frozenset({Atom("on", ("base1", "posB")), Atom("clear", ("posA",))}))
PROG = Program(
    "right",
    (
        PoseKeyframe("base1", ((0, 0, 0.02), Q), {"right_s0": 0.3}),
        GripperStep(True),
        PoseKeyframe("posB", ((0, 0, 0.05), Q)),
        GripperStep(False),
    ),
)
MOVE = infer_action("move", O1, O2, T, PROG)


@pytest.fixture
def lib(tmp_path: Path):  # type: ignore[no-untyped-def]
    with Library(tmp_path / "lib.db") as l:
        l.create_domain("house")
        l.save_action("house", MOVE)
        yield l


def test_round_trip_wal_and_version(lib: Library, tmp_path: Path) -> None:
    assert lib.action("house", "MOVE") == MOVE and lib.domains() == ["house"]
    assert lib.domain("house").actions == (MOVE.schema,)
    assert lib.schema_version() == store.SCHEMA_VERSION
    assert lib._db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"


def test_each_edit_is_a_transaction_and_a_refused_edit_changes_nothing(lib: Library) -> None:
    lib.edit_action("house", "move", lambda a: E.change_type(a, "obj", "object", T))
    before = lib.action("house", "move")
    assert before.schema.parameters[0].type == "object"
    with pytest.raises(E.EditError, match="A position can't be on something else"):
        lib.edit_action("house", "move", lambda a: E.change_type(a, "obj", "position", T))

    def half_then_fail(a):  # type: ignore[no-untyped-def]
        lib._db.execute("DELETE FROM actions")  # written inside the transaction …
        raise RuntimeError("crash in the middle of an edit")

    with pytest.raises(RuntimeError):
        lib.edit_action("house", "move", half_then_fail)
    assert lib.action("house", "move") == before  # … and rolled back
    lib.save_action("house", E.copy_action(before, ["move"]))
    with pytest.raises(E.EditError, match="move-copy already exists"):
        lib.edit_action("house", "move", lambda a: E.rename_action(a, "move-copy", []))
    lib.edit_action("house", "move", lambda a: E.rename_action(a, "carry", ["move-copy"]))
    assert [a.name for a in lib.actions("house")] == ["carry", "move-copy"]
    assert lib.copy_action("house", "carry").name == "carry-copy"
    with pytest.raises(E.EditError, match="already exists"):
        lib.save_action("house", lib.action("house", "carry"))
    with pytest.raises(LibraryError, match="House already exists"):
        lib.create_domain("House")


def test_problems_plans_and_delete_cascade(lib: Library) -> None:
    p = Problem("problem1", O1, frozenset({Literal(Atom("on", ("base1", "posB")))}))
    lib.save_problem("house", p)
    assert lib.problem("house", "problem1") == p
    lib.add_plan("house", "problem1", ["(move base1 posA posB)"])
    assert lib.plans("house", "problem1") == [["(move base1 posA posB)"]]
    with pytest.raises(E.EditError, match="no goal"):
        lib.save_problem("house", Problem("empty", O1, frozenset()))
    lib.delete_domain("house")
    assert lib.domains() == [] and lib._db.execute("SELECT COUNT(*) FROM plans").fetchone()[0] == 0


def test_a_killed_process_loses_no_committed_edit(tmp_path: Path) -> None:
    db = tmp_path / "lib.db"
    with Library(db) as l:
        l.create_domain("house")
        l.save_action("house", MOVE)
    code = f"""
import os, signal
from iropro_baxter.core.library import Library
from iropro_baxter.core.actions import edits as E
from iropro_baxter.core.world import TypeHierarchy
l = Library({str(db)!r})
l.edit_action("house", "move", lambda a: E.change_type(a, "obj", "object", TypeHierarchy()))
l._db.execute("BEGIN IMMEDIATE"); l._db.execute("DELETE FROM actions")   # an edit in flight
os.kill(os.getpid(), signal.SIGKILL)
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=60)
    assert r.returncode == -9, r.stderr.decode()
    with Library(db) as l:
        assert l.action("house", "move").schema.parameters[0].type == "object"


def test_foreign_corrupt_and_newer_files_are_refused_clearly(tmp_path: Path) -> None:
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"this is not a database at all" * 100)
    with pytest.raises(LibraryError, match="not a readable SQLite database"):
        Library(junk)
    foreign = tmp_path / "foreign.db"
    c = sqlite3.connect(foreign)
    c.execute("CREATE TABLE songs (title TEXT)")
    c.commit(), c.close()
    with pytest.raises(LibraryError, match="not an iRoPro library \\(no schema_version"):
        Library(foreign)
    newer = tmp_path / "newer.db"
    Library(newer).close()
    c = sqlite3.connect(newer)
    c.execute("UPDATE schema_version SET version = 99")
    c.commit(), c.close()
    with pytest.raises(LibraryError, match="newer iropro_baxter .*schema 99"):
        Library(newer)


def test_migration_hook_runs_once_atomically(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    db = tmp_path / "old.db"
    with Library(db) as l:
        l.create_domain("house")
    v = store.SCHEMA_VERSION
    monkeypatch.setattr(store, "SCHEMA_VERSION", v + 1)

    def broken(conn):  # type: ignore[no-untyped-def]
        conn.execute("ALTER TABLE domains ADD COLUMN note TEXT")
        raise RuntimeError("migration bug")

    monkeypatch.setattr(store, "MIGRATIONS", {v: broken})
    with pytest.raises(RuntimeError, match="migration bug"):
        Library(db)
    monkeypatch.setattr(store, "MIGRATIONS", {v: lambda conn: conn.execute("ALTER TABLE domains ADD COLUMN note TEXT")})
    with Library(db) as l:
        assert l.schema_version() == v + 1 and l.domains() == ["house"]
    monkeypatch.setattr(store, "MIGRATIONS", {})
    monkeypatch.setattr(store, "SCHEMA_VERSION", v + 2)
    with pytest.raises(LibraryError, match=f"no migration from library schema {v + 1} to {v + 2}"):
        Library(db)


def test_export_import_json_and_pddl(lib: Library) -> None:
    lib.save_problem("house", Problem("problem1", O1, frozenset({Literal(Atom("on", ("base1", "posB")))})))
    doc = lib.export_json("house")
    text = json.dumps(doc)
    assert lib.import_json(text, name="house2") == "house2"
    assert lib.actions("house2") == lib.actions("house") and lib.problems("house2") == lib.problems("house")
    pddl = lib.export_pddl("house")
    assert "(:action move" in pddl and "?obj" in pddl


@pytest.mark.parametrize(
    "mutate, match",
    [
        (lambda d: d.update(format="other"), "is not an exported iRoPro domain"),
        (lambda d: d.update(version=7), "newer than this program"),
        (lambda d: d["actions"][0]["schema"].pop("parameters"), "actions\\[0\\].schema.parameters: missing"),
        (lambda d: d["actions"][0]["program"]["steps"][0].update(position=[0, "x", 0]), "steps\\[0\\].position"),
        (lambda d: d["actions"][0]["schema"]["parameters"][0].update(type="position"), "A position can't be on"),
        (lambda d: d["actions"].append(d["actions"][0]), "move already exists"),
        (lambda d: d.update(name="bad name"), "contains ' '"),
    ],
)
def test_bad_imports_change_nothing(lib: Library, mutate, match: str) -> None:  # type: ignore[no-untyped-def]
    doc = lib.export_json("house")
    doc["name"] = "other"
    mutate(doc)
    with pytest.raises((LibraryError, E.EditError), match=match):
        lib.import_json(doc)
    assert lib.domains() == ["house"] and lib.actions("house") == [MOVE]


def test_import_size_limit_and_bad_json(lib: Library) -> None:
    with pytest.raises(LibraryError, match="larger than the"):
        lib.import_json("[" * 3_000_000)
    with pytest.raises(LibraryError, match="not valid JSON"):
        lib.import_json("{nope")
