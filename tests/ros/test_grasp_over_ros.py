"""Grasp physics through the SDK interfaces: suction lifts a CUBE, the claw lifts a ROOF by 10 cm.

Everything goes through ROS as a user's program would (IK service, joint commands, gripper
commands); only the check reads the simulator's test-only ground truth.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from iropro_baxter.core.geometry import top_down
from iropro_baxter.robot import IK, Gripper, Limb, Robot
from iropro_baxter.robot.motion import linear_move, move_to_pose
from iropro_testbed.sim_tools import ground_truth

pytestmark = pytest.mark.ros


def _pick_and_lift(side: str, obj: str, grasp_dz: float, yaw: float) -> tuple[float, float, float]:
    """Open, go above, descend, grip, lift 10 cm. Returns the object's position after the lift."""
    Robot().enable()
    limb, ik, grip = Limb(side), IK(), Gripper(side)
    limb.set_speed_ratio(0.6)
    grip.calibrate()
    assert grip.open(block=True)
    x, y, z = ground_truth()["objects"][obj]["position"]
    q = top_down(yaw)
    above, at = (x, y, z + grasp_dz + 0.12), (x, y, z + grasp_dz)
    move_to_pose(limb, ik, above, q)
    linear_move(limb, ik, above, at, q)
    assert grip.close(block=True), f"{side} gripper did not close on {obj}"
    assert grip.gripping() or grip.vacuum()
    linear_move(limb, ik, at, (x, y, z + grasp_dz + 0.10), q)
    gt = ground_truth()
    assert gt["grasped"][side] == obj
    return tuple(gt["objects"][obj]["position"])  # type: ignore[return-value]


def test_suction_lifts_cube_10cm_and_holds_through_fast_move(fresh_sim) -> None:
    z0 = ground_truth()["objects"]["cube1"]["position"][2]
    pos = _pick_and_lift("right", "cube1", grasp_dz=0.025, yaw=0.0)  # cup on the top face
    assert pos[2] - z0 == pytest.approx(0.10, abs=0.015)
    right = Limb("right")
    right.set_speed_ratio(1.0)
    q = right.joint_angles()
    right.move_to_joint_positions({"right_s0": q["right_s0"] + 0.5}, timeout=10.0)
    gt = ground_truth()
    assert gt["grasped"]["right"] == "cube1"
    ep = np.array(right.endpoint_pose()[0])
    assert np.linalg.norm(np.array(gt["objects"]["cube1"]["position"]) - ep) < 0.05
    assert Gripper("right").open(block=True)
    rospy_sleep(1.0)
    gt = ground_truth()
    assert gt["grasped"]["right"] is None
    assert gt["objects"]["cube1"]["position"][2] < z0 + 0.02  # dropped back onto the table


def test_claw_lifts_roof_10cm(fresh_sim) -> None:
    x, y, z0 = ground_truth()["objects"]["roof1"]["position"]
    pos = _pick_and_lift("left", "roof1", grasp_dz=0.0, yaw=-math.pi / 2)  # fingers across the 4 cm side
    assert pos[2] - z0 == pytest.approx(0.10, abs=0.015)
    assert Gripper("left").gripping()
    # the simulator's log says where the claw closed and what it touched (a missed grasp, told apart)
    import re

    closes = re.findall(
        r"left claw closes at endpoint \(([-\d.]+), ([-\d.]+), ([-\d.]+)\).*touching (\S+)", fresh_sim.output()
    )
    assert closes, fresh_sim.output()[-2000:]
    cx, cy, cz, touching = closes[-1]
    assert np.hypot(float(cx) - x, float(cy) - y) < 0.01 and abs(float(cz) - z0) < 0.01


def rospy_sleep(seconds: float) -> None:
    import rospy

    rospy.sleep(seconds)


def test_a_suction_close_over_nothing_reports_no_grasp(fresh_sim) -> None:
    """The product's close (``RosRobotIO.gripper``) with the cup in the air: no seal within
    ``SUCTION_SEAL_TIMEOUT``, so it reports nothing held (and the cup stops sucking on open)."""
    from iropro_baxter.robot.io import RosRobotIO

    io = RosRobotIO()
    assert io.gripper("right", True) is False
    assert ground_truth()["grasped"]["right"] is None
    assert io.gripper("right", False)
    assert not io.gripper_of("right").sucking()
