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


def place_object(name: str, x: float, y: float, timeout: float = 10.0) -> str:
    """Move a simulated object by hand onto the table at (x, y) (tests and benchmarks only)."""
    from iropro_msgs.srv import PlaceObject

    service = "/baxter_sim/place_object"
    rospy.wait_for_service(service, timeout=timeout)
    resp = rospy.ServiceProxy(service, PlaceObject)(name=name, x=x, y=y)
    if not resp.success:
        raise RuntimeError(f"{service}: {resp.message}")
    return resp.message
