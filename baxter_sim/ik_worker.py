"""IK solving for the SDK IK service: in a child process, fair between clients, bounded per request.

Why a child process: pybullet holds the GIL while it solves, so IK on a thread of the simulator
slowed its 100 Hz main loop (``/robot/joint_states`` fell to 64 Hz during a 1000-pose request,
issue 17). In its own process the solver shares no GIL with the physics.

Why per pose, round robin: one worker serves both arms and all clients. Requests used to be
solved whole and in arrival order, so one large request blocked every other client for its full
duration. Here the dispatcher solves one pose of the request at the head of the line, then moves
that request to the back: a one-pose request waits for at most one pose of each other request.

Bounds (documented in the README's IK section):

* :data:`MAX_POSES` (100) poses per request; the service answers a larger request at once with
  every ``isValid`` false (one entry per pose, as the SDK's response has) and logs why.
* :data:`REQUEST_BUDGET_S` (5 s) per request from its arrival: poses not solved by then are
  answered invalid (the reason is logged), so a reply never comes later than the budget plus
  the one pose in progress.
* :data:`POSE_TIMEOUT_S` (10 s) for one pose (a healthy one takes at most ~0.2 s): a child that
  does not answer in time, or dies, is replaced and that pose is invalid.

Protocol: one JSON object per line on the child's stdin / a private copy of its stdout (the
child points fd 1 at stderr, so pybullet's own prints never reach the protocol).
"""

from __future__ import annotations

import collections
import json
import os
import select
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import Future
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional

MAX_POSES = 100
REQUEST_BUDGET_S = 5.0
POSE_TIMEOUT_S = 10.0
START_TIMEOUT_S = 60.0


@dataclass(frozen=True)
class PoseTask:
    """One pose of a request: endpoint position, quaternion xyzw, the user seed by joint name."""

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    seed: Optional[dict[str, float]] = None


@dataclass(frozen=True)
class PoseResult:
    """``joints`` are the 7 arm angles by name when ``valid`` (else empty: clients must not move)."""

    valid: bool
    joints: dict[str, float] = field(default_factory=dict)
    result_type: int = 0


INVALID = PoseResult(False)


@dataclass
class _Request:
    side: str
    tasks: list[Optional[PoseTask]]  # None: refused before solving (answered invalid)
    seed_mode: int
    current: dict[str, float]
    deadline: float
    future: Future
    results: list[PoseResult] = field(default_factory=list)


class IKWorker:
    """Owns the solver process and the dispatcher thread; :meth:`submit` is thread-safe."""

    def __init__(
        self,
        urdf_path: str | os.PathLike[str],
        budget: float = REQUEST_BUDGET_S,
        log: Callable[[str], None] = lambda text: print(text, file=sys.stderr),
    ) -> None:
        self._urdf = str(urdf_path)
        self.budget = budget
        self._log = log
        self._new: collections.deque[_Request] = collections.deque()
        self._wake = threading.Condition()
        self._closed = False
        self._proc: subprocess.Popen | None = None
        self._out: Any = None
        self._start()  # raises RuntimeError: the simulator must not run without IK
        self._thread = threading.Thread(target=self._dispatch, name="ik-dispatch", daemon=True)
        self._thread.start()

    # -- clients --------------------------------------------------------------------------------

    def submit(self, side: str, tasks: list[Optional[PoseTask]], seed_mode: int, current: dict[str, float]) -> Future:
        """Queue a request; its future gives one :class:`PoseResult` per task, within the budget."""
        fut: Future = Future()
        req = _Request(side, list(tasks), int(seed_mode), dict(current), time.monotonic() + self.budget, fut)
        with self._wake:
            if self._closed or not tasks:
                fut.set_result([INVALID] * len(tasks))
                return fut
            self._new.append(req)
            self._wake.notify()
        return fut

    def close(self) -> None:
        """Stop the dispatcher and the child (pending requests are answered invalid)."""
        with self._wake:
            self._closed = True
            self._wake.notify()
        self._thread.join(timeout=POSE_TIMEOUT_S + 1.0)
        self._stop_child()

    # -- dispatcher -----------------------------------------------------------------------------

    def _dispatch(self) -> None:
        active: collections.deque[_Request] = collections.deque()
        while True:
            with self._wake:
                while not self._new and not active and not self._closed:
                    self._wake.wait()
                active.extend(self._new)
                self._new.clear()
                closed = self._closed
            if closed:
                for r in active:
                    self._finish(r, "the simulator is shutting down")
                return
            req = active[0]
            try:
                if time.monotonic() > req.deadline:
                    active.popleft()
                    self._finish(req, f"its {self.budget:.1f} s budget ran out")
                    continue
                task = req.tasks[len(req.results)]
                req.results.append(INVALID if task is None else self._solve(req, task))
                if len(req.results) == len(req.tasks):
                    active.popleft()
                    self._finish(req, "")
                else:
                    active.rotate(-1)  # the next request's next pose
            except Exception as e:  # the dispatcher must outlive any one request
                if active and active[0] is req:
                    active.popleft()
                self._finish(req, f"internal error {type(e).__name__}: {e}")

    def _finish(self, req: _Request, why: str) -> None:
        left = len(req.tasks) - len(req.results)
        if left and why:
            self._log(
                f"baxter_sim IK: {left} of {len(req.tasks)} pose(s) of a {req.side} request answered invalid "
                f"unsolved: {why} (at most {MAX_POSES} poses and {self.budget:.1f} s per request)"
            )
        req.results.extend([INVALID] * left)
        if not req.future.done():
            req.future.set_result(req.results)

    def _solve(self, req: _Request, task: PoseTask) -> PoseResult:
        line = (
            json.dumps(
                {
                    "side": req.side,
                    "position": task.position,
                    "orientation": task.orientation,
                    "seed_mode": req.seed_mode,
                    "seed": task.seed,
                    "current": req.current,
                }
            )
            + "\n"
        )
        try:
            if self._proc is None:
                self._start()
            assert self._proc is not None and self._proc.stdin is not None
            self._proc.stdin.write(line.encode())
            self._proc.stdin.flush()
            answer = self._read(POSE_TIMEOUT_S)
            if "error" in answer:
                self._log(f"baxter_sim IK: the solver failed on a pose ({answer['error']}); answered invalid")
                return INVALID
            valid = bool(answer["valid"])
            return PoseResult(
                valid, dict(answer["joints"]) if valid else {}, int(answer["result_type"]) if valid else 0
            )
        except (OSError, ValueError, KeyError, TypeError, RuntimeError) as e:
            self._log(
                f"baxter_sim IK: the solver process failed ({type(e).__name__}: {e}); restarting it, "
                "the pose is answered invalid"
            )
            self._stop_child()
            return INVALID

    # -- the child process ----------------------------------------------------------------------

    def _start(self) -> None:
        proc = subprocess.Popen(
            [sys.executable, "-m", "baxter_sim.ik_worker", self._urdf],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            close_fds=True,
        )
        self._proc, self._out = proc, proc.stdout
        try:
            hello = self._read(START_TIMEOUT_S)
        except (OSError, ValueError, RuntimeError) as e:
            self._stop_child()
            raise RuntimeError(f"IK solver did not start: {e}") from None
        if "error" in hello:
            self._stop_child()
            raise RuntimeError(f"IK solver failed to start: {hello['error']}")

    def _read(self, timeout: float) -> dict:
        assert self._proc is not None
        ready, _, _ = select.select([self._out], [], [], timeout)
        if not ready:
            raise RuntimeError(f"no answer within {timeout:.0f} s")
        raw = self._out.readline()
        if not raw:
            raise RuntimeError(f"the solver process exited (code {self._proc.poll()})")
        return dict(json.loads(raw))

    def _stop_child(self) -> None:
        proc, self._proc = self._proc, None
        if proc is None:
            return
        try:
            if proc.stdin:
                proc.stdin.close()
            proc.wait(timeout=2.0)
        except (OSError, subprocess.TimeoutExpired):
            proc.kill()
            proc.wait(timeout=5.0)
        if proc.stdout:
            proc.stdout.close()


def _child(urdf_path: str) -> None:
    """The solver process: JSON requests on stdin, JSON answers on the original stdout."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent's shutdown (stdin EOF) ends it
    out = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)  # pybullet prints on fd 1: keep it off the protocol
    try:
        from .ik import IKSolver

        solver = IKSolver(Path(urdf_path))
    except Exception as e:  # reported to the parent, which refuses to run without IK
        out.write(json.dumps({"error": f"{type(e).__name__}: {e}"}) + "\n")
        out.flush()
        return
    out.write(json.dumps({"ready": True}) + "\n")
    out.flush()
    for raw in sys.stdin.buffer:
        try:
            r = json.loads(raw)
            res = solver.solve(
                r["side"],
                r["position"],
                r["orientation"],
                seed_mode=int(r["seed_mode"]),
                user_seed=r["seed"],
                current=r["current"],
            )
            answer: dict[str, Any] = {"valid": res.valid, "joints": res.joints, "result_type": res.result_type}
        except Exception as e:  # one bad pose must not end the solver
            answer = {"error": f"{type(e).__name__}: {e}"}
        out.write(json.dumps(answer) + "\n")
        out.flush()


if __name__ == "__main__":
    _child(sys.argv[1])
