"""The IK service's bounds (issue 17 item 3), without a ROS master: the request handler of
:class:`baxter_sim.ros_services.IKServer` on a real solver process.

Before: no size limit; a 1000-pose request failed after 10 s with an empty error message and
held up every other client meanwhile. Now: at most MAX_POSES per request (more: every isValid
false at once, one entry per pose as the SDK answers), a time budget per request, and clients
served a pose at a time in turn.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path
from typing import Any, Iterator

import pytest
from baxter_core_msgs.srv import SolvePositionIKRequest
from geometry_msgs.msg import PoseStamped

from baxter_sim.ik import IKSolver
from baxter_sim.ik_worker import MAX_POSES, IKWorker, PoseTask
from baxter_sim.ros_services import IKServer
from iropro_baxter.core.baxter import RobotConfig, arm_joint_names, write_urdf

REACHABLE = ((0.7, 0.3, 0.1), (0.0, 1.0, 0.0, 0.0))
HARD = ((0.7, 0.9, 0.4), (0.0, 1.0, 0.0, 0.0))  # within the reach bound, no solution: every seed is tried


@pytest.fixture(scope="module")
def urdf(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_urdf(tmp_path_factory.mktemp("ikb") / "baxter.urdf", RobotConfig())


@pytest.fixture
def logs() -> list[str]:
    return []


@pytest.fixture
def server(urdf: Path, logs: list[str]) -> Iterator[IKServer]:
    """An IKServer without its rospy services: its handler ``_call`` on a real solver process."""
    srv = IKServer.__new__(IKServer)
    srv._current = lambda: {}
    srv._log = logs.append
    srv.worker = IKWorker(urdf, budget=2.0, log=logs.append)
    yield srv
    srv.shutdown()


def request(*poses: tuple[tuple[float, ...], tuple[float, ...]], frame: str = "base") -> Any:
    req = SolvePositionIKRequest()
    for (x, y, z), (qx, qy, qz, qw) in poses:
        ps = PoseStamped()
        ps.header.frame_id = frame
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = x, y, z
        o = ps.pose.orientation
        o.x, o.y, o.z, o.w = qx, qy, qz, qw
        req.pose_stamp.append(ps)
    return req


def test_a_reachable_pose_is_solved_as_the_solver_solves_it(server: IKServer, urdf: Path) -> None:
    resp = server._call("left", request(REACHABLE))
    assert list(resp.isValid) == [True] and list(resp.result_type) == [3]
    direct = IKSolver(urdf).solve("left", *REACHABLE)
    assert list(resp.joints[0].name) == arm_joint_names("left")
    assert list(resp.joints[0].position) == [direct.joints[n] for n in arm_joint_names("left")]


def test_more_than_max_poses_is_answered_invalid_at_once_with_one_entry_per_pose(
    server: IKServer, logs: list[str]
) -> None:
    t = time.monotonic()
    resp = server._call("left", request(*[REACHABLE] * 1000))
    assert time.monotonic() - t < 1.0
    assert len(resp.isValid) == len(resp.joints) == len(resp.result_type) == 1000
    assert not any(resp.isValid) and set(resp.result_type) == {0}
    assert any("1000 poses" in m and f"at most {MAX_POSES} poses per request" in m for m in logs), logs
    ok = server._call("left", request(*[REACHABLE] * MAX_POSES))  # exactly the limit is served
    assert all(ok.isValid) and len(ok.isValid) == MAX_POSES


def test_a_request_ends_within_its_budget_and_says_why_poses_were_left(server: IKServer, logs: list[str]) -> None:
    # The budget is set from this machine's own speed, so the request always outlasts it: a fixed
    # budget let a fast CI machine solve all MAX_POSES hard poses inside it (nothing was left).
    t = time.monotonic()
    server._call("left", request(*[HARD] * 3))
    per_pose = (time.monotonic() - t) / 3
    server.worker.budget = budget = max(0.2, per_pose * MAX_POSES / 4)
    t = time.monotonic()
    resp = server._call("left", request(*[HARD] * MAX_POSES))
    took = time.monotonic() - t
    assert budget <= took < budget + max(1.0, 5 * per_pose), (took, budget)  # plus one pose in progress
    assert len(resp.isValid) == MAX_POSES and not any(resp.isValid)
    assert any("budget ran out" in m and f"at most {MAX_POSES} poses" in m for m in logs), logs


def test_a_small_request_is_not_held_up_by_a_large_one(server: IKServer) -> None:
    big: dict[str, Any] = {}
    th = threading.Thread(target=lambda: big.update(r=server._call("right", request(*[HARD] * MAX_POSES))))
    th.start()
    time.sleep(0.3)
    t = time.monotonic()
    small = server._call("left", request(REACHABLE))
    waited = time.monotonic() - t
    th.join()
    assert list(small.isValid) == [True]
    assert waited < 0.8, f"the one-pose request waited {waited:.2f} s behind a {MAX_POSES}-pose one"
    assert len(big["r"].isValid) == MAX_POSES


def test_foreign_frames_and_empty_requests(server: IKServer, logs: list[str]) -> None:
    resp = server._call("left", request(REACHABLE, REACHABLE, frame="camera_link"))
    assert list(resp.isValid) == [False, False]
    assert any("frame 'camera_link'" in m and "only 'base'" in m for m in logs), logs
    empty = server._call("left", request())
    assert list(empty.isValid) == [] and list(empty.result_type) == []


def test_a_dead_solver_process_is_replaced(server: IKServer, logs: list[str]) -> None:
    proc = server.worker._proc
    assert proc is not None
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=5)
    first = server._call("left", request(REACHABLE))  # the pose in flight is invalid, the process restarted
    assert list(first.isValid) == [False]
    assert any("solver process failed" in m for m in logs), logs
    assert list(server._call("left", request(REACHABLE)).isValid) == [True]
    assert server.worker._proc is not None and server.worker._proc.pid != proc.pid


def test_the_worker_answers_invalid_after_close(urdf: Path) -> None:
    w = IKWorker(urdf)
    proc = w._proc
    w.close()
    assert proc is not None and proc.poll() is not None  # the child is gone
    assert not w.submit("left", [PoseTask(*REACHABLE)], 0, {}).result(timeout=1)[0].valid
