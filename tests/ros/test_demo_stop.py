"""``make demo`` stopped by a signal leaves nothing running (iropro_testbed/demo.py).

A supervisor, ``kill`` or a closed terminal sends SIGTERM (or SIGHUP) to the whole process group,
make and the demo together, at any moment. The demo used to install its handler only once the
GUI was up: a SIGTERM while the simulator started killed the demo at once and left roscore,
roslaunch and every node running. Here the signal goes to the demo's process group while the
stack is starting, as ``kill -TERM -<pgid>`` would."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from iropro_testbed.rosproc import ROOT, free_port, wait_until


def _running(marks: tuple[str, ...]) -> list[str]:
    """Command lines of the processes that name one of ``marks`` (our ROS_HOME, our master's port)."""
    found = []
    for pid in (p for p in os.listdir("/proc") if p.isdigit() and int(p) != os.getpid()):
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if any(m in cmd for m in marks):
            found.append(f"{pid}: {cmd[:160]}")
    return found


def test_a_group_sigterm_while_the_demo_starts_stops_every_part(tmp_path: Path) -> None:
    port, gui = free_port(), free_port()
    home = tmp_path / "ros_home"
    env = {**os.environ, "ROS_HOME": str(home), "PYTHONUNBUFFERED": "1"}
    env.pop("ROS_MASTER_URI", None)
    out = tmp_path / "demo.txt"
    with open(out, "wb") as log:
        demo = subprocess.Popen(
            [sys.executable, "-m", "iropro_testbed.demo", "--port", str(port), "--gui-port", str(gui)],
            cwd=ROOT,
            env=env,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,  # its own group, as make's is
        )
        marks = (str(home), f"-p {port}")
        try:
            wait_until(
                lambda: b"starting the simulated Baxter" in out.read_bytes() or demo.poll() is not None,
                60,
                "the demo to start its launch",
            )
            assert demo.poll() is None, out.read_text()
            wait_until(lambda: any("roslaunch" in c for c in _running(marks)), 30, "roslaunch to start")
            os.killpg(demo.pid, signal.SIGTERM)  # the whole group, while the simulator starts
            rc = demo.wait(60)
        finally:
            if demo.poll() is None:
                os.killpg(demo.pid, signal.SIGKILL)
    deadline = time.monotonic() + 10.0  # the nodes' exits are reaped by now, give /proc a moment
    while _running(marks) and time.monotonic() < deadline:
        time.sleep(0.2)
    left = _running(marks)
    for line in left:  # never leave them to the next test
        os.kill(int(line.split(":")[0]), signal.SIGKILL)
    assert rc == 0, out.read_text()  # a stop, not a death by the signal (-15)
    assert left == [], f"left running after the SIGTERM: {left}\n{out.read_text()[-2000:]}"
