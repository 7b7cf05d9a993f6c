"""End to end in the simulator: `iropro run` teaches an action by demonstration, plans and executes.

Each run starts its own roscore, sim (sim time) and perception node, so this does not use the
session's simulator. CI runs the scenarios listed in CI_SCENARIOS (the issue asks for at least one
full teach-plan-execute task); `make bench` runs all of them 10 times.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# User-study task 1 here; Table I tasks 1 and 5 (an earlier issue asked for them in CI) are slow
# since this round; everything runs in `make bench`. Task 1's old flake (a CUBE let go mid-swing, or popped out of the opening claw)
# is fixed by letting the arm settle before a grasp or release and by the claw backing off first.
CI_SCENARIOS = ["study1_move_base"]
#: In `make test-all` (and `make bench`, 10 seeds): `make test` must stay under 20 minutes on 2 cores
#: and the GUI, action-server and recording tests of this round took their ~100 s; study task 1 (on
#: three addresses), the GUI's study task 1 and the load-independence run keep a full
#: teach-plan-execute run in it.
SLOW_SCENARIOS = ["table1_task1_tower3", "table1_task5_house"]
#: Study task 1 runs as on two machines (README "A real Baxter, or the simulator on another
#: machine"): the simulator's processes under one loopback address, perception and the scenario
#: (planner, executor, Teacher) under another, the master on a third (the runner's 127.0.0.1).
TWO_MACHINES = {"study1_move_base": {"IROPRO_RUN_SIM_IP": "127.0.0.2", "IROPRO_RUN_STACK_IP": "127.0.0.3"}}


def node_hosts(workdir: str) -> dict[str, set[str]]:
    """Node name → the hosts of the URIs it registered with, from the run's master.log (what
    the master was told, so an address that was not used cannot pass)."""
    hosts: dict[str, set[str]] = {}
    for log in Path(workdir, "ros", "log").glob("*/master.log"):
        for node, host in re.findall(r"\+(?:PUB|SUB|SERVICE) \[[^]]*\] (\S+) http://([^:/]+):", log.read_text()):
            hosts.setdefault(node, set()).add(host)
    return hosts


pytestmark = pytest.mark.ros


@pytest.mark.parametrize("name", CI_SCENARIOS + [pytest.param(n, marks=pytest.mark.slow) for n in SLOW_SCENARIOS])
def test_iropro_run_passes(name: str, ros_master) -> None:  # ros_master: for its environment only
    out = subprocess.run(
        [sys.executable, "-m", "iropro_testbed.cli", "run", str(ROOT / "scenarios" / f"{name}.yaml"), "--json"],
        capture_output=True,
        text=True,
        timeout=1200,
        env={**os.environ, **TWO_MACHINES.get(name, {})},
    )
    assert out.stdout.strip(), out.stderr[-3000:]
    results = json.loads(out.stdout)
    r = results[0]
    assert r["ok"], json.dumps(r, indent=1)[-3000:]
    assert out.returncode == 0
    assert r["plan_lengths"] and r["execution_sim_s"] > 0
    if name in TWO_MACHINES:
        ips = TWO_MACHINES[name]
        hosts = node_hosts(r["workdir"])
        assert hosts.get("/baxter_sim") == {ips["IROPRO_RUN_SIM_IP"]}, hosts
        assert hosts.get("/perception") == hosts.get("/iropro_scenario") == {ips["IROPRO_RUN_STACK_IP"]}, hosts
        assert hosts.get("/rosout") == {"127.0.0.1"}, hosts  # the master's machine


def test_iropro_run_reports_a_failing_expectation(tmp_path: Path, ros_master) -> None:
    """A scenario whose expectation is false must fail with exit status 1 (no plan for an
    impossible goal: the BASE cannot be on itself)."""
    import yaml

    s = yaml.safe_load((ROOT / "scenarios" / "study1_move_base.yaml").read_text())
    s["name"] = "impossible"
    s["operations"] = [s["operations"][0], {"solve": {"name": "p", "goals": ["on base1 base1"], "execute": "none"}}]
    f = tmp_path / "impossible.yaml"
    f.write_text(yaml.safe_dump(s))
    out = subprocess.run(
        [sys.executable, "-m", "iropro_testbed.cli", "run", str(f), "--json"],
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert out.returncode == 1, out.stdout + out.stderr[-2000:]
    r = json.loads(out.stdout)[0]
    assert not r["ok"]
    assert any(not c["ok"] and "plan found" in c["what"] for c in r["checks"]), r


def test_sigterm_stops_the_whole_run(ros_master) -> None:
    """`kill` of `iropro run` (a CI cancel) stops its roscore, simulator and nodes too; before,
    SIGTERM killed only the runner and left its whole ROS stack behind."""
    import signal
    import time

    from iropro_testbed.proctree import cmdline, descendants, is_zombie

    proc = subprocess.Popen(
        [sys.executable, "-m", "iropro_testbed.cli", "run", str(ROOT / "scenarios" / "study1_move_base.yaml")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 120
        tree: list[int] = []
        while time.monotonic() < deadline:  # until the simulator is up under it
            tree = descendants(proc.pid)
            if any("baxter_sim" in cmdline(p) for p in tree):
                break
            time.sleep(0.5)
        assert any("baxter_sim" in cmdline(p) for p in tree), "the simulator never started"
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=60)
        deadline = time.monotonic() + 30
        alive = tree
        while time.monotonic() < deadline:
            alive = [p for p in tree if Path(f"/proc/{p}").exists() and not is_zombie(p)]
            if not alive:
                break
            time.sleep(0.5)
        assert not alive, f"left running after SIGTERM: {[cmdline(p)[:120] for p in alive]}"
    finally:
        if proc.poll() is None:
            proc.kill()
