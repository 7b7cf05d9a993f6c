"""Property: no field value of a SolvePositionIK request makes the simulator's IK handler fail.

The handler (:meth:`baxter_sim.ros_services.IKServer._call`, here on a real solver process
without a master) gets random requests: any frame text, NaN/inf/huge positions and quaternions,
seeds with foreign or missing joint names and wild angles, any seed mode, and now and then more
poses than the limit. It must answer every time, with one JointState/isValid/result_type per
pose, a response that serialises, and valid answers only within the joint limits.
"""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any, Iterator

import pytest
from baxter_core_msgs.srv import SolvePositionIKRequest
from geometry_msgs.msg import PoseStamped
from hypothesis import given
from hypothesis import strategies as st
from sensor_msgs.msg import JointState

from baxter_sim.ik_worker import MAX_POSES, IKWorker
from baxter_sim.ros_services import IKServer
from iropro_baxter.core.baxter import ARM_LIMITS, ARM_SUFFIXES, RobotConfig, arm_joint_names, write_urdf

floats = st.one_of(
    st.floats(-2.0, 2.0), st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0.0, 1e308, -1e308, 5e-324])
)
frames = st.one_of(st.sampled_from(["base", "/base", "", "camera_link", "world"]), st.text(max_size=300))
joint_names = st.one_of(st.sampled_from(arm_joint_names("left") + arm_joint_names("right")), st.text(max_size=10))
seeds = st.builds(
    lambda names, pos: JointState(name=names, position=pos),
    st.lists(joint_names, max_size=9),
    st.lists(floats, max_size=9),
)


@st.composite
def requests(draw: st.DrawFn) -> Any:
    req = SolvePositionIKRequest()
    n = draw(st.one_of(st.integers(0, 3), st.integers(MAX_POSES + 1, MAX_POSES + 30)))
    for _ in range(n if n <= 3 else 1):
        ps = PoseStamped()
        ps.header.frame_id = draw(frames)
        p, o = ps.pose.position, ps.pose.orientation
        p.x, p.y, p.z = draw(floats), draw(floats), draw(floats)
        o.x, o.y, o.z, o.w = draw(floats), draw(floats), draw(floats), draw(floats)
        req.pose_stamp.append(ps)
    if n > 3:
        req.pose_stamp = req.pose_stamp * n
    req.seed_angles = draw(st.lists(seeds, max_size=4))
    req.seed_mode = draw(st.integers(0, 255))
    return req


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[IKServer]:
    urdf = write_urdf(Path(tmp_path_factory.mktemp("ikprop")) / "baxter.urdf", RobotConfig())
    srv = IKServer.__new__(IKServer)
    srv._current = lambda: {n: 0.1 for n in arm_joint_names("left")}
    srv._log = lambda text: None
    srv.worker = IKWorker(urdf, budget=1.0, log=lambda text: None)
    yield srv
    srv.shutdown()


@given(st.sampled_from(["left", "right"]), requests())
def test_any_ik_request_gets_one_answer_per_pose(server: IKServer, side: str, req: Any) -> None:
    resp = server._call(side, req)
    n = len(req.pose_stamp)
    assert len(resp.isValid) == len(resp.joints) == len(list(resp.result_type)) == n
    resp.serialize(io.BytesIO())
    for ok, js, rtype in zip(resp.isValid, resp.joints, resp.result_type):
        assert list(js.name) == arm_joint_names(side)
        if ok:
            assert rtype in (1, 2, 3)
            for s, v in zip(ARM_SUFFIXES, js.position):
                assert math.isfinite(v) and ARM_LIMITS[s][0] - 1e-9 <= v <= ARM_LIMITS[s][1] + 1e-9
        else:
            assert rtype == 0
    assert server.worker._proc is not None and server.worker._proc.poll() is None  # the solver still runs
