"""Module docstrings cite only files that exist in the repository.

Why: a docstring is where a newcomer starts reading; a path to a moved or deleted file (the test bed
moved out of the product, the robot model into the core) sends them nowhere. Paths are resolved
from the repository root, the module's own folder, ``gui/`` and ``iropro_baxter/``.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SOURCES = ("iropro_baxter", "gui/iropro_gui", "baxter_sim", "iropro_testbed", "benchmarks", "tools")
PATH = re.compile(r"(?<![\w/.])((?:[\w-]+/)+[\w.-]+\.(?:py|yaml|md|launch|txt|json|urdf|sh|msg|srv|action))\b")


def cited_paths(doc: str) -> list[str]:
    """Relative file paths (with at least one folder) mentioned in ``doc``."""
    return [m.group(1) for m in PATH.finditer(doc)]


def test_path_pattern_finds_paths_and_skips_urls() -> None:
    doc = "See core/tabletop.py and ``launch/sim.launch``; not http://x.org/a/b.py or plain.py."
    assert cited_paths(doc) == ["core/tabletop.py", "launch/sim.launch"]


def test_module_docstrings_cite_existing_files() -> None:
    missing = []
    for base in SOURCES:
        for f in sorted((ROOT / base).rglob("*.py")):
            doc = ast.get_docstring(ast.parse(f.read_text())) or ""
            for ref in cited_paths(doc):
                if not any(
                    p.exists() for p in (ROOT / ref, f.parent / ref, ROOT / "gui" / ref, ROOT / "iropro_baxter" / ref)
                ):
                    missing.append(f"{f.relative_to(ROOT)} cites {ref}")
    assert not missing, "module docstrings cite files that do not exist:\n" + "\n".join(missing)
