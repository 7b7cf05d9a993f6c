"""Services of the simulator: the SDK IK service per arm, and test-only ground truth and reset.

IK is solved in a child process that owns a separate pybullet client
(:class:`baxter_sim.ik_worker.IKWorker`), so solving never moves the live robot and never holds
the physics thread's GIL; requests are served one pose at a time in turn, so a large request
does not hold up the others. Bounds: :data:`~baxter_sim.ik_worker.MAX_POSES` poses per request
(more: every ``isValid`` false, one entry per pose as the SDK answers, and the reason logged)
and :data:`~baxter_sim.ik_worker.REQUEST_BUDGET_S` per request. Ground truth and reset touch
the live world, so they are handed to the main loop and answered there.
"""

from __future__ import annotations

import json
import math
import queue
from concurrent.futures import Future
from concurrent.futures import TimeoutError as FutureTimeout
from pathlib import Path
from typing import Any, Callable, Optional

import rospy
from baxter_core_msgs.srv import SolvePositionIK, SolvePositionIKResponse
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger, TriggerResponse

from iropro_baxter.core.baxter import SIDES, arm_joint_names

from .ik_worker import MAX_POSES, POSE_TIMEOUT_S, IKWorker, PoseResult, PoseTask

IK_SERVICE = "/ExternalTools/{side}/PositionKinematicsNode/IKService"
GROUND_TRUTH_SERVICE = "/baxter_sim/ground_truth"
RESET_SERVICE = "/baxter_sim/reset"
PLACE_SERVICE = "/baxter_sim/place_object"


def _warn(text: str) -> None:
    """Log a refused IK input: every distinct reason, identical repeats once per second."""
    rospy.logwarn_throttle_identical(1.0, text)


def _cut(text: str, n: int = 60) -> str:
    return repr(text if len(text) <= n else text[:n] + "...")


def ik_tasks(side: str, req: Any, log: Callable[[str], None] = _warn) -> list[Optional[PoseTask]]:
    """The poses of a SolvePositionIK request as solver tasks (None: refused, answered invalid).

    Only frame ``base`` (or empty) is supported; a seed keeps the arm's own joints with finite
    values. Never raises for any field value a message can carry.
    """
    names = arm_joint_names(side)
    tasks: list[Optional[PoseTask]] = []
    for i, ps in enumerate(req.pose_stamp):
        frame = str(ps.header.frame_id).lstrip("/")
        if frame not in ("base", ""):
            log(f"baxter_sim IK: pose {i} is in frame {_cut(frame)}; only 'base' is supported")
            tasks.append(None)
            continue
        seed = None
        if i < len(req.seed_angles) and req.seed_angles[i].name:
            sj = req.seed_angles[i]
            seed = {n: float(v) for n, v in zip(sj.name, sj.position) if n in names and math.isfinite(float(v))}
        p, q = ps.pose.position, ps.pose.orientation
        tasks.append(
            PoseTask(
                (float(p.x), float(p.y), float(p.z)), (float(q.x), float(q.y), float(q.z), float(q.w)), seed or None
            )
        )
    return tasks


def ik_response(side: str, results: list[PoseResult]) -> SolvePositionIKResponse:
    """One JointState / isValid / result_type per pose (an invalid pose: zeros, RESULT_INVALID)."""
    names = arm_joint_names(side)
    resp = SolvePositionIKResponse()
    result_types: list[int] = []  # uint8[] defaults to bytes in genpy: build a list, assign at the end
    for r in results:
        joints = r.joints if r.valid else {}
        resp.joints.append(JointState(name=list(names), position=[float(joints.get(n, 0.0)) for n in names]))
        resp.isValid.append(bool(r.valid))
        result_types.append(int(r.result_type) if r.valid else 0)
    resp.result_type = result_types
    return resp


class IKServer:
    """Serves SolvePositionIK for both arms from one solver process."""

    def __init__(self, urdf_path: Path, current_joints: Callable[[], dict[str, float]]) -> None:
        self._current = current_joints
        self._log: Callable[[str], None] = _warn
        self.worker = IKWorker(urdf_path, log=_warn)  # RuntimeError: the node must not run without IK
        self._services = [
            rospy.Service(IK_SERVICE.format(side=s), SolvePositionIK, lambda req, side=s: self._call(side, req))
            for s in SIDES
        ]

    def _call(self, side: str, req: Any) -> SolvePositionIKResponse:
        n = len(req.pose_stamp)
        if n > MAX_POSES:
            self._log(
                f"baxter_sim IK: a {side} request with {n} poses answered invalid unsolved: at most {MAX_POSES} "
                "poses per request; send them in smaller requests"
            )
            return ik_response(side, [PoseResult(False)] * n)
        names = arm_joint_names(side)
        current = {k: v for k, v in self._current().items() if k in names}
        fut: Future = self.worker.submit(side, ik_tasks(side, req, self._log), int(req.seed_mode), current)
        try:
            results = fut.result(timeout=self.worker.budget + POSE_TIMEOUT_S + 1.0)
        except FutureTimeout:
            self._log(f"baxter_sim IK: a {side} request of {n} poses was not answered in time; answered invalid")
            results = [PoseResult(False)] * n
        return ik_response(side, results)

    def shutdown(self) -> None:
        self.worker.close()


class MainThreadServices:
    """Ground truth and scene reset, executed by the main loop between ticks."""

    def __init__(self) -> None:
        self._jobs: queue.Queue[tuple[str, Future]] = queue.Queue()
        rospy.Service(GROUND_TRUTH_SERVICE, Trigger, lambda req: self._call("truth"))
        rospy.Service(RESET_SERVICE, Trigger, lambda req: self._call("reset"))
        from iropro_msgs.srv import PlaceObject, PlaceObjectResponse

        self._place_resp = PlaceObjectResponse
        rospy.Service(PLACE_SERVICE, PlaceObject, self._on_place)

    def _call(self, what: str) -> TriggerResponse:
        fut: Future = Future()
        self._jobs.put((what, fut))
        try:
            ok, text = fut.result(timeout=30.0)
        except Exception as e:
            return TriggerResponse(success=False, message=f"{what} failed: {e}")
        return TriggerResponse(success=ok, message=text)

    def _on_place(self, req: Any) -> Any:
        """Move an object on the table as a person would by hand (tests and benchmarks only)."""
        fut: Future = Future()
        self._jobs.put((("place", req.name, float(req.x), float(req.y)), fut))  # type: ignore[arg-type]
        try:
            ok, text = fut.result(timeout=30.0)
        except Exception as e:
            return self._place_resp(success=False, message=str(e))
        return self._place_resp(success=ok, message=text)

    def serve(
        self,
        truth: Callable[[], dict],
        reset: Callable[[], str | None],
        place: Callable[[str, float, float], str] | None = None,
    ) -> None:
        """Answer pending requests (main thread)."""
        while True:
            try:
                what, fut = self._jobs.get_nowait()
            except queue.Empty:
                return
            try:
                if isinstance(what, tuple):
                    if place is None:
                        raise RuntimeError("placing objects is not available")
                    fut.set_result((True, place(*what[1:])))
                elif what == "truth":
                    fut.set_result((True, json.dumps(truth())))
                else:
                    fut.set_result((True, reset() or "scene and robot reset"))
            except Exception as e:
                fut.set_exception(e)
