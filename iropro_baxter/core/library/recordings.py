"""Where the recording of a demonstration (a rosbag) lives and how the library refers to it.

Why a table and not a field of the action: an action keeps its row id through renames, type
changes and other edits, so a recording stays attached to it whatever the user edits; a copy
(a new row) starts without one, and deleting the action drops its rows (``ON DELETE CASCADE``).
An action may have several recordings (one per demonstration saved under that row; today the
Teacher makes one), listed oldest first.

Why next to the library: a bag is what a researcher copies along with the library to reproduce a
study. The files go into ``<library stem>.bags/`` beside the library file, and the table keeps
their path relative to the library's folder, so the pair can be moved together. A recording made
elsewhere (an absolute path outside that folder) is kept as given.

This module writes no bag (the core has no ROS): the ROS-side recorder
(:class:`iropro_baxter.robot.demo_bag.BagRecorder`, behind
:class:`iropro_baxter.core.ports.DemoRecorder`) does, at the path :func:`new_recording_path` gives.
"""

from __future__ import annotations

import re
import sqlite3
import time
from pathlib import Path

#: Created by new files (schema 2) and by the migration from schema 1.
RECORDINGS_TABLE = (
    "CREATE TABLE recordings (id INTEGER PRIMARY KEY,"
    " action_id INTEGER NOT NULL REFERENCES actions(id) ON DELETE CASCADE,"
    " path TEXT NOT NULL, created REAL NOT NULL)"
)


def migrate_1_to_2(db: sqlite3.Connection) -> None:
    """Schema 1 → 2: the recordings table (old libraries load with no recordings)."""
    db.execute(RECORDINGS_TABLE)


def recordings_dir(library_path: Path) -> Path:
    """The folder of a library's bags: ``library.db`` → ``library.bags/`` beside it."""
    return library_path.with_name(library_path.stem + ".bags")


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "_", name)[:60] or "x"


def new_recording_path(library_path: Path, domain: str, action: str, when: float | None = None) -> Path:
    """A fresh bag path for one demonstration: ``<dir>/<domain>__<action>__<UTC time>.bag``
    (``_2``, ``_3`` ... appended when that name is taken)."""
    stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime(time.time() if when is None else when))
    base = recordings_dir(library_path) / f"{_safe(domain)}__{_safe(action)}__{stamp}"
    path, k = base.with_suffix(".bag"), 1
    while path.exists():
        k += 1
        path = base.with_name(f"{base.name}_{k}.bag")
    return path


def stored_path(library_path: Path, path: Path) -> str:
    """What the table keeps: the path relative to the library's folder when it is inside it."""
    folder = library_path.resolve().parent
    p = Path(path).resolve()
    try:
        return p.relative_to(folder).as_posix()
    except ValueError:
        return str(p)


def resolved_path(library_path: Path, stored: str) -> Path:
    """The absolute path of a stored (relative or absolute) recording path."""
    p = Path(stored)
    return p if p.is_absolute() else library_path.resolve().parent / p


__all__ = [
    "RECORDINGS_TABLE",
    "migrate_1_to_2",
    "recordings_dir",
    "new_recording_path",
    "stored_path",
    "resolved_path",
]
