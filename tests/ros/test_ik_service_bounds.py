"""The SDK IK service under large requests, on the session simulator (issue 17 item 3).

Before: a 1000-pose request failed after 10 s with an empty error message, held up every other
client meanwhile, and dropped /robot/joint_states to 64 Hz (IK shared the physics thread's GIL).
Now: more than MAX_POSES poses are answered invalid at once (one entry per pose), a request
ends within its budget, other clients are served in turn, and joint_states keep their 100 Hz.
"""

from __future__ import annotations

import threading
import time
from typing import Any

import pytest
import rospy
from baxter_core_msgs.srv import SolvePositionIK, SolvePositionIKRequest
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from baxter_sim.ik_worker import MAX_POSES, REQUEST_BUDGET_S
from iropro_testbed.rosproc import Proc

pytestmark = pytest.mark.ros
SERVICE = "/ExternalTools/{}/PositionKinematicsNode/IKService"
REACHABLE = (0.7, 0.3, 0.1)
HARD = (0.7, 0.9, 0.4)  # within the reach bound, no solution: every seed is tried (~50 ms)


def _request(n: int, xyz: tuple[float, float, float]) -> Any:
    req = SolvePositionIKRequest()
    for _ in range(n):
        ps = PoseStamped()
        ps.header.frame_id = "base"
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = xyz
        ps.pose.orientation.y = 1.0
        req.pose_stamp.append(ps)
    return req


def _call(side: str, req: Any) -> tuple[float, Any]:
    name = SERVICE.format(side)
    rospy.wait_for_service(name, 5.0)
    t = time.monotonic()
    resp = rospy.ServiceProxy(name, SolvePositionIK)(req)
    return time.monotonic() - t, resp


def test_a_thousand_poses_are_answered_invalid_at_once(fresh_sim: Proc) -> None:
    took, resp = _call("left", _request(1000, REACHABLE))
    assert took < 2.0, took
    assert len(resp.isValid) == len(resp.joints) == 1000 and not any(resp.isValid)
    assert fresh_sim.alive()


def test_joint_states_and_other_clients_are_unaffected_by_a_large_request(fresh_sim: Proc) -> None:
    stamps: list[float] = []
    sub = rospy.Subscriber("/robot/joint_states", JointState, lambda m: stamps.append(time.monotonic()))
    try:
        time.sleep(1.0)
        big: dict[str, Any] = {}
        th = threading.Thread(target=lambda: big.update(r=_call("right", _request(MAX_POSES, HARD))))
        t0 = time.monotonic()
        th.start()
        time.sleep(0.5)
        small_s, small = _call("left", _request(1, REACHABLE))
        th.join()
        t1 = time.monotonic()
    finally:
        sub.unregister()
    took, resp = big["r"]
    assert took < REQUEST_BUDGET_S + 1.0, took  # the budget bounds the reply
    assert len(resp.isValid) == MAX_POSES
    assert list(small.isValid) == [True] and small_s < 1.0, small_s
    rate = sum(1 for s in stamps if t0 <= s < t1) / (t1 - t0)
    assert rate >= 90.0, f"/robot/joint_states at {rate:.1f} Hz while a {MAX_POSES}-pose IK request ran"
