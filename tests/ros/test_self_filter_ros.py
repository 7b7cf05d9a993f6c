"""The perception node's self-filter and the clear-view world on the session simulator: with the
claw left 10 cm above the ROOF on posC, a detection sees the three objects and nothing of the arm,
and the clear-view world does not park the arm for it."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest
from test_detect_service import perception  # noqa: F401  (the module's perception.launch fixture)

from iropro_testbed.rosproc import Proc

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "perception"))
from arm_poses import ABOVE_POSC  # noqa: E402

pytestmark = pytest.mark.ros


def test_the_arm_over_the_table_is_not_an_object_and_stays(fresh_sim: Proc, perception: Proc) -> None:  # noqa: F811
    from iropro_baxter import compose
    from iropro_baxter.robot.perception import detect_world

    io = compose.ros_robot_io()
    io.move_joints("left", ABOVE_POSC, 20.0, 0.01)
    pos, _ = io.endpoint_pose("left")
    assert abs(pos[0] - 0.656) < 0.02 and abs(pos[1] - 0.25) < 0.02 and pos[2] < 0.0  # over the ROOF on posC

    p = detect_world(timeout=10.0)
    objs = sorted(t for t in p.state.objects.values() if t != "position")
    assert objs == ["base", "cube", "roof"], p.state.objects
    removed = [int(n) for n in re.findall(r"removing (\d+) points", perception.output())]
    assert removed and removed[-1] > 1000, perception.output()[-2000:]

    world = compose.perception_world(io, keep_arms=True)  # its camera view from TF
    before = io.joint_angles("left")
    q = world.detect()
    assert sorted(t for t in q.state.objects.values() if t != "position") == objs
    assert world.parked == []  # type: ignore[attr-defined]
    after = io.joint_angles("left")
    assert max(abs(after[n] - before[n]) for n in before) < 0.01  # the arm did not move
