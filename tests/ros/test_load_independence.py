"""Results do not depend on CPU load (issue 17 item 9): a scenario loaded and unloaded gives the same.

`make test` on a loaded 2-core machine once failed `iropro run study1` with "the gripper missed"
in sim-time mode: the simulator ran ahead of clients that got no CPU. Now every client that
waits in sim time holds a lease and the simulator stays within 40 ms of the slowest
(baxter_sim/clock_lease.py). Each scenario here runs twice through ``iropro run --json``, pinned
to two cores: alone, and beside CPU-burning processes (``while True: pass``) on the same two
cores. Both runs must pass with identical plans (lengths and steps), taught actions (the PDDL
domain) and checks. The three CI scenarios with 8 burners are ``slow`` (about 3 minutes); `make
test` runs study task 1 beside 4.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
CI_SCENARIOS = ["study1_move_base", "table1_task1_tower3", "table1_task5_house"]

pytestmark = pytest.mark.ros


def _two_cores() -> set[int]:
    return set(sorted(os.sched_getaffinity(0))[:2])


def _pinned() -> None:  # preexec_fn: this process and all it starts share the same two cores
    os.sched_setaffinity(0, _two_cores())


def _run(name: str, burners: int) -> dict[str, Any]:
    """``iropro run <name> --json`` on two cores, with ``burners`` busy loops on the same cores."""
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"], preexec_fn=_pinned) for _ in range(burners)]
    try:
        out = subprocess.run(
            [sys.executable, "-m", "iropro_testbed.cli", "run", str(ROOT / "scenarios" / f"{name}.yaml"), "--json"],
            capture_output=True,
            text=True,
            timeout=1500,
            preexec_fn=_pinned,
        )
    finally:
        for h in hogs:
            h.kill()
        for h in hogs:
            h.wait(10)
    assert out.stdout.strip(), out.stderr[-3000:]
    result: dict[str, Any] = json.loads(out.stdout)[0]
    sim_log = (Path(result["workdir"]) / "sim.log").read_text(errors="replace")
    for holder in ("/iropro_scenario", "/perception"):  # the clients that wait in sim time held the clock
        assert f"lease taken by {holder}" in sim_log, sim_log[-3000:]
    result["lease_warnings"] = [line for line in sim_log.splitlines() if "expired" in line or "stuck" in line]
    return result


def _outcome(r: dict[str, Any]) -> dict[str, Any]:
    """What must not depend on the load: pass/fail, plans, taught actions, every check."""
    return {
        "ok": r["ok"],
        "error": r.get("error", ""),
        "plan_lengths": r["plan_lengths"],
        "plans": r["plans"],
        "actions": r["actions"],
        "checks": [(c["what"], c["ok"], c["detail"]) for c in r["checks"]],
    }


def _loaded_and_unloaded(name: str, burners: int) -> tuple[dict, dict]:  # type: ignore[type-arg]
    """The scenario's results alone and beside ``burners`` CPU-burning processes."""
    calm = _run(name, 0)
    busy = _run(name, burners)
    print(
        f"{name}: unloaded {calm['wall_s']:.0f} s wall, execution {calm['execution_sim_s']:.1f} s sim; "
        f"{burners} burners {busy['wall_s']:.0f} s wall, execution {busy['execution_sim_s']:.1f} s sim; "
        f"lease warnings: {calm['lease_warnings'] + busy['lease_warnings']}"
    )
    return calm, busy


def test_study1_same_beside_4_burners() -> None:
    calm, busy = _loaded_and_unloaded("study1_move_base", 4)
    assert calm["ok"] and busy["ok"], json.dumps([calm, busy], indent=1)[-3000:]
    assert _outcome(busy) == _outcome(calm)


@pytest.mark.slow
@pytest.mark.timeout(3600)
@pytest.mark.parametrize("name", CI_SCENARIOS)
def test_ci_scenarios_same_beside_8_burners(name: str) -> None:
    calm, busy = _loaded_and_unloaded(name, 8)
    assert calm["ok"] and busy["ok"], json.dumps([calm, busy], indent=1)[-3000:]
    assert _outcome(busy) == _outcome(calm)
