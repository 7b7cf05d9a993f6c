"""The action library: domains → actions (program + schema), problems and plans, in SQLite.

Why SQLite and not one document per domain (iRoPro rewrote one Mongo document per edit): each
edit is one transaction (``BEGIN IMMEDIATE`` … ``COMMIT``), so a crash or a kill loses nothing
already committed and a refused edit (validation error, bad import) rolls back and leaves the
stored data exactly as it was. WAL journaling with ``synchronous=FULL`` makes a commit durable
when it returns. The schema is versioned (table ``schema_version``); :data:`MIGRATIONS` upgrades
an older file in one transaction, and a newer or foreign file is refused with a clear message.

Several programs may open one file at once: a new file's schema is created inside ``BEGIN
IMMEDIATE`` and only if no one created it first; an operation that meets another writer waits
up to ``busy_timeout`` seconds and then says "library busy" (:mod:`.sqlite_errors`, which also
puts a full disk or a read-only file system into words). A refused file is never written: every
reason to refuse it is checked before the first statement that writes (``journal_mode=WAL``
rewrites the header).
"""

from __future__ import annotations

import sqlite3
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator, Optional

from ..actions.edits import EditError, validate_action
from ..actions.program import TaughtAction
from ..domain import Domain, Problem
from ..errors import IroproInputError
from ..names import NameError_, check_name
from ..world import DEFAULT_PREDICATES, TypeHierarchy, WorldError
from . import recordings as R
from . import serialize as S
from .sqlite_errors import describe, is_busy, translated

#: 2: the ``recordings`` table (a demonstration's rosbag per action, :mod:`.recordings`).
SCHEMA_VERSION = 2
#: version v → function upgrading a connection from v to v + 1 (run inside one transaction).
MIGRATIONS: dict[int, Callable[[sqlite3.Connection], None]] = {1: R.migrate_1_to_2}

_TABLES = f"""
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
{R.RECORDINGS_TABLE};
"""


class LibraryError(IroproInputError, RuntimeError):
    """The library file or a request is unusable; the message says which and what to do."""


class Library:
    """One library file. Not thread-safe: use one instance per thread (SQLite serialises writers)."""

    def __init__(self, path: str | Path, busy_timeout: float = 10.0) -> None:
        self.path = Path(path)
        #: Seconds an operation waits for another program's write before "library busy".
        self.busy_timeout = float(busy_timeout)
        try:
            self._db = sqlite3.connect(str(self.path), isolation_level=None, timeout=self.busy_timeout)
        except sqlite3.Error as e:
            raise LibraryError(describe(e, self.path, self.busy_timeout, opening=True)) from None
        deadline = time.monotonic() + self.busy_timeout
        try:
            while True:
                try:
                    self._open()
                    break
                except sqlite3.DatabaseError as e:  # busy without waiting (another opener): try again
                    if not (is_busy(e) and time.monotonic() < deadline):
                        raise
                    time.sleep(0.01)
        except sqlite3.DatabaseError as e:
            self._db.close()
            raise LibraryError(describe(e, self.path, self.busy_timeout, opening=True)) from None
        except BaseException:
            self._db.close()
            raise

    # ------------------------------------------------------------ open / migrate
    def _tables(self) -> set[str]:
        return {r[0] for r in self._db.execute("SELECT name FROM sqlite_master WHERE type='table'")}

    def _open(self) -> None:
        db = self._db
        ok = db.execute("PRAGMA quick_check").fetchone()[0]
        if ok != "ok":
            raise LibraryError(
                f"{self.path}: the database is damaged ({ok}); restore a backup or export what can be read"
            )
        if not self._tables():
            self._create()
        # Checked before any PRAGMA that writes (journal_mode=WAL rewrites the file header), so a
        # foreign, damaged or newer file is refused without a single byte of it changed.
        tables = self._tables()
        if "schema_version" not in tables:
            shown = sorted(tables)[:10]
            raise LibraryError(
                f"{self.path} is an SQLite database but not an iRoPro library (no schema_version "
                f"table; it has {shown}). Choose another file"
            )
        version = self._stored_version()
        if version > SCHEMA_VERSION:
            raise LibraryError(
                f"{self.path} was written by a newer iropro_baxter (library schema {version}, "
                f"this program knows up to {SCHEMA_VERSION}); upgrade iropro_baxter"
            )
        missing = [v for v in range(version, SCHEMA_VERSION) if v not in MIGRATIONS]
        if missing:
            raise LibraryError(
                f"{self.path}: no migration from library schema {missing[0]} to {missing[0] + 1}, "
                f"so schema {version} cannot be upgraded; the file is damaged or was not written by "
                "iRoPro. Choose another file, or restore a backup"
            )
        self._pragmas()
        if version < SCHEMA_VERSION:
            self._migrate(version)

    def _create(self) -> None:
        """Create the schema of a new (empty) file, unless another program has just done so.

        ``BEGIN IMMEDIATE`` makes creators take turns; the second finds the tables and leaves them
        (before, it found "table schema_version already exists" and called the file foreign).
        """
        self._pragmas()
        with self.transaction() as db:
            if self._tables():
                return
            for stmt in filter(str.strip, _TABLES.split(";")):
                db.execute(stmt)
            db.execute("INSERT INTO schema_version VALUES (?)", (SCHEMA_VERSION,))

    def _stored_version(self) -> int:
        """The one version number in ``schema_version``, or a refusal naming what is there instead."""
        rows = self._db.execute("SELECT version FROM schema_version LIMIT 2").fetchall()
        value = rows[0][0] if len(rows) == 1 else None
        if not isinstance(value, int) or isinstance(value, bool) or value < 0:
            found = f"{len(rows)} rows" if len(rows) != 1 else f"{value!r}"[:40]
            raise LibraryError(
                f"{self.path}: its schema_version table holds {found} instead of one version number; "
                "the file is damaged or was not written by iRoPro. Choose another file, or restore a "
                "backup"
            )
        return value

    def _pragmas(self) -> None:
        """WAL with synchronous=FULL (a commit is durable when it returns) and foreign keys."""
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=FULL")
        self._db.execute("PRAGMA foreign_keys=ON")

    def _migrate(self, version: int) -> None:
        with self.transaction():
            for v in range(version, SCHEMA_VERSION):
                step = MIGRATIONS.get(v)
                if step is None:
                    raise LibraryError(f"{self.path}: no migration from library schema {v} to {v + 1}")
                step(self._db)
            self._db.execute("UPDATE schema_version SET version = ?", (SCHEMA_VERSION,))

    @translated
    def schema_version(self) -> int:
        return self._stored_version()

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> Library:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    @contextmanager
    def transaction(self) -> Iterator[sqlite3.Connection]:
        """One atomic unit: committed on success, rolled back on any exception (which propagates)."""
        if self._db.in_transaction:  # nested: part of the outer unit
            yield self._db
            return
        self._db.execute("BEGIN IMMEDIATE")
        try:
            yield self._db
            self._db.execute("COMMIT")
        except BaseException:
            # SQLite may already have rolled back (a full disk, an I/O error): then ROLLBACK would
            # fail and hide the error that matters.
            if self._db.in_transaction:
                try:
                    self._db.execute("ROLLBACK")
                except sqlite3.Error:
                    pass
            raise

    # ------------------------------------------------------------------ domains
    def _domain_id(self, name: str) -> int:
        row = self._db.execute("SELECT id FROM domains WHERE name = ?", (name,)).fetchone()
        if row is None:
            raise LibraryError(f"no domain {name!r}; domains: {self.domains()}")
        return int(row[0])

    @translated
    def domains(self) -> list[str]:
        return [r[0] for r in self._db.execute("SELECT name FROM domains ORDER BY name COLLATE NOCASE")]

    @translated
    def create_domain(
        self, name: str, types: Optional[TypeHierarchy] = None, predicates: Optional[dict] = None
    ) -> None:
        _named(name, "domain name")
        types = types or TypeHierarchy()
        _check_predicates(predicates or DEFAULT_PREDICATES, types)
        with self.transaction() as db:
            if db.execute("SELECT 1 FROM domains WHERE name = ?", (name,)).fetchone():
                raise LibraryError(f"{name} already exists. Please choose a different name.")
            db.execute(
                "INSERT INTO domains (name, types, predicates, updated) VALUES (?, ?, ?, ?)",
                (
                    name,
                    S.dumps(S.types_json(types)),
                    S.dumps(S.predicates_json(predicates or DEFAULT_PREDICATES)),
                    time.time(),
                ),
            )

    @translated
    def delete_domain(self, name: str) -> None:
        with self.transaction() as db:
            db.execute("DELETE FROM domains WHERE id = ?", (self._domain_id(name),))

    @translated
    def domain(self, name: str) -> Domain:
        """The domain with the schemas of its actions (what the planner needs)."""
        row = self._db.execute("SELECT name, types, predicates FROM domains WHERE name = ?", (name,)).fetchone()
        if row is None:
            raise LibraryError(f"no domain {name!r}; domains: {self.domains()}")
        return Domain(
            row[0],
            S.types_from(_json(row[1]), "types"),
            S.predicates_from(_json(row[2]), "predicates"),
            tuple(a.schema for a in self.actions(name)),
        )

    # ------------------------------------------------------------------ actions
    @translated
    def actions(self, domain: str) -> list[TaughtAction]:
        rows = self._db.execute(
            "SELECT schema, program FROM actions WHERE domain_id = ? ORDER BY id", (self._domain_id(domain),)
        )
        return [_action(r) for r in rows]

    @translated
    def action(self, domain: str, name: str) -> TaughtAction:
        row = self._db.execute(
            "SELECT schema, program FROM actions WHERE domain_id = ? AND name = ?", (self._domain_id(domain), name)
        ).fetchone()
        if row is None:
            raise LibraryError(
                f"domain {domain!r} has no action {name!r}; actions: {[a.name for a in self.actions(domain)]}"
            )
        return _action(row)

    @translated
    def save_action(self, domain: str, action: TaughtAction, replace: bool = False) -> TaughtAction:
        """Store a new action (or overwrite one of the same name with ``replace``), validated first."""
        with self.transaction() as db:
            did = self._domain_id(domain)
            validate_action(action, self.domain(domain).types, self.domain(domain).predicates)
            exists = db.execute(
                "SELECT id FROM actions WHERE domain_id = ? AND name = ?", (did, action.name)
            ).fetchone()
            if exists and not replace:
                raise EditError(f"{action.name} already exists. Please choose a different name.")
            args = (S.dumps(S.schema_json(action.schema)), S.dumps(S.program_json(action.program)), time.time())
            if exists:
                db.execute("UPDATE actions SET schema = ?, program = ?, updated = ? WHERE id = ?", args + (exists[0],))
            else:
                db.execute(
                    "INSERT INTO actions (domain_id, name, schema, program, updated) VALUES (?, ?, ?, ?, ?)",
                    (did, action.name) + args,
                )
        return action

    @translated
    def edit_action(self, domain: str, name: str, edit: Callable[[TaughtAction], TaughtAction]) -> TaughtAction:
        """Apply one edit (e.g. ``lambda a: edits.change_type(a, 'obj', 'object', types)``) atomically.

        The edited action is validated again here; on any error nothing is written.
        """
        with self.transaction() as db:
            old = self.action(domain, name)
            new = edit(old)
            d = self.domain(domain)
            validate_action(new, d.types, d.predicates)
            did = self._domain_id(domain)
            if (
                new.name.lower() != old.name.lower()
                and db.execute("SELECT 1 FROM actions WHERE domain_id = ? AND name = ?", (did, new.name)).fetchone()
            ):
                raise EditError(f"{new.name} already exists. Please choose a different name.")
            db.execute(
                "UPDATE actions SET name = ?, schema = ?, program = ?, updated = ? WHERE domain_id = ? AND name = ?",
                (
                    new.name,
                    S.dumps(S.schema_json(new.schema)),
                    S.dumps(S.program_json(new.program)),
                    time.time(),
                    did,
                    old.name,
                ),
            )
        return new

    @translated
    def copy_action(self, domain: str, name: str) -> TaughtAction:
        from ..actions.edits import copy_action

        with self.transaction():
            new = copy_action(self.action(domain, name), [a.name for a in self.actions(domain)])
            return self.save_action(domain, new)

    @translated
    def delete_action(self, domain: str, name: str) -> None:
        with self.transaction() as db:
            cur = db.execute("DELETE FROM actions WHERE domain_id = ? AND name = ?", (self._domain_id(domain), name))
            if cur.rowcount == 0:
                raise LibraryError(f"domain {domain!r} has no action {name!r}")

    # ------------------------------------------------------- recordings (rosbags)
    @property
    def recordings_dir(self) -> Path:
        """Where the demonstrations' bags of this library go (``<stem>.bags/`` beside the file)."""
        return R.recordings_dir(self.path)

    @translated
    def add_recording(self, domain: str, action: str, path: str | Path) -> None:
        """Attach the recording at ``path`` (a demonstration's bag) to an action; it stays attached
        through renames and edits (README "Recording every demonstration")."""
        with self.transaction() as db:
            row = db.execute(
                "SELECT id FROM actions WHERE domain_id = ? AND name = ?", (self._domain_id(domain), action)
            ).fetchone()
            if row is None:
                raise LibraryError(f"domain {domain!r} has no action {action!r}; record a demonstration first")
            db.execute(
                "INSERT INTO recordings (action_id, path, created) VALUES (?, ?, ?)",
                (row[0], R.stored_path(self.path, Path(path)), time.time()),
            )

    @translated
    def recordings(self, domain: str, action: str) -> list[Path]:
        """The action's recordings as absolute paths, oldest first (none for an action taught before
        recordings existed, or copied)."""
        self.action(domain, action)  # a clear error for a wrong name
        rows = self._db.execute(
            "SELECT r.path FROM recordings r JOIN actions a ON a.id = r.action_id"
            " WHERE a.domain_id = ? AND a.name = ? ORDER BY r.id",
            (self._domain_id(domain), action),
        )
        return [R.resolved_path(self.path, r[0]) for r in rows]

    # ----------------------------------------------------------- problems, plans
    @translated
    def save_problem(self, domain: str, problem: Problem, replace: bool = True) -> None:
        with self.transaction() as db:
            did = self._domain_id(domain)
            try:
                problem.validate(self.domain(domain))
            except (WorldError, NameError_) as e:
                raise EditError(str(e)) from None
            row = db.execute("SELECT id FROM problems WHERE domain_id = ? AND name = ?", (did, problem.name)).fetchone()
            data = S.dumps(S.problem_json(problem))
            if row and not replace:
                raise EditError(f"{problem.name} already exists. Please choose a different name.")
            if row:
                db.execute("UPDATE problems SET data = ?, updated = ? WHERE id = ?", (data, time.time(), row[0]))
            else:
                db.execute(
                    "INSERT INTO problems (domain_id, name, data, updated) VALUES (?, ?, ?, ?)",
                    (did, problem.name, data, time.time()),
                )

    @translated
    def problems(self, domain: str) -> list[Problem]:
        rows = self._db.execute("SELECT data FROM problems WHERE domain_id = ? ORDER BY id", (self._domain_id(domain),))
        return [S.problem_from(_json(r[0]), "problem") for r in rows]

    @translated
    def problem(self, domain: str, name: str) -> Problem:
        for p in self.problems(domain):
            if p.name.lower() == name.lower():
                return p
        raise LibraryError(f"domain {domain!r} has no problem {name!r}")

    @translated
    def delete_problem(self, domain: str, name: str) -> None:
        with self.transaction() as db:
            db.execute("DELETE FROM problems WHERE domain_id = ? AND name = ?", (self._domain_id(domain), name))

    def _problem_id(self, domain: str, name: str) -> int:
        row = self._db.execute(
            "SELECT id FROM problems WHERE domain_id = ? AND name = ?", (self._domain_id(domain), name)
        ).fetchone()
        if row is None:
            raise LibraryError(f"domain {domain!r} has no problem {name!r}")
        return int(row[0])

    @translated
    def add_plan(self, domain: str, problem: str, steps: list[str]) -> int:
        """Store a plan: its steps as PDDL text, e.g. ``["(move base1 posa posb)"]``."""
        if not all(isinstance(s, str) for s in steps):
            raise LibraryError("plan steps must be text such as '(move obj1 posA posB)'")
        with self.transaction() as db:
            cur = db.execute(
                "INSERT INTO plans (problem_id, steps, created) VALUES (?, ?, ?)",
                (self._problem_id(domain, problem), S.dumps(list(steps)), time.time()),
            )
            return int(cur.lastrowid or 0)

    @translated
    def plans(self, domain: str, problem: str) -> list[list[str]]:
        rows = self._db.execute(
            "SELECT steps FROM plans WHERE problem_id = ? ORDER BY id", (self._problem_id(domain, problem),)
        )
        return [list(_json(r[0])) for r in rows]

    # ----------------------------------------------------------- export / import
    @translated
    def export_json(self, domain: str) -> dict[str, Any]:
        from .exchange import export_domain

        return export_domain(self, domain)

    @translated
    def import_json(self, doc: Any, name: Optional[str] = None) -> str:
        from .exchange import import_domain

        return import_domain(self, doc, name)

    @translated
    def export_pddl(self, domain: str) -> str:
        from .exchange import domain_pddl

        return domain_pddl(self.domain(domain))


def _named(name: str, field: str) -> str:
    try:
        return check_name(name, field)
    except NameError_ as e:
        raise EditError(str(e)) from None


def _check_predicates(predicates: dict, types: TypeHierarchy) -> None:
    """Predicate names reach PDDL text and argument types must exist: check both (imports)."""
    for n, sig in predicates.items():
        _named(n, f"predicates[{n!r}]")
        for i, t in enumerate(sig.arg_types):
            if t not in types.parents:
                raise EditError(
                    f"predicates[{n!r}] argument {i + 1}: {t!r} is not a type; use one of {sorted(types.parents)}"
                )


def _json(text: str) -> Any:
    try:
        return S.loads_limited(text, "stored row")
    except S.FormatError as e:
        raise LibraryError(f"the library holds a damaged row: {e}") from None


def _action(row: tuple[str, str]) -> TaughtAction:
    return TaughtAction(S.schema_from(_json(row[0]), "schema"), S.program_from(_json(row[1]), "program"))


__all__ = ["Library", "LibraryError", "SCHEMA_VERSION", "MIGRATIONS"]
