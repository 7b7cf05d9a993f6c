"""Wire compatibility: every shipped message type has the md5sum its real clients use.

baxter_core_msgs: the real SDK 1.2.0. control_msgs: ros-controls' control_msgs 1.5.x (the subset the
Baxter action servers use), so MoveIt, baxter_examples' trajectory client and iRoPro talk to our servers.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data"
MSGS = Path(__file__).resolve().parent.parent / "msgs"
#: package -> (expected md5 file, number of shipped .msg/.srv/.action files)
PACKAGES = {"baxter_core_msgs": ("baxter_core_msgs_md5.txt", 29), "control_msgs": ("control_msgs_md5.txt", 7)}
#: the 7 types genaction makes of one .action file
ACTION_PARTS = ("Action", "ActionGoal", "ActionResult", "ActionFeedback", "Goal", "Result", "Feedback")


def _expected(pkg: str) -> dict[str, str]:
    text = (DATA / PACKAGES[pkg][0]).read_text()
    rows = [line.split() for line in text.splitlines() if line.strip() and not line.startswith("#")]
    return {name: md5 for name, md5 in rows}


def _generated_md5(full: str) -> str:
    pkg, name = full.split("/")
    for kind in ("msg", "srv"):
        mod = importlib.import_module(f"{pkg}.{kind}")
        if hasattr(mod, name):
            return getattr(mod, name)._md5sum
    raise AssertionError(f"{full} was not generated")


@pytest.mark.parametrize(
    "full,md5", sorted(item for pkg in PACKAGES for item in _expected(pkg).items()), ids=lambda v: str(v)
)
def test_md5_matches_upstream(full: str, md5: str) -> None:
    assert _generated_md5(full) == md5


@pytest.mark.parametrize("pkg", sorted(PACKAGES))
def test_every_definition_is_checked(pkg: str) -> None:
    """No definition is shipped without an expected md5 (and none is missing)."""
    files = [p for p in (MSGS / pkg).glob("*/*") if p.suffix in (".msg", ".srv", ".action")]
    shipped = {f"{pkg}/{p.stem}" for p in files if p.suffix != ".action"}
    shipped |= {f"{pkg}/{p.stem}{part}" for p in files if p.suffix == ".action" for part in ACTION_PARTS}
    expected = {k for k in _expected(pkg) if not k.endswith(("Request", "Response"))}
    assert shipped == expected
    assert len(files) == PACKAGES[pkg][1]
