"""Sim time, a held clock (``robot/sim_lease.py`` :class:`Hold`) and what still happens while it is held.

* The simulator renders a requested cloud while held (``baxter_sim/ros_kinect.py``
  ``serve_requests``): a process that holds the clock while it detects gets its cloud, stamped at
  or after its request, and the clock has not moved.
* A wait for the robot inside a hold lifts it (``SimLease.waiting``, used by ``robot/wait.py``):
  the clock runs, and the simulator never has to give the lease up as stuck (2 s of wall clock);
  so does a motion (its pacer). After either, the hold stands the clock where it got to.
* Slow-changing state topics (``/robot/state``, the grippers' state, an arm's endpoint state) come
  when they change and every 50 ms of sim time otherwise (``baxter_sim/ros_bridge.py``
  :class:`OnChange`), and at every held repeat; joint states stay at every tick. A moving arm's
  endpoint state comes every tick, the resting arm's at 20 Hz.
"""

from __future__ import annotations

from pathlib import Path

from simfixtures import beside_sim_time_sim, sim_node_prelude

SCRIPT = (
    sim_node_prelude("held")
    + r"""
from baxter_core_msgs.msg import AssemblyState, EndEffectorState, EndpointState
from sensor_msgs.msg import JointState, PointCloud2
from std_srvs.srv import Trigger
from iropro_baxter.robot.sim_lease import clock_held, hold_sim_lease
from iropro_baxter.robot.wait import wait_for
lease = hold_sim_lease()
from iropro_msgs.msg import SimLease
reported = []   # the times this process's lease reported: never back, holds or not
rospy.Subscriber("/baxter_sim/lease", SimLease,
                 lambda m: reported.append(m.observed.to_sec()) if m.holder == rospy.get_name() else None, queue_size=1000)
clouds, grip, state, joints = [], [], [], []
ends = {"left": [], "right": []}
for side in ends:
    rospy.Subscriber(f"/robot/limb/{side}/endpoint_state", EndpointState,
                     lambda m, s=side: ends[s].append((m.header.stamp.to_sec(), m.pose.position.x)), queue_size=500)
rospy.Subscriber("/camera/depth_registered/points", PointCloud2, lambda m: clouds.append(m.header.stamp.to_sec()), queue_size=5)
rospy.Subscriber("/robot/end_effector/left_gripper/state", EndEffectorState, lambda m: grip.append((m.timestamp.to_sec(), m.position)), queue_size=500)
rospy.Subscriber("/robot/state", AssemblyState, lambda m: state.append(rospy.get_time()), queue_size=500)
rospy.Subscriber("/robot/joint_states", JointState, lambda m: joints.append(m.header.stamp.to_sec()), queue_size=500)
wait_for(lambda: rospy.get_time() > 1.0 and grip and state and joints, 60, "the simulator's clock and state")
rospy.wait_for_service("/camera/render", 30)
render = rospy.ServiceProxy("/camera/render", Trigger)
time.sleep(0.5)
out = {}
# 1. a render while held: the cloud comes, stamped at or after the request; the clock stands
with clock_held():
    c0 = rospy.get_time()
    n = len(clouds)
    resp = render()
    end = time.monotonic() + 10
    while len(clouds) == n and time.monotonic() < end:   # a plain wall-clock poll: no wait_for here
        time.sleep(0.01)
    time.sleep(0.3)
    out["render"] = {"success": resp.success, "clouds": len(clouds) - n,
                     "stamp_after_request": (clouds[-1] - c0) if len(clouds) > n else None,
                     "clock_moved": rospy.get_time() - c0}
# 2. a wait for sim time to pass, inside a hold: it lifts the hold
with clock_held():
    c1, w1 = rospy.get_time(), time.monotonic()
    wait_for(lambda: rospy.get_time() >= c1 + 0.5, 20, "half a second of sim time")
    out["wait"] = {"sim": rospy.get_time() - c1, "wall": time.monotonic() - w1}
    c2 = rospy.get_time()
    time.sleep(0.5)   # computing again: the hold counts from where the wait got to
    out["wait"]["after"] = rospy.get_time() - c2
# 3. rates over 2 s of sim time at rest, then while the claw closes
t0 = rospy.get_time()
g0, s0, j0, l0, r0 = len(grip), len(state), len(joints), len(ends["left"]), len(ends["right"])
wait_for(lambda: rospy.get_time() >= t0 + 2.0, 30, "two seconds of sim time")
out["rest"] = {"grip": len(grip) - g0, "state": len(state) - s0, "joints": len(joints) - j0,
               "left_end": len(ends["left"]) - l0, "right_end": len(ends["right"]) - r0}
from iropro_baxter import compose
io = compose.ros_robot_io()   # enabled, grippers calibrated
t_first = rospy.get_time()
io.gripper_of("left")   # connects with the clock held, then waits for its first state (<= 50 ms)
out["first_use_sim"] = rospy.get_time() - t_first
acks = []
for _ in range(3):
    t_open = rospy.get_time()
    io.gripper("left", False)     # open (it is): only the acknowledgement is waited for
    acks.append(rospy.get_time() - t_open)
out["open_ack_sim"] = max(acks); out["acks"] = acks
g1 = len(grip)
io.gripper("left", True)      # the claw closes on nothing
moving = grip[g1:]
out["closing"] = {"n": len(moving), "first_position": moving[0][1] if moving else None,
                  "last_position": moving[-1][1] if moving else None}
# 4. the left arm moves: its endpoint state comes every tick, the resting right arm's at 20 Hz
from iropro_baxter.core import baxter as rm
from iropro_baxter.core.ports import ArmTrajectory
from iropro_baxter.core.trajectory import time_parameterize
names = tuple(rm.arm_joint_names("left"))
here = [io.joint_angles("left")[n] for n in names]
there = [v + 0.3 for v in here]
motion = ArmTrajectory("left", names, time_parameterize([tuple(here), tuple(there)], 0.3), "test")
l1, r1, t1 = len(ends["left"]), len(ends["right"]), rospy.get_time()
io.follow_trajectory("left", motion)
xs = [x for _t, x in ends["left"][l1:]]
out["arm_moving"] = {"sim": rospy.get_time() - t1, "left_end": len(xs), "right_end": len(ends["right"]) - r1,
                     "left_x_span": max(xs) - min(xs) if xs else 0.0}
# 5. a motion inside a hold runs (its pacer counts, not the hold); after it the clock stands again
back = ArmTrajectory("left", names, time_parameterize([tuple(there), tuple(here)], 0.3), "test")
with clock_held():
    t2 = rospy.get_time()
    io.follow_trajectory("left", back)
    t3 = rospy.get_time()
    time.sleep(0.5)
    out["held_motion"] = {"sim": t3 - t2, "planned": back.duration, "after": rospy.get_time() - t3}
time.sleep(0.3)
out["lease_back"] = max([a - b for a, b in zip(reported, reported[1:])] + [0.0])
out["lease_reports"] = len(reported)
print("RESULT " + json.dumps(out), flush=True)
"""
)


def test_a_held_clock_still_renders_lets_waits_pass_and_slow_topics_come_on_change(tmp_path: Path) -> None:
    out, log = beside_sim_time_sim(tmp_path, SCRIPT, launch=("kinect_rate:=0",))
    print(out)
    r = out["render"]
    assert r["success"] and r["clouds"] == 1, r  # rendered while held (no tick needed)
    assert r["stamp_after_request"] is not None and r["stamp_after_request"] >= 0.0, r
    assert r["clock_moved"] <= 0.06, r  # the lead (40 ms) + rounding: the world stood still
    w = out["wait"]
    assert w["sim"] >= 0.5, w
    assert "is stuck" not in log, log[-3000:]  # the hold was lifted, not given up after 2 s
    assert w["after"] <= 0.06, w  # and holds again from the time the wait reached
    h = out["held_motion"]
    assert h["sim"] >= h["planned"] and h["after"] <= 0.06, h
    # a hold taken before a wait or a motion counts from the time reached, not its entry's: the
    # lease never reports more than the lead back (a pacer reports its set-point less the lead)
    assert out["lease_reports"] > 50 and out["lease_back"] <= 0.04 + 1e-6, out
    rest = out["rest"]
    assert rest["joints"] >= 190, rest  # every tick (100 Hz of sim time)
    assert 30 <= rest["grip"] <= 60 and 30 <= rest["state"] <= 60, rest  # 20 Hz while nothing changes
    assert 30 <= rest["left_end"] <= 60 and 30 <= rest["right_end"] <= 60, rest
    # a new gripper connects its topics with the clock held, then waits for its first state: 1.6 s
    # of sim time went by before, at its first command's acknowledgement (that command had been
    # sent before the simulator was connected, and only its repeat got through)
    assert out["first_use_sim"] <= 0.3 and out["open_ack_sim"] <= 0.3, out
    c = out["closing"]
    assert c["n"] >= 10, c  # every tick while the fingers move
    assert c["last_position"] < c["first_position"], c
    m = out["arm_moving"]
    ticks = m["sim"] / 0.01
    assert m["left_x_span"] > 0.01, m  # the motion did move the endpoint
    assert m["left_end"] >= 0.8 * ticks, m  # a moving arm's endpoint state: every tick
    assert m["right_end"] <= 0.3 * ticks + 2, m  # the resting arm's: 20 Hz
