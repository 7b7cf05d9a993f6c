"""SQLite failures of the library in words, and the retry of an operation that met a busy file.

Why: SQLite reports a stalled writer in another program, a full disk and a read-only file system
as ``sqlite3.OperationalError`` with a terse text ("database is locked", "database or disk is
full", "attempt to write a readonly database"), and the library used to let them escape raw or,
when opening, call every one of them "not a readable SQLite database ... move this one away"
(which would have made a user throw away a good library). Here each becomes a
:class:`~iropro_baxter.core.library.store.LibraryError` that says what happened, that nothing was
changed (every operation is one transaction, rolled back) and what to do.

A busy library is waited for: SQLite's busy handler waits up to the library's ``busy_timeout``
for a lock, and the few cases in which SQLite returns "busy" without waiting (e.g. while another
connection switches the journal mode or recovers the WAL) are retried here until the same
deadline. Only the outermost operation retries: it runs in its own transaction, which was rolled
back, so running it again is safe.
"""

from __future__ import annotations

import functools
import os
import sqlite3
import time
from pathlib import Path
from typing import Any, Callable, TypeVar

# Primary result codes (https://www.sqlite.org/rescode.html).
SQLITE_PERM, SQLITE_BUSY, SQLITE_LOCKED, SQLITE_READONLY, SQLITE_IOERR = 3, 5, 6, 8, 10
SQLITE_CORRUPT, SQLITE_FULL, SQLITE_CANTOPEN, SQLITE_NOTADB = 11, 13, 14, 26

F = TypeVar("F", bound=Callable[..., Any])


def code_of(e: sqlite3.Error) -> int:
    """Primary SQLite result code of ``e`` (0 when unknown), with a fallback on the message."""
    code = getattr(e, "sqlite_errorcode", None)
    if isinstance(code, int):
        return code & 0xFF
    text = str(e).lower()
    for words, c in (
        ("locked", SQLITE_BUSY),
        ("busy", SQLITE_BUSY),
        ("readonly", SQLITE_READONLY),
        ("read-only", SQLITE_READONLY),
        ("disk is full", SQLITE_FULL),
        ("disk i/o", SQLITE_IOERR),
        ("not a database", SQLITE_NOTADB),
        ("malformed", SQLITE_CORRUPT),
        ("unable to open", SQLITE_CANTOPEN),
    ):
        if words in text:
            return c
    return 0


def is_busy(e: sqlite3.Error) -> bool:
    return code_of(e) in (SQLITE_BUSY, SQLITE_LOCKED)


def read_only_reason(path: Path) -> str | None:
    """Why ``path`` cannot be written, if the file system says so (None when it can be)."""
    folder = path.parent if str(path.parent) else Path(".")
    try:
        if os.statvfs(folder).f_flag & os.ST_RDONLY:
            return "it is on a read-only file system"
    except OSError:
        return None
    if path.exists() and not os.access(path, os.W_OK):
        return "you have no permission to write it"
    if not os.access(folder, os.W_OK):
        return "you have no permission to write in its folder"
    return None


def describe(e: sqlite3.Error, path: Path, busy_timeout: float, opening: bool = False) -> str:
    """One message for a failed library operation: what happened, nothing changed, what to do."""
    code = code_of(e)
    if code in (SQLITE_BUSY, SQLITE_LOCKED):
        return (
            f"the library {path} is busy: another program (or another iRoPro window) has been writing to it "
            f"for more than {busy_timeout:g} s; nothing was changed. Try again, or close the other program"
        )
    if code == SQLITE_FULL:
        return f"the disk holding the library {path} is full; nothing was changed. Free some disk space and try again"
    ro = read_only_reason(path)
    if code in (SQLITE_READONLY, SQLITE_PERM) or (ro and code in (SQLITE_CANTOPEN, SQLITE_IOERR)):
        return (
            f"the library {path} cannot be written ({ro or 'the file is read-only'}); nothing was changed. "
            "iRoPro saves every edit in its library: copy the file to a folder you can write, or fix its "
            "permissions"
        )
    if code == SQLITE_IOERR:
        return (
            f"the library {path} could not be read or written (disk I/O error: {e}); nothing was changed. "
            "Check the disk, or restore a backup to another disk"
        )
    if code == SQLITE_CANTOPEN:
        return (
            f"{path}: cannot open the library ({e}); choose a file you can write, in an existing folder "
            "(not a folder itself)"
        )
    if opening or code in (SQLITE_NOTADB, SQLITE_CORRUPT):
        return (
            f"{path} is not an iRoPro library: it is not a readable SQLite database ({e}). Choose another "
            "file, or move this one away to start a new library"
        )
    return f"the library {path} failed ({type(e).__name__}: {e}); nothing was changed. Try again"


def translated(method: F) -> F:
    """Decorate a public :class:`Library` method: retry while busy, then SQLite errors in words.

    A call made inside an open transaction (one operation calling another) is left alone: the
    outermost call owns the transaction, so it alone rolls back, retries and translates.
    """

    @functools.wraps(method)
    def wrapper(self: Any, *args: Any, **kw: Any) -> Any:
        from .store import LibraryError

        if self._db.in_transaction:
            return method(self, *args, **kw)
        deadline = time.monotonic() + self.busy_timeout
        delay = 0.005
        while True:
            try:
                return method(self, *args, **kw)
            except (sqlite3.ProgrammingError, sqlite3.InterfaceError):
                raise  # a bug (e.g. a closed library), not a state of the file
            except sqlite3.Error as e:
                if is_busy(e) and time.monotonic() + delay < deadline:
                    time.sleep(delay)
                    delay = min(delay * 2, 0.25)
                    continue
                raise LibraryError(describe(e, self.path, self.busy_timeout)) from None

    return wrapper  # type: ignore[return-value]
