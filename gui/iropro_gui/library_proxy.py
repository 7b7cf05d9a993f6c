"""A :class:`Library` usable from every GUI thread: one SQLite connection per thread.

Why: the library is "not thread-safe: use one instance per thread", and GUI work arrives on
viser's callback pool and on the job worker. This proxy opens the same file once per thread on
first use and forwards every call there; SQLite (WAL) serialises the writers.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

from iropro_baxter.core.library.store import Library


class ThreadLocalLibrary:
    """Duck-types :class:`Library` (pass it to the Teacher and the controller)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._local = threading.local()
        self._all: list[Library] = []
        self._lock = threading.Lock()
        self._get()  # open (and create) the file now, so a bad path fails at start-up

    def _get(self) -> Library:
        lib = getattr(self._local, "lib", None)
        if lib is None:
            lib = self._local.lib = Library(self.path)
            with self._lock:
                self._all.append(lib)
        return lib

    def __getattr__(self, name: str) -> Any:
        return getattr(self._get(), name)

    def close(self) -> None:
        """Close the connections (those of other threads may refuse; they close at exit)."""
        with self._lock:
            libs, self._all = self._all, []
        for lib in libs:
            try:
                lib.close()
            except Exception:
                pass
