"""Persistent action library (SQLite): domains → actions (program + schema), problems, plans."""

from .serialize import FormatError
from .store import MIGRATIONS, SCHEMA_VERSION, Library, LibraryError

__all__ = ["Library", "LibraryError", "FormatError", "SCHEMA_VERSION", "MIGRATIONS"]
