"""Sim-time leases over ROS (issue 17 item 9): baxter_sim does not run ahead of a client that holds one.

A holder process (``iropro_baxter.robot.sim_lease.hold_sim_lease``) is starved for real: SIGSTOP
for 0.6 s, five times. The simulator must hold ``/clock`` within its 40 ms lead while the holder
is stopped (without leases it ran on at 10-30x real time: seconds of sim time per stop), run at
full speed in between, let a lease silent for longer than its 2 s grace expire (a frozen client
must not freeze the world; also after ``kill -9``), take it back when the client wakes up, and
end it at once when the client shuts down. A driver process (not a holder) watches ``/clock`` and prints the numbers;
this runs on its own roscore and sim-time simulator. In wall-clock mode nothing of this exists.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from simfixtures import beside_sim_time_sim, sim_node_prelude

pytestmark = pytest.mark.ros

HOLDER = r"""
import rospy
from rosgraph_msgs.msg import Clock
rospy.init_node("starved")
from iropro_baxter.robot.sim_lease import hold_sim_lease
assert hold_sim_lease() is not None
seen = {"last": None, "jump": 0.0}
def on_clock(m):
    t = m.clock.to_sec()
    if seen["last"] is not None and t > seen["last"]:
        seen["jump"] = max(seen["jump"], t - seen["last"])
    seen["last"] = t
rospy.Subscriber("/clock", Clock, on_clock, queue_size=1)
rospy.on_shutdown(lambda: print(f"MAXJUMP {seen['jump']:.4f}", flush=True))
rospy.spin()
"""

DRIVER = r"""
import json, os, signal, subprocess, sys, time
import rospy
from rosgraph_msgs.msg import Clock
from iropro_msgs.msg import SimLease
rospy.init_node("driver", disable_signals=True)   # watches, holds no lease
clock = [None]
rospy.Subscriber("/clock", Clock, lambda m: clock.__setitem__(0, m.clock.to_sec()), queue_size=1)
leases = []
rospy.Subscriber("/baxter_sim/lease", SimLease, lambda m: leases.append((m.holder, m.release)), queue_size=None)
def wait(pred, timeout, what):
    end = time.monotonic() + timeout
    while not pred():
        if time.monotonic() > end:
            raise SystemExit(f"timed out waiting for {what}")
        time.sleep(0.01)
wait(lambda: clock[0] is not None, 90, "/clock")
holder = subprocess.Popen([sys.executable, "-c", sys.argv[1]], stdout=subprocess.PIPE, text=True)
wait(lambda: ("/starved", False) in leases, 60, "the holder's lease")
time.sleep(1.0)
out = {"stopped": [], "running": []}
for _ in range(5):                       # starved: the clock must stand within the lead
    os.kill(holder.pid, signal.SIGSTOP)
    time.sleep(0.05); c0 = clock[0]
    time.sleep(0.6); c1 = clock[0]
    os.kill(holder.pid, signal.SIGCONT)
    time.sleep(0.4); c2 = clock[0]
    out["stopped"].append(c1 - c0); out["running"].append(c2 - c1)
os.kill(holder.pid, signal.SIGSTOP)      # frozen past the grace: the lease expires
time.sleep(0.3); a = clock[0]
time.sleep(1.2); b = clock[0]
time.sleep(1.9); c = clock[0]
out["frozen_before_grace"] = b - a; out["after_grace"] = c - b
n = len(leases)
os.kill(holder.pid, signal.SIGCONT)
wait(lambda: ("/starved", False) in leases[n:], 30, "the lease taken again")
time.sleep(1.0)
holder.send_signal(signal.SIGINT)        # a clean shutdown releases the lease at once
out["holder_out"] = holder.communicate(timeout=30)[0]
out["released"] = ("/starved", True) in leases
e = clock[0]; time.sleep(0.5); out["after_release"] = clock[0] - e
n = len(leases)                          # kill -9 of a holder: the world runs on after the grace
killed = subprocess.Popen([sys.executable, "-c", sys.argv[1]], stdout=subprocess.DEVNULL)
wait(lambda: ("/starved", False) in leases[n:], 60, "the second holder's lease")
time.sleep(0.5)
killed.kill(); killed.wait()
time.sleep(0.3); f = clock[0]
time.sleep(3.0); out["after_kill"] = clock[0] - f
print("RESULT " + json.dumps(out), flush=True)
"""


def test_a_starved_lease_holder_holds_the_clock(tmp_path: Path) -> None:
    r, log = beside_sim_time_sim(tmp_path, DRIVER, HOLDER)
    print(r)  # the numbers, for the reliability table (pytest -s)
    # stopped 0.6 s of wall clock: /clock moved at most the lead (40 ms) + one tick of rounding
    assert max(r["stopped"]) <= 0.051, r
    assert min(r["running"]) > 0.5, r  # and ran on (> 1.25x real time) as soon as the holder ran
    assert r["frozen_before_grace"] <= 0.051, r
    assert r["after_grace"] > 1.0, r  # the frozen holder's lease expired: the world runs on
    assert "lease of /starved expired" in log and log.count("lease taken by /starved") == 3, log[-3000:]
    assert r["released"] and "lease released by /starved" in log, r
    assert r["after_release"] > 0.2, r  # not held until the grace ran out
    assert r["after_kill"] > 1.0 and log.count("lease of /starved expired") == 2, r  # kill -9: expired too
    jump = float(r["holder_out"].split("MAXJUMP")[1].split()[0])
    assert jump <= 0.051 or jump > 1.0, r  # > 1 s only across the expiry (the 3.4 s freeze)


def test_wall_clock_mode_has_no_leases(sim, ros_node: str) -> None:  # type: ignore[no-untyped-def]
    """On a wall-clock simulator (like a real robot) taking a lease does nothing and the
    simulator does not listen for leases at all."""
    import rosgraph

    from iropro_baxter.robot.sim_lease import LEASE_TOPIC, hold_sim_lease

    assert hold_sim_lease() is None
    _pubs, subs, _srvs = rosgraph.Master("/probe").getSystemState()
    assert LEASE_TOPIC not in [topic for topic, _nodes in subs]


STREAMER = (
    sim_node_prelude("streamer")
    + r"""
assert not rospy.rostime.is_wallclock()
from iropro_baxter import compose
from iropro_baxter.core import baxter as rm
from iropro_baxter.core.ports import ArmTrajectory
from iropro_baxter.core.trajectory import time_parameterize
io = compose.ros_robot_io()                      # takes this process's lease
names = tuple(rm.arm_joint_names("left"))
out = []
for k in range(3):
    here = [io.joint_angles("left")[n] for n in names]
    there = [v + (0.25 if k % 2 == 0 else -0.25) for v in here]
    there[0] += 0.2 if k % 2 == 0 else -0.2
    motion = ArmTrajectory("left", names, time_parameterize([tuple(here), tuple(there)], 0.3), "test")
    t0, w0 = rospy.get_time(), time.monotonic()
    io.follow_trajectory("left", motion)
    out.append({"planned": motion.duration, "sim": rospy.get_time() - t0, "wall": time.monotonic() - w0})
print("RESULT " + json.dumps(out), flush=True)
"""
)


def test_a_streamed_trajectory_takes_its_planned_time_in_sim_time(tmp_path: Path) -> None:
    """Under sim time the set-point stream paces the simulator (robot/sim_lease.py ``pace``): a
    motion takes its planned duration of sim time plus the arrival wait, not a multiple of it
    (the free-running simulator passed ~5-15 ticks per 10 ms wall tick of the stream, which
    advanced at most two ticks of plan: a 2 s motion took 10-20 s of sim time)."""
    moves, _ = beside_sim_time_sim(tmp_path, STREAMER)
    print(moves)
    for m in moves:
        assert m["planned"] > 1.0, m
        # planned time + arrival within the SDK threshold (a few ticks) + one tick per set-point late
        assert m["planned"] <= m["sim"] <= 1.15 * m["planned"] + 0.3, m


QUICK_EXIT = r"""
import rospy, time
rospy.init_node("quick", disable_signals=True)
from iropro_baxter.robot.sim_lease import hold_sim_lease
from iropro_testbed.scenario.runner import _exit_now
assert hold_sim_lease() is not None
time.sleep(1.0)
_exit_now(3)
"""

EXIT_DRIVER = r"""
import json, subprocess, sys, time
import rospy
from rosgraph_msgs.msg import Clock
from iropro_msgs.msg import SimLease
rospy.init_node("driver", disable_signals=True)
clock = [None]
rospy.Subscriber("/clock", Clock, lambda m: clock.__setitem__(0, m.clock.to_sec()), queue_size=1)
leases = []
rospy.Subscriber("/baxter_sim/lease", SimLease, lambda m: leases.append((m.holder, m.release)), queue_size=None)
end = time.monotonic() + 90
while clock[0] is None and time.monotonic() < end:
    time.sleep(0.01)
t0 = time.monotonic()
code = subprocess.run([sys.executable, "-c", sys.argv[1]], timeout=60).returncode
exit_s = time.monotonic() - t0
e = clock[0]; time.sleep(0.5)
print("RESULT " + json.dumps({"code": code, "exit_s": exit_s, "held": ("/quick", False) in leases,
      "released": ("/quick", True) in leases, "after": clock[0] - e}), flush=True)
"""


def test_a_scenario_process_ending_without_rospy_shutdown_releases_its_lease(tmp_path: Path) -> None:
    """The scenario runner's child ends with ``_exit_now`` (no rospy shutdown: 0.6-1.0 s saved
    per run): its exit code is kept, its clock lease is released at once (the simulator does not
    wait out the 2 s grace for it)."""
    r, log = beside_sim_time_sim(tmp_path, EXIT_DRIVER, QUICK_EXIT)
    assert r["code"] == 3 and r["held"] and r["released"], r
    assert "lease released by /quick" in log, log[-3000:]
    assert r["after"] > 0.2, r  # the clock runs on at once


PLAYER = (
    sim_node_prelude("player")
    + r"""
import os, threading
from actionlib_msgs.msg import GoalStatus
from sensor_msgs.msg import JointState
from iropro_baxter import compose
from iropro_baxter.core import baxter as rm
from iropro_baxter.core.ports import ArmTrajectory
from iropro_baxter.core.trajectory import time_parameterize
from iropro_baxter.robot.limb import MotionHalted
from iropro_baxter.robot.sim_lease import clock_held
io = compose.ros_robot_io()
names = tuple(rm.arm_joint_names("left"))
states, seen, stamps = [], [], []
def on_state(m):
    states.append(m.status); stamps.append(m.goal_id.stamp.to_sec())
rospy.Subscriber("/baxter_sim/limb/left/stream_state", GoalStatus, on_state, queue_size=50)
def on_joints(m):
    pos = dict(zip(m.name, m.position)); vel = dict(zip(m.name, m.velocity))
    seen.append((time.monotonic(), m.header.stamp.to_sec(), [pos[n] for n in names], max(abs(vel[n]) for n in names)))
rospy.Subscriber("/robot/joint_states", JointState, on_joints, queue_size=100)
def motion(sign, seconds=0.0):
    here = [io.joint_angles("left")[n] for n in names]
    there = [v + sign * 0.3 for v in here]
    return ArmTrajectory("left", names, time_parameterize([tuple(here), tuple(there)], 0.3), "test")
io.follow_trajectory("left", motion(1)); io.follow_trajectory("left", motion(-1))  # connect first
out = {"moves": []}
for k, mode in enumerate(["1", "0", "1", "0"]):   # back and forth: each pair starts at the same place
    os.environ["IROPRO_SIM_STREAM"] = mode
    m = motion(1 if k % 2 == 0 else -1)
    n0, s0, t0 = len(seen), len(states), rospy.get_time()
    io.follow_trajectory("left", m)
    t1 = rospy.get_time()
    path = [q for _w, t, q, _v in seen[n0:] if t0 <= t <= t1]
    planned = [m.trajectory.at(i * 0.01).positions for i in range(int(m.duration / 0.01) + 2)]
    off = max(min(max(abs(a - b) for a, b in zip(q, p)) for p in planned) for q in path)
    out["moves"].append({"mode": mode, "planned": m.duration, "sim": t1 - t0, "off_path": off,
                         "played": GoalStatus.SUCCEEDED in states[s0:]})
    os.environ["IROPRO_SIM_STREAM"] = "1"
    io.follow_trajectory("left", motion(-1 if k % 2 == 0 else 1))  # back to the pair's start
# a halt while the simulator plays a stream: it ends the stream, the arm holds
long = motion(1)
err = []
def run():
    try:
        io.follow_trajectory("left", long)
    except MotionHalted as e:
        err.append(str(e))
s0 = len(states)
th = threading.Thread(target=run); th.start()
t0 = rospy.get_time()
while rospy.get_time() < t0 + 0.4 * long.duration:
    time.sleep(0.002)
io.halt("left"); th.join(30)
t_halt = rospy.get_time()
# the sim time at which the simulator applied the hold (its PREEMPTED state's stamp): on a loaded
# machine the hold can reach it after this process has seen the halt
t_hold = max([t for st, t in zip(states[s0:], stamps[s0:]) if st == GoalStatus.PREEMPTED] or [t_halt])
while rospy.get_time() < max(t_halt, t_hold) + 0.6:
    time.sleep(0.002)
io.resume("left")
# the hold is the angles this process had seen, which under load are older than the simulator's
# (0.1-0.13 rad/s 0.2 s after it beside 3 burners): the arm turns back to them, then holds
after = [v for _w, t, _q, v in seen if t >= max(t_halt, t_hold) + 0.4]
out["halt"] = {"raised": err, "states": states[s0:], "speed_after": max(after), "peak": max(v for _w, t, _q, v in seen if t0 <= t <= t_halt)}
# a held clock stands still, and the robot's state topics keep coming on the wall clock
n0, c0 = len(seen), rospy.get_time()
with clock_held():
    time.sleep(1.6)
    out["hold"] = {"clock_moved": rospy.get_time() - c0, "states_during": len(seen) - n0}
print("RESULT " + json.dumps(out), flush=True)
"""
)


def test_the_simulator_plays_a_motion_as_the_stream_would_and_a_halt_ends_it(tmp_path: Path) -> None:
    """Sim time: the simulator plays the stream's set-points itself (``baxter_sim/ros_stream.py``).
    The same motion played and streamed tick by tick takes the same sim time (give or take the
    simulator's lead) and stays on the planned path; ``IROPRO_SIM_STREAM=0`` streams; a halt ends a played stream (PREEMPTED) and the
    arm holds; a held clock (``sim_lease.clock_held``) stands still while the state topics repeat."""
    out, _ = beside_sim_time_sim(tmp_path, PLAYER)
    print(out)
    played, streamed = out["moves"][0::2], out["moves"][1::2]
    assert all(m["played"] for m in played) and not any(m["played"] for m in streamed), out
    for p, s in zip(played, streamed):
        # the simulator runs up to its 40 ms lead ahead of the client: the played stream may start
        # that much later, and its end be seen that much later, than the lockstep stream's. The
        # lockstep stream (the fallback) may take longer instead: under make test's load its end
        # came 0.19 s of sim time after the played one's (the client's polls, each a lead apart)
        assert p["sim"] - s["sim"] <= 2 * 0.04 + 0.1, (p, s)
        assert s["planned"] <= s["sim"] <= s["planned"] + 0.5, s
        assert p["planned"] <= p["sim"] <= p["planned"] + 0.3, p
        # played: the plan's own set-points, one per tick (0.002 rad behind the path, load or not);
        # the lockstep stream lags more, and more under load (0.007-0.023 rad seen)
        assert p["off_path"] < 0.005 and p["off_path"] <= s["off_path"] + 0.001, (p, s)
    halt = out["halt"]
    assert halt["raised"] and "halted" in halt["raised"][0], halt
    assert 2 in halt["states"], halt  # GoalStatus.PREEMPTED
    # holding 0.4 s after the simulator applied the hold (tests/ros/test_safety.py times the stop itself)
    assert halt["speed_after"] < 0.1 < halt["peak"], halt
    assert out["hold"]["clock_moved"] <= 0.06, out["hold"]
    assert out["hold"]["states_during"] >= 2, out["hold"]


AWAITED = r"""
import rospy, time
rospy.init_node("awaited", disable_signals=True)
from iropro_baxter.robot.sim_lease import hold_sim_lease
assert hold_sim_lease() is not None
t0 = rospy.get_time()
end = time.monotonic() + 30
while rospy.get_time() < t0 + 1.0 and time.monotonic() < end:   # one second of sim time passes
    time.sleep(0.01)
print("SAW", rospy.get_time() - t0, flush=True)
"""

AWAIT_DRIVER = r"""
import json, subprocess, sys, time
import rospy
from rosgraph_msgs.msg import Clock
rospy.init_node("driver", disable_signals=True)   # watches, holds no lease
clock = [None]
rospy.Subscriber("/clock", Clock, lambda m: clock.__setitem__(0, m.clock.to_sec()), queue_size=1)
end = time.monotonic() + 90
while clock[0] is None and time.monotonic() < end:   # latched: the standing clock is seen at once
    time.sleep(0.01)
out = {"first": clock[0]}
time.sleep(1.0); out["before"] = clock[0]          # nobody yet: the clock stands
runs = []
for _ in range(2):
    r = subprocess.run([sys.executable, "-c", sys.argv[1]], capture_output=True, text=True, timeout=120)
    runs.append(float(r.stdout.split("SAW")[1].split()[0]) if "SAW" in r.stdout else r.stderr[-1500:])
    c = clock[0]; time.sleep(1.0); runs.append(clock[0] - c)   # between two: it stands again
out["runs"] = runs
print("RESULT " + json.dumps(out), flush=True)
"""


def test_the_clock_stands_while_the_awaited_client_has_no_lease(tmp_path: Path) -> None:
    """``lease_await:=/awaited`` (``iropro run`` names its scenario process): the clock stands
    from the start until that client has taken its lease, runs while it holds it, and stands again
    once it has gone, until the next one comes; ``/clock`` is latched, so a client that connects
    to a standing clock learns the time (and can take the lease the clock waits for)."""
    r, log = beside_sim_time_sim(tmp_path, AWAIT_DRIVER, AWAITED, launch=("kinect:=false", "lease_await:=/awaited"))
    print(r)
    assert r["first"] is not None and r["first"] <= 0.011 and r["before"] == r["first"], r
    saw1, between1, saw2, between2 = r["runs"]
    assert saw1 >= 1.0 and saw2 >= 1.0, r  # each client's second of sim time passed
    assert between1 <= 0.06 and between2 <= 0.06, r  # nothing ran on without it
    assert log.count("lease taken by /awaited") == 2 and log.count("lease released by /awaited") == 2, log[-3000:]
    # the standing clock says why, once per wait: at start and after each of the two clients
    assert log.count("the clock stands: waiting for a lease from /awaited (at most 30 s") == 3, log[-3000:]
