"""The world's facts are written once: the tabletop in core/tabletop.py, the robot in core/baxter.py.

Why: an outside review found the marked positions in 5 places, the table height in 4, two sizes
for a position mark and two rule sets for ``on``; each copy drifted on its own. This test reads
the source tree (product, GUI, simulator, test bed) and fails on any literal of those facts
outside its owner, naming the file, the line and what to import instead.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TREES = ("iropro_baxter", "gui", "baxter_sim", "iropro_testbed", "launch")
SUFFIXES = (".py", ".yaml", ".yml", ".launch")
TABLETOP, BAXTER = "iropro_baxter/core/tabletop.py", "iropro_baxter/core/baxter.py"

#: (what, regular expression, owner that may write it, what to use instead)
LITERALS: list[tuple[str, str, str, str]] = [
    ("table top z", r"-0\.22\b", TABLETOP, "tabletop.TABLE.top_z"),
    ("posA/posC/posM x", r"\b0\.656\b", TABLETOP, "tabletop.DEFAULT_POSITIONS / position_xy()"),
    ("posA y", r"-0\.33\b", TABLETOP, "tabletop.DEFAULT_POSITIONS / position_xy()"),
    ("posB", r"\b0\.76\s*,\s*(y:\s*)?-0\.01\b", TABLETOP, "tabletop.DEFAULT_POSITIONS / position_xy()"),
    ("CUBE side", r"\b0\.066\b", TABLETOP, "tabletop.OBJECT_TYPES['CUBE'].dims"),
    ("ROOF length", r"\b0\.067\b", TABLETOP, "tabletop.OBJECT_TYPES['ROOF'].dims"),
    ("BASE dims", r"\b0\.04\s*,\s*0\.11\b", TABLETOP, "tabletop.OBJECT_TYPES['BASE'].dims"),
    ("position mark dims", r"\b0\.05\s*,\s*0\.05\s*,\s*0\.005\b", TABLETOP, "tabletop.MARK_DIMS"),
    ("position mark dims (old)", r"\b0\.1\s*,\s*0\.1\s*,\s*0\.0\b", TABLETOP, "tabletop.MARK_DIMS"),
    ("NEUTRAL", r"-0\.55\s*,\s*0\.0\s*,\s*0\.75", BAXTER, "baxter.NEUTRAL"),
    ("NEUTRAL w1", r"\b1\.26\b", BAXTER, "baxter.NEUTRAL"),
    ("the two arms", r"""[(\[]\s*["']left["']\s*,\s*["']right["']""", BAXTER, "baxter.SIDES"),
]

#: (file, what) -> why it may stay. Keep it short; every entry says why.
ALLOWED: dict[tuple[str, str], str] = {
    (
        "iropro_baxter/core/baxter.py",
        "CUBE side",
    ): "a comment giving the reason for the claw's finger slot offset (open aperture = CUBE + 12 mm)",
    (
        "iropro_baxter/api.py",
        "the two arms",
    ): "PENDING: owned by the Teacher API helper in this round (do not touch); use baxter.SIDES there",
}


def _sources() -> list[Path]:
    return sorted(
        p
        for t in TREES
        for p in (ROOT / t).rglob("*")
        if p.suffix in SUFFIXES and p.is_file() and "__pycache__" not in p.parts
    )


def _hits() -> list[tuple[str, int, str, str, str]]:
    """(file, line, what, text, instead) of every literal outside its owner and the allow-list."""
    out = []
    for path in _sources():
        rel = path.relative_to(ROOT).as_posix()
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            for what, rx, owner, instead in LITERALS:
                if rel != owner and (rel, what) not in ALLOWED and re.search(rx, line):
                    out.append((rel, n, what, line.strip(), instead))
    return out


def test_facts_are_written_once() -> None:
    bad = _hits()
    assert not bad, "world facts restated outside core/tabletop.py / core/baxter.py:\n" + "\n".join(
        f"{f}:{n}: {what} ({text!r}); import {instead}" for f, n, what, text, instead in bad
    )


def test_each_fact_is_in_its_owner() -> None:
    """The patterns match the owners' own text (else a pattern is wrong and the test above vacuous)."""
    for what, rx, owner, _ in LITERALS:
        if "(old)" in what:
            continue
        assert re.search(rx, (ROOT / owner).read_text()), f"{what}: {rx!r} does not occur in {owner}"


@pytest.mark.parametrize(
    "text,what",
    [
        ("TABLE_Z = -0.22", "table top z"),
        ("  - {name: posB, x: 0.76, y: -0.01}", "posB"),
        ("for s in ('left', 'right'):", "the two arms"),
        ('NAV = ["left", "right", "torso"]', "the two arms"),
        ("dims=(0.05, 0.05, 0.005)", "position mark dims"),
        ("q = (0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0)", "NEUTRAL"),
    ],
)
def test_patterns_catch_the_old_forms(text: str, what: str) -> None:
    rx = next(r for w, r, _, _ in LITERALS if w == what)
    assert re.search(rx, text)


def test_allow_list_entries_are_still_needed() -> None:
    """An entry whose literal is gone must be removed (the list only shrinks). A PENDING entry is
    another helper's work in flight: its file may not be committed yet."""
    for (rel, what), why in ALLOWED.items():
        assert why, f"{rel}: give a reason"
        rx = next(r for w, r, _, _ in LITERALS if w == what)
        path = ROOT / rel
        if why.startswith("PENDING") and not path.is_file():
            continue
        assert path.is_file() and re.search(rx, path.read_text()), (
            f"{rel}: no {what} literal any more; remove its ALLOWED entry"
        )
