"""The ROS command-line tools see the simulator as a robot (run as a user would, after env.sh)."""

from __future__ import annotations

import subprocess

import pytest

pytestmark = pytest.mark.ros


def run(args: list[str], env: dict[str, str], timeout: float = 30.0) -> str:
    out = subprocess.run(args, env=env, capture_output=True, text=True, timeout=timeout)
    assert out.returncode == 0, f"{' '.join(args)} failed:\n{out.stdout}\n{out.stderr}"
    return out.stdout


def test_rostopic_echo_and_type(sim, ros_master) -> None:
    assert (
        run(["rostopic", "type", "/robot/limb/left/endpoint_state"], ros_master).strip()
        == "baxter_core_msgs/EndpointState"
    )
    echo = run(["rostopic", "echo", "-n", "1", "/robot/state"], ros_master)
    assert "enabled:" in echo and "estop_source:" in echo


def test_rosmsg_md5_of_shipped_package(ros_master) -> None:
    assert (
        run(["rosmsg", "md5", "baxter_core_msgs/JointCommand"], ros_master).strip()
        == "19bfec8434dd568ab3c633d187c36f2e"
    )


def test_rosservice_ik_call(sim, ros_master) -> None:
    name = "/ExternalTools/left/PositionKinematicsNode/IKService"
    assert run(["rosservice", "type", name], ros_master).strip() == "baxter_core_msgs/SolvePositionIK"
    req = (
        "{pose_stamp: [{header: {frame_id: base}, pose: {position: {x: 0.6, y: 0.35, z: 0.05}, "
        "orientation: {x: 0.0, y: 1.0, z: 0.0, w: 0.0}}}], seed_mode: 0}"
    )
    out = run(["rosservice", "call", name, req], ros_master)
    assert "isValid: [True]" in out


def test_tf_from_robot_state_publisher(sim, ros_node) -> None:
    import rospy
    import tf2_ros

    buf = tf2_ros.Buffer()
    tf2_ros.TransformListener(buf)
    t = buf.lookup_transform("base", "left_gripper", rospy.Time(0), rospy.Duration(10.0))
    p = t.transform.translation
    assert abs(p.z) < 1.5 and p.y > 0.2  # the left gripper is on the left (+y)
