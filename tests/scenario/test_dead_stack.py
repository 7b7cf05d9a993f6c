"""A scenario stack whose simulator died says so (an outside tester's run failed with "timed out
waiting for /robot/state", and the restarted simulator's log had overwritten the traceback)."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from iropro_testbed.rosproc import Proc
from iropro_testbed.scenario.stack import RunStack


def _exited(args: list[str], log: Path) -> Proc:
    p = Proc(args, dict(os.environ), log)
    deadline = time.monotonic() + 10
    while p.alive() and time.monotonic() < deadline:
        time.sleep(0.02)
    assert not p.alive()
    return p


def test_a_process_started_again_keeps_the_log_of_the_one_before(tmp_path: Path) -> None:
    log = tmp_path / "sim.log"
    _exited([sys.executable, "-c", "print('Traceback: the first simulator died')"], log)
    _exited([sys.executable, "-c", "print('the second simulator')"], log)
    text = log.read_text()
    assert "the first simulator died" in text and "the second simulator" in text
    assert text.index("first") < text.index("second")


def test_the_stack_names_its_dead_parts(tmp_path: Path) -> None:
    stack = RunStack(tmp_path, False, lambda env, role: env)
    assert stack.dead_parts() == []  # nothing started, nothing dead
    stack.sim = _exited([sys.executable, "-c", "raise SystemExit(1)"], tmp_path / "sim.log")
    stack.perception = Proc([sys.executable, "-c", "import time; time.sleep(30)"], dict(os.environ), tmp_path / "p.log")
    try:
        assert stack.dead_parts() == ["the simulator (sim.log)"]
    finally:
        stack.perception.stop()
