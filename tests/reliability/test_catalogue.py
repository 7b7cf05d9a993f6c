"""The catalogue itself (docs/bad_inputs.md) and the source-tree rules behind it.

Why a test of a document: the table is the promise "each of these inputs gets a clear message";
if a test is renamed or removed the row would silently lie. Collection (not execution) of the
listed files proves each node id exists without running ROS here.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import badkit as K
import pytest

from iropro_baxter.core.library import Library, LibraryError
from iropro_baxter.core.library import serialize as S
from iropro_testbed.scenario.format import MAX_FILE_BYTES, ScenarioError, load_scenario

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "bad_inputs.md"
WHERE = ("GUI controller", "API", "CLI", "scenario", "ROS")
ROW = re.compile(r"^\|\s*(\d+)\s*\|\s*([^|]+?)\s*\|.*\|\s*`([^`]+::[^`]+)`\s*\|\s*$")


def catalogue() -> list[tuple[int, str, str]]:
    """(number, where, test id) of every table row."""
    return [
        (int(m.group(1)), m.group(2), m.group(3)) for line in DOC.read_text().splitlines() if (m := ROW.match(line))
    ]


def test_catalogue_rows_are_numbered_distinct_and_enough() -> None:
    rows = catalogue()
    assert len(rows) >= 60, f"only {len(rows)} rows in {DOC}"
    assert [n for n, _, _ in rows] == list(range(1, len(rows) + 1)), "rows must be numbered 1..N"
    ids = [t for _, _, t in rows]
    assert len(set(ids)) == len(ids), "each row needs its own test id"
    bad_where = [(n, w) for n, w, _ in rows if not w.startswith(WHERE)]
    assert not bad_where, f"'where' must start with one of {WHERE}: {bad_where}"
    table_lines = [l for l in DOC.read_text().splitlines() if re.match(r"^\|\s*\d+\s*\|", l)]
    assert len(table_lines) == len(rows), "a table row does not have the form | # | where | ... | `test id` |"


def test_every_listed_test_id_exists() -> None:
    ids = [t for _, _, t in catalogue()]
    files = sorted({t.split("::")[0] for t in ids})
    r = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider", *files],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=240,
    )
    collected = {line.strip() for line in r.stdout.splitlines() if "::" in line}
    assert collected, f"collection failed:\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}"
    missing = [t for t in ids if t not in collected]
    assert not missing, f"{len(missing)} test id(s) listed in {DOC.name} do not exist: {missing[:10]}"


#: What must never appear in our code: a shell between us and a subprocess, code built from
#: data, or deserialisation that can run code.
FORBIDDEN = {
    "shell=True": re.compile(r"shell\s*=\s*True"),
    "eval(": re.compile(r"(?<![\w.])(?<!def )eval\s*\("),  # a method named eval is not eval
    "exec(": re.compile(r"(?<![\w.])exec\s*\("),
    "pickle": re.compile(r"\b(c?pickle|dill|shelve|marshal)\b"),
    "yaml.load(": re.compile(r"\byaml\.(load|unsafe_load|full_load)\s*\("),
    "os.system(": re.compile(r"\bos\.(system|popen)\s*\("),
}
SOURCE_DIRS = ("iropro_baxter", "baxter_sim", "gui", "scripts", "tools", "benchmarks", "tests")


def _sources() -> list[Path]:
    out = [ROOT / "setup.py"] if (ROOT / "setup.py").exists() else []
    for d in SOURCE_DIRS:
        for p in sorted((ROOT / d).rglob("*")):
            if not p.is_file() or "__pycache__" in p.parts or p == Path(__file__).resolve():
                continue
            if p.suffix == ".py" or (
                d == "scripts" and p.read_bytes()[:64].startswith(b"#!") and b"python" in p.read_bytes()[:64]
            ):
                out.append(p)
    return out


def test_no_shell_eval_or_pickle_in_the_source_tree() -> None:
    files = _sources()
    assert len(files) > 50  # the scan really looked at the tree
    hits = []
    for p in files:
        for i, line in enumerate(p.read_text(errors="replace").splitlines(), 1):
            for what, rx in FORBIDDEN.items():
                if rx.search(line):
                    hits.append(f"{p.relative_to(ROOT)}:{i}: {what}: {line.strip()[:100]}")
    assert not hits, "forbidden constructs:\n" + "\n".join(hits)


def test_import_size_limit_is_exact(tmp_path: Path) -> None:
    """A valid export padded to exactly the limit is imported; one byte more is refused."""
    with Library(tmp_path / "lib.db") as lib:
        K.fill(lib)
        doc = json.dumps(dict(lib.export_json("house"), name="h2"))
        lib.import_json(doc + " " * (S.MAX_IMPORT_BYTES - len(doc)))
        assert lib.domains() == ["h2", "house"]
        before = K.snapshot(lib)
        doc3 = json.dumps(dict(lib.export_json("house"), name="h3"))
        with pytest.raises(LibraryError, match="larger than the 2000000-byte limit"):
            lib.import_json(doc3 + " " * (S.MAX_IMPORT_BYTES - len(doc3) + 1))
        assert K.snapshot(lib) == before


def test_import_schema_round_trip_is_checked_field_by_field(tmp_path: Path) -> None:
    """Every field of an export is required: dropping any one of them is refused by name."""
    with Library(tmp_path / "lib.db") as lib:
        K.fill(lib)
        full = lib.export_json("house")
        before = K.snapshot(lib)
        for key in ("format", "version", "name", "types", "predicates", "actions"):
            doc = {k: v for k, v in full.items() if k != key}
            with pytest.raises(LibraryError, match=re.escape(f"{key}: missing")):
                lib.import_json(json.dumps(doc))
        assert K.snapshot(lib) == before


def test_scenario_size_limit_is_exact(tmp_path: Path) -> None:
    ok = "name: s\nworld: {scene: {}}\noperations: [{copy: {action: a, as: b}}]\n"
    p = tmp_path / "s.yaml"
    p.write_text(ok + "#" * (MAX_FILE_BYTES - len(ok)))
    assert load_scenario(p).name == "s"
    p.write_text(ok + "#" * (MAX_FILE_BYTES - len(ok) + 1))
    with pytest.raises(ScenarioError, match=f"at most {MAX_FILE_BYTES} bytes"):
        load_scenario(p)
