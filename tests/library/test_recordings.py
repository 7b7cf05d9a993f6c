"""Recordings (a demonstration's rosbag) in the library: schema 1 files load and gain the table,
a recording follows its action through a rename, a copy has none, a delete drops the row, paths
are kept relative to the library's folder (the pair can be moved together)."""

from __future__ import annotations

import shutil
import sqlite3
from pathlib import Path

import pytest

from iropro_baxter.core.actions import edits as E
from iropro_baxter.core.actions.inference import infer_action
from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program
from iropro_baxter.core.library import Library, LibraryError, store
from iropro_baxter.core.library.recordings import new_recording_path, recordings_dir
from iropro_baxter.core.world import Atom, State, TypeHierarchy

T = TypeHierarchy()
OBJS = {"base1": "base", "posA": "position", "posB": "position"}
PROG = Program(
    "right",
    (
        PoseKeyframe("base1", ((0, 0, 0.02), (1.0, 0.0, 0.0, 0.0))),
        GripperStep(True),
        PoseKeyframe("posB", ((0, 0, 0.05), (1.0, 0.0, 0.0, 0.0))),
        GripperStep(False),
    ),
)
MOVE = infer_action(
    "move",
    State(OBJS, frozenset({Atom("on", ("base1", "posA")), Atom("clear", ("posB",))})),
    State(OBJS, frozenset({Atom("on", ("base1", "posB")), Atom("clear", ("posA",))})),
    T,
    PROG,
)

#: The schema 1 tables exactly as iropro_baxter wrote them before recordings existed.
V1 = """
CREATE TABLE schema_version (version INTEGER NOT NULL);
CREATE TABLE domains (id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE COLLATE NOCASE,
                      types TEXT NOT NULL, predicates TEXT NOT NULL, updated REAL NOT NULL);
CREATE TABLE actions (id INTEGER PRIMARY KEY,
                      domain_id INTEGER NOT NULL REFERENCES domains(id) ON DELETE CASCADE,
                      name TEXT NOT NULL COLLATE NOCASE, schema TEXT NOT NULL, program TEXT NOT NULL,
                      updated REAL NOT NULL, UNIQUE (domain_id, name));
CREATE TABLE problems (id INTEGER PRIMARY KEY,
                       domain_id INTEGER NOT NULL REFERENCES domains(id) ON DELETE CASCADE,
                       name TEXT NOT NULL COLLATE NOCASE, data TEXT NOT NULL, updated REAL NOT NULL,
                       UNIQUE (domain_id, name));
CREATE TABLE plans (id INTEGER PRIMARY KEY,
                    problem_id INTEGER NOT NULL REFERENCES problems(id) ON DELETE CASCADE,
                    steps TEXT NOT NULL, created REAL NOT NULL);
INSERT INTO schema_version VALUES (1);
"""


def _v1_library(path: Path) -> None:
    """A schema 1 file with one domain and one action, written as the old code did."""
    with Library(path) as lib:  # today's rows, then the recordings table taken away again
        lib.create_domain("house")
        lib.save_action("house", MOVE)
        rows = lib._db.execute("SELECT * FROM domains").fetchall(), lib._db.execute("SELECT * FROM actions").fetchall()
    path.unlink()
    db = sqlite3.connect(path)
    db.executescript(V1)
    db.executemany("INSERT INTO domains VALUES (?, ?, ?, ?, ?)", rows[0])
    db.executemany("INSERT INTO actions VALUES (?, ?, ?, ?, ?, ?)", rows[1])
    db.commit()
    db.close()


def test_a_schema_1_library_loads_and_gains_recordings(tmp_path: Path) -> None:
    path = tmp_path / "old.db"
    _v1_library(path)
    with Library(path) as lib:
        assert lib.schema_version() == store.SCHEMA_VERSION == 2
        assert lib.action("house", "move") == MOVE and lib.recordings("house", "move") == []
        bag = new_recording_path(lib.path, "house", "move", when=0.0)
        assert bag.parent == tmp_path / "old.bags" and bag.name == "house__move__19700101T000000Z.bag"
        lib.add_recording("house", "move", bag)
        assert lib.recordings("house", "move") == [bag.resolve()]
    assert sqlite3.connect(path).execute("SELECT path FROM recordings").fetchall() == [("old.bags/" + bag.name,)]


def test_a_recording_follows_renames_not_copies_and_goes_with_the_action(tmp_path: Path) -> None:
    with Library(tmp_path / "lib.db") as lib:
        lib.create_domain("house")
        lib.save_action("house", MOVE)
        first = new_recording_path(lib.path, "house", "move", when=100.0)
        first.parent.mkdir(parents=True)
        first.write_bytes(b"x")
        second = new_recording_path(lib.path, "house", "move", when=100.0)  # the same second: a new name
        assert second.name.endswith("_2.bag") and second != first
        lib.add_recording("house", "move", first)
        lib.add_recording("house", "move", "/elsewhere/demo.bag")  # outside the folder: kept absolute
        lib.edit_action("house", "move", lambda a: E.rename_action(a, "move-base", []))
        lib.edit_action("house", "move-base", lambda a: E.change_type(a, "obj", "object", T))
        assert lib.recordings("house", "move-base") == [first.resolve(), Path("/elsewhere/demo.bag")]
        copy = lib.copy_action("house", "move-base")
        assert lib.recordings("house", copy.name) == []
        lib.delete_action("house", "move-base")
        assert lib._db.execute("SELECT COUNT(*) FROM recordings").fetchone()[0] == 0
        with pytest.raises(LibraryError, match="no action 'nope'; record a demonstration first"):
            lib.add_recording("house", "nope", first)
        with pytest.raises(LibraryError, match="no action 'nope'"):
            lib.recordings("house", "nope")


def test_library_and_bags_move_together(tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    with Library(tmp_path / "a" / "lib.db") as lib:
        lib.create_domain("house")
        lib.save_action("house", MOVE)
        bag = new_recording_path(lib.path, "house", "move")
        bag.parent.mkdir()
        bag.write_bytes(b"bag")
        lib.add_recording("house", "move", bag)
        assert recordings_dir(lib.path) == lib.recordings_dir == tmp_path / "a" / "lib.bags"
    shutil.move(str(tmp_path / "a"), str(tmp_path / "b"))
    with Library(tmp_path / "b" / "lib.db") as lib:
        (moved,) = lib.recordings("house", "move")
        assert moved == (tmp_path / "b" / "lib.bags" / bag.name).resolve() and moved.read_bytes() == b"bag"
