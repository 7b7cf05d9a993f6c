"""Fixtures shared by the motion tests: one simulator IK solver per module (tests only)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from motionkit import ik_solver  # noqa: E402


@pytest.fixture(scope="module")
def solver():  # type: ignore[no-untyped-def]
    s = ik_solver()
    yield s
    s.close()
