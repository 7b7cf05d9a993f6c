"""Sim-time mode: /clock starts at 0 and runs at ~rate_factor x the wall clock (a launch arg).

Runs its own master (the session's probe node keeps wall time) with `sim.launch sim_time:=true`.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from iropro_testbed.rosproc import PrivateMaster

pytestmark = pytest.mark.ros

PROBE = r"""
import sys, time, rospy
from rosgraph_msgs.msg import Clock
rospy.init_node("clock_probe", disable_signals=True)   # not a sim-time node itself
first = rospy.wait_for_message("/clock", Clock, timeout=60).clock.to_sec(); t_first = time.time()
w0 = time.monotonic(); c0 = rospy.wait_for_message("/clock", Clock, timeout=5).clock.to_sec()
time.sleep(3.0)
c1 = rospy.wait_for_message("/clock", Clock, timeout=5).clock.to_sec(); w1 = time.monotonic()
print(f"RESULT {first} {t_first} {(c1 - c0) / (w1 - w0)} {rospy.get_param('/use_sim_time')}")
"""


def test_clock_from_zero_and_faster_than_real_time(tmp_path: Path) -> None:
    with PrivateMaster(tmp_path) as master:
        t_launch = time.time()
        sim = subprocess.Popen(
            ["roslaunch", "iropro_baxter", "sim.launch", "sim_time:=true", "tf:=false", "rate_factor:=3.0"],
            env=master.env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        try:
            env = dict(master.env)
            out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, timeout=120)
            line = [l for l in out.stdout.splitlines() if l.startswith("RESULT")]
            assert line, out.stdout + out.stderr
            first, t_first, rtf, use_sim_time = line[0].split()[1:]
            # /clock started at 0: what we first saw cannot exceed 3x the wall time since launch
            assert 0.0 <= float(first) <= 3.0 * (float(t_first) - t_launch) + 0.1
            assert 2.5 < float(rtf) < 3.2, f"rate_factor 3 gave {float(rtf):.2f}x real time"
            assert use_sim_time == "True"
        finally:
            import os
            import signal

            os.killpg(sim.pid, signal.SIGINT)
            sim.wait(20)
