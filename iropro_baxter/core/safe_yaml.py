"""Reading a hand-written text file and its YAML with bounded cost and one-line errors.

Why not ``Path.read_text`` and ``yaml.safe_load``: "safe" there only means "constructs no Python
objects". It still follows aliases (a 349-byte alias bomb expanded for 26 s into 0.5 GB), recurses
once per nesting level (2,000 nested ``[`` raised RecursionError), turns a 5,000-digit number into
ValueError, and reports errors over several lines; ``read_text`` blocks on a FIFO, reads
``/dev/zero`` until memory runs out, and raises UnicodeDecodeError on a latin-1 byte. Here:

* :func:`read_text` reads regular files only, at most ``max_bytes``, as UTF-8;
* :func:`load_yaml` refuses aliases and anchors, nesting deeper than :data:`MAX_DEPTH` and more
  than :data:`MAX_NODES` values, and reads ``1e308`` as a number (YAML 1.2; PyYAML's YAML 1.1
  wants ``1.0e+308`` and reads ``1e308`` as text).

Both raise :class:`InputFileError` with one line that says where and how to fix it.
"""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path
from typing import Any

import yaml

from .errors import IroproInputError

MAX_DEPTH = 50
MAX_NODES = 50_000
#: YAML 1.2 floats that YAML 1.1 reads as text: an exponent without a dot or without a sign.
_FLOAT_12 = re.compile(r"\A[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+\Z")


class InputFileError(IroproInputError, ValueError):
    """A file cannot be read or is not valid YAML; the message says where and what to do."""


def _kind(mode: int) -> str:
    for test, name in (
        (stat.S_ISFIFO, "a FIFO (named pipe)"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a regular file"


def read_text(path: Path, max_bytes: int, what: str = "file", missing_hint: str = "check the path") -> str:
    """The UTF-8 text of the regular file ``path`` (at most ``max_bytes`` bytes)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise InputFileError(f"{path}: no such {what}; {missing_hint}") from None
    except OSError as e:
        raise InputFileError(f"{path}: cannot read it ({e.strerror}); check the path and its permissions") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputFileError(f"{path}: is a folder; give a {what} (e.g. {path}/*.yaml)")
    if not stat.S_ISREG(st.st_mode):
        raise InputFileError(f"{path}: is {_kind(st.st_mode)}, not a regular file; give a {what}")
    if st.st_size > max_bytes:
        raise InputFileError(f"{path}: {st.st_size} bytes; a {what} may be at most {max_bytes} bytes")
    try:  # O_NONBLOCK: a FIFO put in its place since the stat must not block the open
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as e:
        raise InputFileError(f"{path}: cannot read it ({e.strerror}); check its permissions") from None
    with os.fdopen(fd, "rb") as f:
        if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
            raise InputFileError(f"{path}: is not a regular file; give a {what}")
        data = f.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise InputFileError(f"{path}: more than {max_bytes} bytes; a {what} may be at most {max_bytes} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[: e.start].count(b"\n") + 1
        raise InputFileError(
            f"{path}: byte 0x{data[e.start]:02x} at line {line} is not UTF-8; save the file as "
            "UTF-8 (or write the character as plain ASCII)"
        ) from None
    return text[1:] if text.startswith("\ufeff") else text


class _Refused(yaml.composer.ComposerError):
    """A document this loader will not build (alias, anchor, too deep, too big)."""


class _BoundedLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that counts what it composes and refuses aliases and anchors."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0
        self._nodes = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None):
            sign = "*" if isinstance(event, yaml.AliasEvent) else "&"
            raise _Refused(
                None,
                None,
                f"YAML anchors and aliases ({sign}{str(event.anchor)[:20]}) are not allowed; "
                "write each value out in full",
                event.start_mark,
            )
        self._depth += 1
        self._nodes += 1
        if self._depth > MAX_DEPTH:
            raise _Refused(
                None,
                None,
                f"nested more than {MAX_DEPTH} levels deep; a scenario or scene needs far fewer",
                event.start_mark,
            )
        if self._nodes > MAX_NODES:
            raise _Refused(None, None, f"more than {MAX_NODES} values; split the file", event.start_mark)
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_bounded_int(self, node: Any) -> Any:
        try:
            return self.construct_yaml_int(node)
        except ValueError:  # more digits than int() converts (sys.get_int_max_str_digits)
            raise yaml.constructor.ConstructorError(
                None, None, f"the number {str(node.value)[:20]}... has too many digits", node.start_mark
            ) from None


_BoundedLoader.add_constructor("tag:yaml.org,2002:int", _BoundedLoader.construct_bounded_int)
_BoundedLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+0123456789"))


def yaml_error_text(e: yaml.YAMLError, text: str = "") -> str:
    """One line for a PyYAML error: where (line, column) and what."""
    if isinstance(e, yaml.MarkedYAMLError):
        mark = e.problem_mark or e.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        what = "; ".join(str(x) for x in (e.context, e.problem) if x)
        return f"not valid YAML{where}: {what}"
    if isinstance(e, yaml.reader.ReaderError):
        line = text[: e.position].count("\n") + 1 if text else None
        char = f"U+{e.character:04X}" if isinstance(e.character, int) else repr(e.character)
        return f"not valid YAML{f' at line {line}' if line else ''}: character {char} is not allowed in YAML; remove it"
    return "not valid YAML: " + " ".join(str(e).split())


def load_yaml(text: str) -> Any:
    """The one YAML document in ``text``, built within the bounds above."""
    try:
        loader = _BoundedLoader(text)  # checks the characters first
        try:
            return loader.get_single_data()
        finally:
            loader.dispose()
    except yaml.YAMLError as e:
        raise InputFileError(yaml_error_text(e, text)) from None
