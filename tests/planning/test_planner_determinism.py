"""Same input → same plan, whatever the load (issue 17 item 9, planner half).

Auto mode's optimal phase has a work budget (evaluated states × cost per evaluation), not a
wall-time budget: under CPU load it used to give up earlier and return FF's plan (hanoi8: 255 or
267 steps). Here the same tasks are planned on an idle machine and beside 4 busy-loop processes
(on this 2-core machine: 3 runnable processes per core), in every mode, and must be identical.
"""

from __future__ import annotations

import subprocess
import time
from typing import Iterator

import pytest
from paper_tasks import cpu_hogs, hanoi, paper_tasks, towers

from iropro_baxter.core.planning import Outcome, Planner
from iropro_baxter.core.planning.backends import FF_SEARCH

CASES = [
    ("hanoi8", "auto"),
    ("hanoi8", "ff"),
    ("hanoi8", "optimal"),
    ("towers8", "auto"),
    ("house_hanoi4", "auto"),
    ("buildmove4", "auto"),
]
TASKS = {"hanoi8": hanoi(8), "towers8": towers(8), **{k: (d, p) for k, (d, p, _) in paper_tasks().items()}}


def _plans(planner: Planner) -> dict[tuple[str, str], tuple[list[str], str]]:
    out = {}
    for name, mode in CASES:
        res = planner.plan(*TASKS[name], mode, timeout=60.0)
        assert res.outcome is Outcome.PLAN, (name, mode, res.message)
        out[(name, mode)] = ([str(s) for s in res.steps], res.search)
    return out


@pytest.fixture
def busy() -> Iterator[list[subprocess.Popen[bytes]]]:
    with cpu_hogs(4) as procs:  # 0.5 s to take the cores
        yield procs


@pytest.fixture
def unloaded() -> dict[tuple[str, str], tuple[list[str], str]]:
    planner = Planner()
    try:
        return _plans(planner)
    finally:
        planner.close()


def test_same_plans_under_cpu_load(
    unloaded: dict[tuple[str, str], tuple[list[str], str]], busy: list[subprocess.Popen[bytes]]
) -> None:
    planner = Planner()  # a fresh worker, started under load
    try:
        t0 = time.monotonic()
        loaded = _plans(planner)
        took = time.monotonic() - t0
    finally:
        planner.close()
    assert all(p.poll() is None for p in busy)  # the load was there the whole time
    for case in CASES:
        assert loaded[case] == unloaded[case], f"{case}: {len(loaded[case][0])} vs {len(unloaded[case][0])} steps"
    print(f"loaded run: {took:.1f} s")
    assert len(unloaded[("hanoi8", "auto")][0]) == 255  # optimal within the budget
    assert len(unloaded[("hanoi8", "ff")][0]) >= 255
    assert unloaded[("towers8", "auto")][1] == FF_SEARCH  # over the budget: FF's plan, on every machine
    assert len(unloaded[("buildmove4", "auto")][0]) == 4 and len(unloaded[("house_hanoi4", "auto")][0]) == 5
