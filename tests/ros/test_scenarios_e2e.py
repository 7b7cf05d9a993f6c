"""End to end in the simulator: `iropro run` teaches an action by demonstration, plans and executes.

Each `iropro run` starts its own roscore, sim (sim time) and perception node (one stack for all
the runs of one invocation), so this does not use the session's simulator. CI runs the scenarios listed in CI_SCENARIOS (the issue asks for at least one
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


def _run(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "iropro_testbed.cli", "run", *args, "--json"],
        capture_output=True,
        text=True,
        timeout=1200,
        env={**os.environ, **(env or {})},
    )


@pytest.fixture(scope="module")
def alone(ros_master) -> dict:  # type: ignore[no-untyped-def]  # ros_master: for its environment only
    """Study task 1, seed 1, alone on a stack of its own (and on three addresses), its process
    started afresh (``IROPRO_RUN_FORK=0``: not forked from the stack's fork server)."""
    env = {**TWO_MACHINES["study1_move_base"], "IROPRO_RUN_FORK": "0"}
    out = _run(str(ROOT / "scenarios" / "study1_move_base.yaml"), "--seed", "1", env=env)
    assert out.stdout.strip(), out.stderr[-3000:]
    return {"returncode": out.returncode, "results": json.loads(out.stdout)}


def _passed(name: str, r: dict, returncode: int) -> None:
    assert r["ok"], json.dumps(r, indent=1)[-3000:]
    assert returncode == 0
    assert r["plan_lengths"] and r["execution_sim_s"] > 0
    if name in TWO_MACHINES:
        ips = TWO_MACHINES[name]
        hosts = node_hosts(r["workdir"])
        assert hosts.get("/baxter_sim") == {ips["IROPRO_RUN_SIM_IP"]}, hosts
        assert hosts.get("/perception") == hosts.get("/iropro_scenario") == {ips["IROPRO_RUN_STACK_IP"]}, hosts
        assert hosts.get("/rosout") == {"127.0.0.1"}, hosts  # the master's machine


def test_study1_passes_end_to_end_on_three_addresses(alone: dict) -> None:
    r = alone["results"][0]
    _passed("study1_move_base", r, alone["returncode"])  # ok, exit 0, and each node on its address
    assert r["plan_lengths"] == [1] and r["plans"] == [["(move-suction obj1 posM posB)"]], r["plans"]
    assert all(c["ok"] for c in r["checks"]) and "to-posB: goal in ground truth" in [c["what"] for c in r["checks"]]


def test_a_run_says_where_its_wall_time_went(alone: dict) -> None:
    """``phases_s``: stack start, child start-up, each operation, exit; together the run's wall time."""
    r = alone["results"][0]
    names = [k for k, _ in r["phases_s"]]
    assert names[0] == "stack: start or reset" and names[-1] == "stack: check"  # `iropro run` stops it after
    assert "demonstrate move-suction" in names and "solve to-posB" in names
    assert all(v >= 0 for _, v in r["phases_s"])
    total = sum(v for _, v in r["phases_s"])
    assert r["wall_s"] - 0.5 <= total <= r["wall_s"] + 0.01, (total, r["wall_s"])  # only rounding and bookkeeping left


@pytest.mark.slow
@pytest.mark.parametrize("name", SLOW_SCENARIOS)
def test_iropro_run_passes(name: str, ros_master) -> None:  # ros_master: for its environment only
    out = _run(str(ROOT / "scenarios" / f"{name}.yaml"))
    assert out.stdout.strip(), out.stderr[-3000:]
    _passed(name, json.loads(out.stdout)[0], out.returncode)


def _outcome(r: dict) -> dict:
    """What a run's result says about the robot and the library (not its timings or folders)."""
    return {
        "ok": r["ok"],
        "error": r.get("error"),
        "plan_lengths": r.get("plan_lengths"),
        "checks": [(c["what"], c["ok"]) for c in r["checks"]],
        "actions": r.get("actions"),
        "watched": r.get("watched"),
        "disturbed": [d["text"] for d in r.get("disturbed", [])],
    }


def test_a_failing_run_fails_and_the_next_run_on_the_same_stack_is_as_if_alone(tmp_path: Path, alone: dict) -> None:
    """`iropro run A B` runs both on one stack (simulator reset to B's scene, perception reloaded,
    a new empty library). A fails (its expectation is false: no plan for an impossible goal,
    after a demonstration that moved the BASE and taught an action), so the exit status is 1;
    B, study task 1 after it, must give what study task 1 gives alone on a stack of its own. Both
    are forked from the stack's fork server; the run alone was started afresh."""
    import yaml

    s = yaml.safe_load((ROOT / "scenarios" / "study1_move_base.yaml").read_text())
    s["name"] = "impossible"
    s["operations"] = [s["operations"][0], {"solve": {"name": "p", "goals": ["on base1 base1"], "execute": "none"}}]
    f = tmp_path / "impossible.yaml"
    f.write_text(yaml.safe_dump(s))
    out = _run(str(f), str(ROOT / "scenarios" / "study1_move_base.yaml"), "--seed", "1")
    assert out.returncode == 1, out.stdout + out.stderr[-2000:]
    failed, after = json.loads(out.stdout)
    assert not failed["ok"]
    assert any(not c["ok"] and "plan found" in c["what"] for c in failed["checks"]), failed
    stack = Path(after["workdir"], "sim.log").resolve().parent
    assert stack == Path(failed["workdir"], "sim.log").resolve().parent  # one stack for both
    assert "reused for study1-move-base seed 1" in (stack / "stack.log").read_text()
    # forked from the fork server, yet what a freshly started process gives alone
    assert failed["child_start"] == after["child_start"] == "forked"
    assert alone["results"][0]["child_start"] == "started"
    assert _outcome(after) == _outcome(alone["results"][0])
    assert after["ok"], json.dumps(after, indent=1)[-3000:]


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
