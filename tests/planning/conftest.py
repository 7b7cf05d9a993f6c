"""One warm planner worker for the planning tests (fixtures only; helpers live in paper_tasks.py)."""

from __future__ import annotations

from typing import Iterator

import pytest

from iropro_baxter.core.planning import Planner


@pytest.fixture(scope="session")
def planner() -> Iterator[Planner]:
    p = Planner()
    yield p
    p.close()
