"""The library under faults (issue 17, item 7): busy, full, read-only, racing and malformed files.

Each test checks the message (what happened, that nothing changed, what to do) and that nothing
changed: the export of every domain is identical, and a refused file keeps every byte. The
simulated faults run everywhere (a writer holding the lock, ``max_page_count`` for a full disk,
``mode=ro`` for a read-only file); the real ones (a full and a read-only tmpfs) need a private
mount namespace and are skipped where ``unshare -m`` is not permitted.
"""

from __future__ import annotations

import dataclasses
import shutil
import sqlite3
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import badkit as K
import pytest

from iropro_baxter.core.library import Library, LibraryError, store


def _filled(path: Path) -> Library:
    return K.fill(Library(path))


def test_a_stalled_writer_gives_library_busy_then_the_edit_works(tmp_path: Path) -> None:
    path = tmp_path / "lib.db"
    with _filled(path) as lib:
        before = K.snapshot(lib)
    other = sqlite3.connect(path, isolation_level=None)
    other.execute("BEGIN IMMEDIATE")  # another program in the middle of a long write
    lib = Library(path, busy_timeout=0.3)
    t0 = time.monotonic()
    msg = K.raises_saying(
        LibraryError, lambda: lib.create_domain("garden"), "is busy", "nothing was changed", "try again"
    )
    assert time.monotonic() - t0 < 3.0 and "\n" not in msg
    other.execute("ROLLBACK")
    assert K.snapshot(lib) == before
    lib.create_domain("garden")  # the writer is gone: the same edit now works
    assert lib.domains() == ["garden", "house"]
    lib.close()
    other.close()


def test_four_writers_never_see_a_raw_lock_error(tmp_path: Path) -> None:
    path = tmp_path / "lib.db"
    _filled(path).close()
    errors: list[str] = []

    def writer(k: int) -> None:
        with Library(path) as lib:
            for i in range(30):
                try:
                    name = f"w{k}p{i}"
                    lib.save_problem("house", dataclasses.replace(K.PROBLEM, name=name))
                    lib.add_plan("house", name, ["(move-base base1 posa posm)"])
                    lib.problems("house")
                except Exception as e:  # noqa: BLE001 - any failure is the finding
                    errors.append(f"{type(e).__name__}: {e}")

    threads = [threading.Thread(target=writer, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    with Library(path) as lib:
        assert len(lib.problems("house")) == 1 + 4 * 30


def test_concurrent_opens_of_a_new_file_all_succeed(tmp_path: Path) -> None:
    """Before: 11 of 80 were told the new file was "not an iRoPro library" (a lost creation race)."""
    path = tmp_path / "new.db"
    n = 32
    barrier, errors = threading.Barrier(n), []

    def opener() -> None:
        barrier.wait()
        try:
            with Library(path) as lib:
                assert lib.schema_version() == store.SCHEMA_VERSION
        except Exception as e:  # noqa: BLE001
            errors.append(f"{type(e).__name__}: {e}")

    threads = [threading.Thread(target=opener) for _ in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    with Library(path) as lib:
        assert lib._db.execute("SELECT COUNT(*) FROM schema_version").fetchone()[0] == 1


def test_a_full_disk_is_said_in_words_and_changes_nothing(tmp_path: Path) -> None:
    with _filled(tmp_path / "lib.db") as lib:
        pages = lib._db.execute("PRAGMA page_count").fetchone()[0]
        lib._db.execute(f"PRAGMA max_page_count = {pages + 4}")  # the disk fills after a few pages
        doc = lib.export_json("house")
        for i in range(200):
            before = K.snapshot(lib)
            try:
                lib.import_json(dict(doc, name=f"c{i}"))
            except LibraryError as e:
                K.assert_says(str(e), "disk", "is full", "nothing was changed", "free some disk space")
                break
        else:
            pytest.fail("the disk never filled")
        assert K.snapshot(lib) == before and f"c{i}" not in lib.domains()
        lib._db.execute("PRAGMA max_page_count = 1073741823")
        lib.import_json(dict(doc, name=f"c{i}"))  # usable again once there is room


def test_a_read_only_file_is_said_in_words_and_keeps_every_byte(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "lib.db"
    _filled(path).close()
    data = path.read_bytes()
    real = sqlite3.connect
    monkeypatch.setattr(
        store.sqlite3, "connect", lambda p, **kw: real(f"file:{p}?mode=ro", uri=True, **kw)
    )  # as a read-only mount opens it
    with Library(path) as lib:
        before = K.snapshot(lib)  # reading works
        msg = K.raises_saying(
            LibraryError,
            lambda: lib.create_domain("garden"),
            "cannot be written",
            "nothing was changed",
            "copy the file to a folder you can write",
        )
        assert "not a readable sqlite" not in msg.lower()
        assert K.snapshot(lib) == before
    assert path.read_bytes() == data


def _sqlite_file(path: Path, *statements: str) -> Path:
    c = sqlite3.connect(path)
    for s in statements:
        c.execute(s)
    c.commit()
    c.close()
    return path


REFUSED = [
    pytest.param(
        ("CREATE TABLE schema_version (version)", "INSERT INTO schema_version VALUES ('abc')"),
        ["schema_version", "'abc'", "instead of one version number", "choose another file"],
        id="schema-version-text",
    ),
    pytest.param(
        ("CREATE TABLE schema_version (version)", "INSERT INTO schema_version VALUES (NULL)"),
        ["schema_version", "None", "choose another file"],
        id="schema-version-null",
    ),
    pytest.param(
        ("CREATE TABLE schema_version (version)", "INSERT INTO schema_version VALUES (1.5)"),
        ["schema_version", "1.5"],
        id="schema-version-fraction",
    ),
    pytest.param(("CREATE TABLE schema_version (version)",), ["schema_version", "0 rows"], id="schema-version-empty"),
    pytest.param(
        ("CREATE TABLE schema_version (version)", "INSERT INTO schema_version VALUES (1), (1)"),
        ["schema_version", "2 rows"],
        id="schema-version-two-rows",
    ),
    pytest.param(
        ("CREATE TABLE schema_version (version)", "INSERT INTO schema_version VALUES (0)"),
        ["no migration from library schema 0", "choose another file"],
        id="schema-version-zero",
    ),
    pytest.param(
        ("CREATE TABLE schema_version (version)", "INSERT INTO schema_version VALUES (-3)"),
        ["schema_version", "-3"],
        id="schema-version-negative",
    ),
    pytest.param(("CREATE TABLE songs (title)",), ["not an iropro library", "songs"], id="foreign-database"),
    pytest.param(
        ("CREATE TABLE schema_version (version)", "INSERT INTO schema_version VALUES (99)"),
        ["newer iropro_baxter", "upgrade"],
        id="newer-schema",
    ),
]


@pytest.mark.parametrize("statements,words", REFUSED)
def test_a_refused_file_is_never_written(tmp_path: Path, statements: tuple[str, ...], words: list[str]) -> None:
    """Before, a version 0 or -3 file got its header rewritten (journal_mode=WAL) and then was refused,
    and a malformed version raised ValueError/TypeError."""
    path = _sqlite_file(tmp_path / "other.db", *statements)
    data = path.read_bytes()
    K.raises_saying(LibraryError, lambda: Library(path), *words)
    assert path.read_bytes() == data
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other.db"]  # no -wal/-shm left behind either


_REAL_FS = r'''
import subprocess, sys
from pathlib import Path
from iropro_baxter.core.library import Library, LibraryError
sys.path.insert(0, sys.argv[2])
import badkit as K
d = Path(sys.argv[1]); p = d / "lib.db"
lib = K.fill(Library(p)); before = K.snapshot(lib)
doc = lib.export_json("house")
try:
    for i in range(10000):
        lib.import_json(dict(doc, name=f"c{i}"))
    print("NEVER FULL")
except LibraryError as e:
    print("FULL", e)
lib.close()
subprocess.run(["mount", "-o", "remount,ro", str(d)], check=True)
try:
    Library(p).create_domain("garden")
    print("WROTE ON A READ-ONLY FILE SYSTEM")
except LibraryError as e:
    print("RO", e)
'''


def test_real_full_and_read_only_file_systems(tmp_path: Path) -> None:
    if (
        shutil.which("unshare") is None
        or subprocess.run(
            ["unshare", "-m", "sh", "-c", f"mount -t tmpfs -o size=64k tmpfs {tmp_path}"], capture_output=True
        ).returncode
        != 0
    ):
        pytest.skip("needs a private mount namespace (unshare -m and mount, as root)")
    script = tmp_path / "faults.py"
    script.write_text(textwrap.dedent(_REAL_FS))
    fs = tmp_path / "fs"
    fs.mkdir()
    r = subprocess.run(
        [
            "unshare",
            "-m",
            "sh",
            "-c",
            f"mount -t tmpfs -o size=256k tmpfs {fs} && exec {sys.executable} {script} {fs} {Path(__file__).parent}",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-2000:]
    full = next(line for line in out.splitlines() if line.startswith("FULL"))
    K.assert_says(full, "is full", "nothing was changed", "free some disk space")
    ro = next(line for line in out.splitlines() if line.startswith("RO"))
    K.assert_says(ro, "cannot be written", "read-only file system", "copy the file")
