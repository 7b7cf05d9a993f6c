"""Wire compatibility: every baxter_core_msgs type has the md5sum of the real SDK 1.2.0."""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data" / "baxter_core_msgs_md5.txt"
MSG_DIR = Path(__file__).resolve().parent.parent / "msgs" / "baxter_core_msgs"


def _expected() -> dict[str, str]:
    rows = [l.split() for l in DATA.read_text().splitlines() if l.strip() and not l.startswith("#")]
    return {name: md5 for name, md5 in rows}


def _generated_md5(full: str) -> str:
    pkg, name = full.split("/")
    for kind in ("msg", "srv"):
        mod = importlib.import_module(f"{pkg}.{kind}")
        if hasattr(mod, name):
            return getattr(mod, name)._md5sum
    raise AssertionError(f"{full} was not generated")


@pytest.mark.parametrize("full,md5", sorted(_expected().items()))
def test_md5_matches_sdk(full: str, md5: str) -> None:
    assert _generated_md5(full) == md5


def test_every_definition_is_checked() -> None:
    """No .msg/.srv is shipped without an expected md5 (and none is missing)."""
    shipped = {f"baxter_core_msgs/{p.stem}" for p in MSG_DIR.glob("*/*") if p.suffix in (".msg", ".srv")}
    expected = {k for k in _expected() if not k.endswith(("Request", "Response"))}
    assert shipped == expected
    assert len(shipped) == 29  # 25 msgs + 4 srvs
