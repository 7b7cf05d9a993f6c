"""core/safe_yaml.py: bounded reading of hand-written files (scenarios, scenes), one-line errors."""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path

import badkit as K
import pytest

from iropro_baxter.core.safe_yaml import MAX_DEPTH, InputFileError, load_yaml, read_text


@pytest.mark.parametrize(
    "text,words",
    [
        pytest.param("a: " + "1" * 5000, ["line 1", "too many digits"], id="yaml-5000-digit-number"),
        pytest.param("a: 1\nb: \x07\n", ["line 2", "U+0007", "not allowed"], id="yaml-control-character"),
        pytest.param("a: 1\n---\nb: 2\n", ["line 2", "expected a single document"], id="yaml-two-documents"),
        pytest.param("a: &x 1\n", ["anchors and aliases", "&x"], id="yaml-anchor"),
        pytest.param("base: {x: 1}\nother:\n  <<: *base\n", ["anchors and aliases", "*base"], id="yaml-merge-key"),
        pytest.param("a:" + " [" * (MAX_DEPTH + 1), [f"nested more than {MAX_DEPTH} levels"], id="yaml-too-deep"),
        pytest.param(
            "[" + "1," * 60_000 + "1]", ["more than 50000 values", "split the file"], id="yaml-too-many-values"
        ),
    ],
)
def test_refused_yaml_is_one_line(text: str, words: list[str]) -> None:
    msg = K.raises_saying(InputFileError, lambda: load_yaml(text), "not valid YAML", *words)
    assert "\n" not in msg and len(msg) < 300


def test_yaml_1_2_numbers_and_plain_values() -> None:
    assert load_yaml("a: 1e308\nb: -2E-3\nc: 1.0e5\nd: 0.5\ne: 12e\nf: yes\n") == {
        "a": 1e308,
        "b": -0.002,
        "c": 1e5,
        "d": 0.5,
        "e": "12e",
        "f": True,
    }
    assert load_yaml("\ufeffa: 1") == {"a": 1} and load_yaml("") is None


def test_read_text_refuses_what_is_not_a_regular_utf8_file(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    done: list[str] = []
    t = threading.Thread(
        target=lambda: done.append(
            K.raises_saying(InputFileError, lambda: read_text(fifo, 100), "FIFO", "not a regular file")
        ),
        daemon=True,
    )
    t.start()
    t.join(5.0)
    assert done, "reading a FIFO blocked"
    t0 = time.monotonic()
    K.raises_saying(InputFileError, lambda: read_text(Path("/dev/zero"), 100), "character device")
    assert time.monotonic() - t0 < 1.0
    K.raises_saying(
        InputFileError, lambda: read_text(tmp_path, 100, "scenario file"), "is a folder", "give a scenario file"
    )
    K.raises_saying(
        InputFileError,
        lambda: read_text(tmp_path / "none", 100, "scene file", "see scenes/"),
        "no such scene file",
        "see scenes/",
    )
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * 101)
    K.raises_saying(InputFileError, lambda: read_text(big, 100), "101 bytes", "at most 100 bytes")
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes("a: 1\nname: caf\xe9\n".encode("latin-1"))
    K.raises_saying(InputFileError, lambda: read_text(bad, 100), "byte 0xe9 at line 2", "save the file as UTF-8")
    ok = tmp_path / "ok.yaml"
    ok.write_bytes("\ufeffname: café\n".encode())
    assert read_text(ok, 100) == "name: café\n"
