"""The scenario runner's fork server (iropro_testbed/scenario/forkserver.py) on its own, without
a ROS stack: a child reports through its stdout file and exits with its code; a child that
hangs is killed at the timeout and the server serves the next run; a closed server leaves no
child behind. (Runs on a stack: tests/ros/test_scenarios_e2e.py.)"""

from __future__ import annotations

import json
import os
import subprocess
import threading
import time
from pathlib import Path
from typing import Iterator

import pytest

from iropro_testbed.scenario.forkserver import ForkServer

ROOT = Path(__file__).resolve().parents[2]
STUDY1 = str(ROOT / "scenarios" / "study1_move_base.yaml")


def _no_master() -> dict[str, str]:
    """The environment with a ROS master address nothing listens on: a real scenario's child then
    waits for a robot that never answers (a hung run)."""
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    return {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{port}"}


@pytest.fixture(scope="module")
def server() -> Iterator[ForkServer]:
    s = ForkServer(_no_master())
    yield s
    s.close()


def _result(out: Path) -> dict:
    (line,) = [l for l in out.read_text().splitlines() if l.startswith("{")]
    return json.loads(line)


def test_a_forked_child_reports_its_result_and_exits(server: ForkServer, tmp_path: Path) -> None:
    out, err = tmp_path / "out", tmp_path / "err"
    code = server.run([str(tmp_path / "missing.yaml"), "1", str(tmp_path / "lib.db")], out, err, 60.0)
    r = _result(out)
    assert code == 0 and not r["ok"] and "missing.yaml" in r["error"], (code, r, err.read_text())
    assert r["child_start"] == "forked"


def test_a_hung_child_is_killed_at_the_timeout_and_the_next_run_is_served(server: ForkServer, tmp_path: Path) -> None:
    with pytest.raises(subprocess.TimeoutExpired):  # no master, no robot: it would wait for one
        server.run([STUDY1, "1", str(tmp_path / "lib.db")], tmp_path / "o1", tmp_path / "e1", 1.5)
    assert server._child is None
    out = tmp_path / "o2"
    assert server.run([str(tmp_path / "missing.yaml"), "2", str(tmp_path / "lib2.db")], out, tmp_path / "e2", 60.0) == 0
    assert _result(out)["seed"] == 2


def _hung_run(s: ForkServer, tmp_path: Path) -> tuple[threading.Thread, list[BaseException], int]:
    """A run that hangs (no master, no robot) in a thread; its thread, what it raised, its child."""
    errors: list[BaseException] = []

    def run() -> None:
        try:
            s.run([STUDY1, "1", str(tmp_path / "lib.db")], tmp_path / "o", tmp_path / "e", 60.0)
        except BaseException as e:  # noqa: BLE001 - what the run ended with is the test
            errors.append(e)

    t = threading.Thread(target=run)
    t.start()
    deadline = time.monotonic() + 30
    while s._child is None and time.monotonic() < deadline:
        time.sleep(0.01)
    assert s._child is not None, "the child never started"
    return t, errors, s._child


def _gone(pid: int) -> bool:
    """Killed: no such process, or a zombie (its new parent may not have reaped it yet)."""
    from iropro_testbed.proctree import is_zombie

    return not Path(f"/proc/{pid}").exists() or is_zombie(pid)


def test_closing_the_server_kills_the_child_it_runs(tmp_path: Path) -> None:
    s = ForkServer(_no_master())
    t, errors, child = _hung_run(s, tmp_path)
    s.close()
    t.join(30)
    assert not t.is_alive() and errors
    time.sleep(0.2)
    assert _gone(child)


def test_a_server_that_dies_mid_run_loses_that_run_and_its_child(tmp_path: Path) -> None:
    """Killed while its child runs: the run raises ForkServerDied (the runner reports a failed
    run; it must not run the scenario again on a world the child may have changed) and the
    child is killed too."""
    from iropro_testbed.scenario.forkserver import ForkServerDied

    s = ForkServer(_no_master())
    t, errors, child = _hung_run(s, tmp_path)
    assert s.proc is not None
    s.proc.kill()
    t.join(30)
    assert not t.is_alive() and len(errors) == 1 and isinstance(errors[0], ForkServerDied), errors
    time.sleep(0.2)
    assert _gone(child)
    s.close()
