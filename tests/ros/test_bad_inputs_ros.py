"""Bad-input catalogue, ROS interface rows (docs/bad_inputs.md): the session simulator and one
perception node on a private cloud topic. Each malformed message must be reported (a /rosout
warning naming the field, or a service answer saying what is wrong), the node must stay alive
and the robot must not move.

Malformed JointCommand names/values/lengths are rows of tests/ros/test_sim_contract.py.
"""

from __future__ import annotations

import itertools
import math
import sys
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np
import pytest
import rospy
from baxter_core_msgs.msg import EndEffectorCommand, JointCommand
from rosgraph_msgs.msg import Log

sys.path.insert(0, str(Path(__file__).parent.parent / "reliability"))

import badkit as K  # noqa: E402

from iropro_baxter.core.perception.cloud import make_cloud
from iropro_testbed.rosproc import Proc, wait_until

pytestmark = pytest.mark.ros
LEFT_CLAW_ID = 65538
BAD_CLOUD_TOPIC = "/reliability/bad_cloud"
_seq = itertools.count(1000)


def _logged(expect: str, publish: Callable[[], None], timeout: float = 8.0) -> str:
    """Publish until a /rosout message containing ``expect`` arrives; return that message."""
    logs: list[str] = []
    sub = rospy.Subscriber("/rosout", Log, lambda m: logs.append(m.msg))
    try:

        def seen() -> bool:
            publish()
            rospy.sleep(0.1)
            return any(expect.lower() in m.lower() for m in logs)

        wait_until(seen, timeout, f"a /rosout message containing {expect!r}")
    finally:
        sub.unregister()
    return next(m for m in logs if expect.lower() in m.lower())


def _arm_still(limb: Any, before: dict[str, float]) -> None:
    after = limb.joint_angles()
    assert max(abs(after[n] - before[n]) for n in before) < 0.005


def _joint_command(mode: int) -> Callable[[], None]:
    pub = rospy.Publisher("/robot/limb/left/joint_command", JointCommand, queue_size=10)
    wait_until(lambda: pub.get_num_connections() > 0, 5.0, "joint_command subscriber")
    return lambda: pub.publish(JointCommand(mode=mode, names=["left_s0"], command=[0.3]))


def _gripper_command(command: str, args: str, hw_id: int = LEFT_CLAW_ID) -> Callable[[], None]:
    pub = rospy.Publisher("/robot/end_effector/left_gripper/command", EndEffectorCommand, queue_size=10)
    wait_until(lambda: pub.get_num_connections() > 0, 5.0, "gripper command subscriber")
    # a new sequence each time: the protocol counts identical repeats as one command
    return lambda: pub.publish(
        EndEffectorCommand(id=hw_id, command=command, args=args, sender="reliability", sequence=next(_seq))
    )


SIM_LOG_ROWS = [
    pytest.param(
        lambda: _joint_command(99),
        ["joint_command", "mode 99 is unknown", "use 1 position"],
        id="ros-joint-command-unknown-mode",
    ),
    pytest.param(
        lambda: _gripper_command("go", '{"position": 0.0}', hw_id=12345),
        ["left gripper", "id 12345 != gripper id 65538"],
        id="ros-end-effector-wrong-id",
    ),
    pytest.param(
        lambda: _gripper_command("go", "{position: 0"),
        ["left gripper", "args are not json"],
        id="ros-end-effector-args-not-json",
    ),
    pytest.param(
        lambda: _gripper_command("go", "[0.0]"),
        ["left gripper", "args must be a json object"],
        id="ros-end-effector-args-not-object",
    ),
    pytest.param(
        lambda: _gripper_command("go", '{"position": "closed"}'),
        ["left gripper", "'position' must be a number"],
        id="ros-end-effector-position-not-number",
    ),
    pytest.param(
        lambda: _gripper_command("squeeze", ""),
        ["left gripper", "unknown command 'squeeze'"],
        id="ros-end-effector-unknown-command",
    ),
    # issue 17: each of these killed the simulator (OverflowError / RecursionError in its main loop)
    pytest.param(
        lambda: _gripper_command("go", '{"position": ' + "9" * 400 + "}"),
        ["left gripper", "'position' must be a number", "400-digit"],
        id="ros-end-effector-position-400-digits",
    ),
    pytest.param(
        lambda: _gripper_command("configure", '{"moving_force": ' + "9" * 400 + "}"),
        ["left gripper", "ignored parameters", "moving_force"],
        id="ros-end-effector-force-400-digits",
    ),
    pytest.param(
        lambda: _gripper_command("go", "[" * 2000 + "]" * 2000),
        ["left gripper", "nested 2000 levels deep"],
        id="ros-end-effector-args-nested-2000",
    ),
]


@pytest.mark.parametrize("make,words", SIM_LOG_ROWS)
def test_malformed_command_is_logged_and_ignored(
    fresh_sim: Proc, make: Callable[[], Callable[[], None]], words: list[str]
) -> None:
    from iropro_baxter.robot import Gripper, Limb, Robot

    Robot().enable()
    limb, claw = Limb("left"), Gripper("left")
    before, opening = limb.joint_angles(), claw.position()
    msg = _logged(words[-1], make())
    K.assert_says(msg, *words)
    _arm_still(limb, before)
    assert abs(claw.position() - opening) < 1.0  # the claw did not move
    assert fresh_sim.alive()


IK_ROWS = [
    pytest.param((math.nan, 0.0, 0.0), "base", id="ros-ik-nan-position"),
    pytest.param((0.6, math.inf, 0.0), "base", id="ros-ik-inf-position"),
    pytest.param((0.6, 0.3, 0.1), "camera_link", id="ros-ik-foreign-frame"),
]


@pytest.mark.parametrize("position,frame", IK_ROWS)
def test_bad_ik_request_is_invalid(fresh_sim: Proc, position: tuple[float, float, float], frame: str) -> None:
    from baxter_core_msgs.srv import SolvePositionIK, SolvePositionIKRequest
    from geometry_msgs.msg import PoseStamped

    from iropro_baxter.robot import Limb

    name = "/ExternalTools/left/PositionKinematicsNode/IKService"
    rospy.wait_for_service(name, 5.0)
    ps = PoseStamped()
    ps.header.frame_id = frame
    ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = position
    ps.pose.orientation.y = 1.0
    before = Limb("left").joint_angles()
    req = SolvePositionIKRequest(pose_stamp=[ps])

    def call() -> None:
        resp = rospy.ServiceProxy(name, SolvePositionIK)(req)
        assert list(resp.isValid) == [False] and list(resp.result_type) == [0]

    if frame != "base":
        K.assert_says(_logged("only 'base' is supported", call), f"frame '{frame}'", "only 'base' is supported")
    else:
        call()
    _arm_still(Limb("left"), before)
    assert fresh_sim.alive()


@pytest.fixture(scope="module")
def perception(ros_node: str, ros_master: dict[str, str], tmp_path_factory: pytest.TempPathFactory) -> Iterator[Proc]:
    """The perception node reading a topic only these tests publish on (no render trigger)."""
    import rosservice

    log = tmp_path_factory.mktemp("perception_bad") / "perception.log"
    per = Proc(
        [
            "roslaunch",
            "--wait",
            "iropro_baxter",
            "perception.launch",
            f"cloud_topic:={BAD_CLOUD_TOPIC}",
            "trigger_service:=",
        ],
        ros_master,
        log,
    )
    try:
        wait_until(
            lambda: "/iropro/detect" in set(rosservice.get_service_list() or []) or not per.alive(),
            60.0,
            "/iropro/detect",
        )
        assert per.alive(), per.output()[-3000:]
        yield per
    finally:
        per.stop()


def _cloud(**changes: Any) -> Any:
    from sensor_msgs.msg import PointCloud2, PointField

    c = make_cloud(np.tile([0.6, 0.0, -0.2], (4, 1)), np.full((4, 3), 200), "base")
    msg = PointCloud2(
        height=c.height,
        width=c.width,
        is_bigendian=False,
        point_step=c.point_step,
        row_step=c.row_step,
        data=c.data,
        is_dense=True,
        fields=[PointField(name=f.name, offset=f.offset, datatype=f.datatype, count=1) for f in c.fields],
    )
    msg.header.frame_id = "base"
    for k, v in changes.items():
        setattr(msg, k, v)
    return msg


CLOUD_ROWS = [
    pytest.param(
        {"point_step": 4, "row_step": 16},
        ["field 'y'", "beyond point_step 4"],
        id="ros-pointcloud2-field-beyond-point-step",
    ),
    pytest.param({"data": b"\0" * 10}, ["10 bytes", "too short"], id="ros-pointcloud2-truncated-data"),
    pytest.param({"fields": []}, ["no field(s) ['x', 'y', 'z']", "xyz(rgb) cloud"], id="ros-pointcloud2-no-fields"),
]


@pytest.mark.parametrize("changes,words", CLOUD_ROWS)
def test_malformed_point_cloud_is_reported(perception: Proc, changes: dict[str, Any], words: list[str]) -> None:
    from iropro_msgs.srv import DetectWorld, DetectWorldRequest

    pub = rospy.Publisher(BAD_CLOUD_TOPIC, type(_cloud()), queue_size=1, latch=True)
    wait_until(lambda: pub.get_num_connections() > 0, 5.0, "perception's cloud subscriber")
    pub.publish(_cloud(**changes))
    rospy.sleep(0.3)
    resp = rospy.ServiceProxy("/iropro/detect", DetectWorld)(DetectWorldRequest(timeout=2.0, allow_cached=True))
    pub.unregister()
    assert not resp.success
    K.assert_says(resp.message, *words)
    assert perception.alive()
