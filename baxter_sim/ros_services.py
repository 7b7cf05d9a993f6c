"""Services of the simulator: the SDK IK service per arm, and test-only ground truth and reset.

IK runs on its own thread that owns a separate pybullet client (:class:`baxter_sim.ik.IKSolver`),
so solving is fast (no wait for the next physics tick) and never moves the live robot. Ground
truth and reset touch the live world, so they are handed to the main loop and answered there.
"""

from __future__ import annotations

import json
import queue
import threading
from concurrent.futures import Future
from pathlib import Path
from typing import Any, Callable

import rospy
from baxter_core_msgs.srv import SolvePositionIK, SolvePositionIKResponse
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger, TriggerResponse

from iropro_baxter.core.baxter import SIDES, arm_joint_names

IK_SERVICE = "/ExternalTools/{side}/PositionKinematicsNode/IKService"
GROUND_TRUTH_SERVICE = "/baxter_sim/ground_truth"
RESET_SERVICE = "/baxter_sim/reset"
PLACE_SERVICE = "/baxter_sim/place_object"


class IKServer:
    """Serves SolvePositionIK for both arms from one worker thread."""

    def __init__(self, urdf_path: Path, current_joints: Callable[[], dict[str, float]]) -> None:
        self._current = current_joints
        self._jobs: queue.Queue[tuple[str, Any, Future] | None] = queue.Queue()
        self._ready = threading.Event()
        self._error = None
        self._thread = threading.Thread(target=self._run, args=(urdf_path,), name="ik", daemon=True)
        self._thread.start()
        if not self._ready.wait(60.0):
            raise RuntimeError("IK solver did not start within 60 s")
        if self._error is not None:
            raise RuntimeError(f"IK solver failed to start: {self._error}") from self._error
        self._services = [rospy.Service(IK_SERVICE.format(side=s), SolvePositionIK,
                                        lambda req, side=s: self._call(side, req)) for s in SIDES]

    def _run(self, urdf_path: Path) -> None:
        try:
            from .ik import IKSolver  # imported here: the solver's pybullet client belongs to this thread

            solver = IKSolver(urdf_path)
        except Exception as e:  # surfaced by the constructor: the node must not run without IK
            self._error = e
            self._ready.set()
            return
        self._ready.set()
        while True:
            job = self._jobs.get()
            if job is None:
                return
            side, req, fut = job
            try:
                fut.set_result(self._solve(solver, side, req))
            except Exception as e:  # report to the caller, keep serving
                fut.set_exception(e)

    def _call(self, side: str, req: Any) -> SolvePositionIKResponse:
        fut: Future = Future()
        self._jobs.put((side, req, fut))
        return fut.result(timeout=10.0)

    def _solve(self, solver: Any, side: str, req: Any) -> SolvePositionIKResponse:
        names = arm_joint_names(side)
        resp = SolvePositionIKResponse()
        result_types: list[int] = []  # uint8[] defaults to bytes in genpy: build a list, assign at the end
        current = {n: v for n, v in self._current().items() if n in names}
        for i, ps in enumerate(req.pose_stamp):
            frame = ps.header.frame_id.lstrip("/")
            seed = None
            if i < len(req.seed_angles) and req.seed_angles[i].name:
                sj = req.seed_angles[i]
                seed = {n: float(v) for n, v in zip(sj.name, sj.position) if n in names}
            valid, joints, rtype = False, {n: 0.0 for n in names}, 0
            if frame not in ("base", ""):
                rospy.logwarn_throttle(1.0, f"baxter_sim IK: pose {i} is in frame '{frame}'; only 'base' is supported")
            else:
                p, q = ps.pose.position, ps.pose.orientation
                res = solver.solve(side, (p.x, p.y, p.z), (q.x, q.y, q.z, q.w), seed_mode=int(req.seed_mode),
                                   user_seed=seed, current=current)
                valid, rtype = bool(res.valid), int(res.result_type)
                if valid:
                    joints = res.joints
            resp.joints.append(JointState(name=list(names), position=[float(joints[n]) for n in names]))
            resp.isValid.append(valid)
            result_types.append(rtype if valid else 0)
        resp.result_type = result_types
        return resp

    def shutdown(self) -> None:
        self._jobs.put(None)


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

    def serve(self, truth: Callable[[], dict], reset: Callable[[], None],
              place: Callable[[str, float, float], str] | None = None) -> None:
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
                    reset()
                    fut.set_result((True, "scene and robot reset"))
            except Exception as e:
                fut.set_exception(e)
