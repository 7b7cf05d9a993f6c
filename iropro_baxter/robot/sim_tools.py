"""Test-and-benchmark-only services of baxter_sim: ground truth and scene reset.

Perception, planning and execution never call these (a real Baxter has no ground truth); tests,
benchmarks and the scenario runner use them to check what physically happened.
"""

from __future__ import annotations

import json
from typing import Any

import rospy
from std_srvs.srv import Trigger

GROUND_TRUTH = "/baxter_sim/ground_truth"
RESET = "/baxter_sim/reset"


def _trigger(name: str, timeout: float) -> str:
    rospy.wait_for_service(name, timeout=timeout)
    resp = rospy.ServiceProxy(name, Trigger)()
    if not resp.success:
        raise RuntimeError(f"{name}: {resp.message}")
    return resp.message


def ground_truth(timeout: float = 10.0) -> dict[str, Any]:
    """Objects (type, position, orientation xyzw, dims), contacts, grasped object per arm, joints."""
    return json.loads(_trigger(GROUND_TRUTH, timeout))


def reset_sim(timeout: float = 10.0) -> None:
    """Put the simulator back to its scene's start (robot disabled, arms at neutral)."""
    _trigger(RESET, timeout)
