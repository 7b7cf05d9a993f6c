"""Position IK for ``/ExternalTools/<side>/PositionKinematicsNode/IKService``.

The SDK's ``SolvePositionIK`` takes a pose of the ``<side>_gripper`` endpoint in frame ``base``
and a seed mode (baxter_sdk_contract.md §1.6): SEED_AUTO tries the user seed, then the current
angles, then a null-space map of stock seeds and stops at the first valid solution; SEED_USER,
SEED_CURRENT and SEED_NS_MAP try only that seed. ``result_type`` reports which seed won.

:class:`IKSolver` answers those requests with pybullet's ``calculateInverseKinematics`` in its
**own** DIRECT physics client, so solving never disturbs the live simulation (a pybullet IK
call reads, and our FK check writes, the joint state of the body it works on). Each seed is
refined by re-running pybullet's damped least squares from its own previous result, with the
result wrapped/clipped into the joint limits, until forward kinematics confirms the pose within
``position_tolerance`` (1 mm) and ``orientation_tolerance`` (0.01 rad). Rounds that stop
improving end a seed early, so unreachable poses fail fast.

Threading: an ``IKSolver`` and its pybullet client are single-threaded (a pybullet client may
only be used from one thread). The simulator runs all solves in one child process
(:mod:`baxter_sim.ik_worker`), away from the physics thread.
"""

from __future__ import annotations

import math
import os
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient

from iropro_baxter.core.baxter import ARM_LIMITS, ARM_SUFFIXES, NEUTRAL, ROLL_MIRROR, SIDES, arm_joint_names

# SolvePositionIK constants.
SEED_AUTO, SEED_USER, SEED_CURRENT, SEED_NS_MAP = 0, 1, 2, 3
RESULT_INVALID = 0

_LOWER = np.array([ARM_LIMITS[s][0] for s in ARM_SUFFIXES])
_UPPER = np.array([ARM_LIMITS[s][1] for s in ARM_SUFFIXES])

#: Left-arm seeds of the "null-space map" (order s0..w2): neutral, the SDK's untucked pose,
#: hand-picked configurations spread over the workspace (forward, down, sideways, elbow-up),
#: then 10 fixed pseudo-random ones over the middle 80 % of each range. Each seed only runs when
#: the ones before it failed; together they solve ~99 % of random reachable poses
#: (benchmarks/bench_ik.py) where neutral alone solves ~65 %.
_NS_SEEDS_LEFT: tuple[tuple[float, ...], ...] = (
    NEUTRAL,
    (-0.08, -1.0, -1.19, 1.94, 0.67, 1.03, -0.50),
    (0.5, 0.0, 0.0, 1.5, 0.0, 0.5, 0.0),
    (-0.5, -1.2, 1.5, 1.5, -1.5, 1.0, 1.0),
    (0.8, 0.3, -1.5, 1.0, 1.5, 0.5, -1.0),
    (0.0, -0.8, 2.5, 2.0, -2.5, 1.5, 0.0),
    (-1.0, -0.5, -2.5, 2.2, 2.5, -0.5, 0.0),
) + tuple(tuple(q) for q in np.random.default_rng(123).uniform(0.8 * _LOWER, 0.8 * _UPPER, (10, 7)).round(2))
_MIRROR = np.array(ROLL_MIRROR)


@dataclass(frozen=True)
class IKResult:
    """One answer of the IK service.

    ``joints`` holds the 7 arm joints in SDK order. When ``valid`` is False it holds the closest
    attempt (for logging); clients must not move there.
    """

    valid: bool
    joints: dict[str, float] = field(default_factory=dict)
    result_type: int = RESULT_INVALID


class IKSolver:
    """Endpoint-pose IK and FK of both Baxter arms on a private pybullet client.

    Args:
        urdf_path: Baxter URDF (``robot_model.write_urdf``) with ``<side>_gripper`` links.
            Only its kinematics are used: visuals and collisions are stripped before loading,
            which makes start-up fast and independent of mesh files.
        client: a pybullet client to load into instead of a new DIRECT one (it must not be the
            live simulation's client). A client passed in is not disconnected by :meth:`close`.
        position_tolerance: metres between requested and achieved endpoint position.
        orientation_tolerance: radians between requested and achieved orientation.
        rounds: pybullet IK calls per seed at most.
        iterations: ``maxNumIterations`` of each pybullet IK call.
        agree: stop after this many seeds stalled at the same error of >= 2 cm (the pose is
            beyond the workspace edge, see ``_beyond_workspace``); 0: always try every seed.
    """

    def __init__(
        self,
        urdf_path: str | os.PathLike[str],
        *,
        client: BulletClient | None = None,
        position_tolerance: float = 1e-3,
        orientation_tolerance: float = 0.01,
        rounds: int = 8,
        iterations: int = 25,
        agree: int = 5,
    ) -> None:
        self._own_client = client is None
        self._p = BulletClient(connection_mode=pybullet.DIRECT) if client is None else client
        self.position_tolerance = position_tolerance
        self.orientation_tolerance = orientation_tolerance
        self._rounds, self._iterations = rounds, iterations
        self._agree = agree
        self._body = self._load_kinematics(Path(urdf_path))
        p, body = self._p, self._body
        joints: dict[str, int] = {}
        links: dict[str, int] = {}
        movable: list[int] = []
        for i in range(p.getNumJoints(body)):
            info = p.getJointInfo(body, i)
            joints[info[1].decode()] = i
            links[info[12].decode()] = i
            if info[2] != pybullet.JOINT_FIXED:
                movable.append(i)
        dof_of = {j: k for k, j in enumerate(movable)}
        self._arm: dict[str, list[int]] = {}
        self._arm_dofs: dict[str, list[int]] = {}
        self._tip: dict[str, int] = {}
        for side in SIDES:
            try:
                self._arm[side] = [joints[n] for n in arm_joint_names(side)]
                self._tip[side] = links[f"{side}_gripper"]
            except KeyError as exc:
                raise ValueError(f"{urdf_path}: no joint/link {exc} for the {side} arm") from exc
            self._arm_dofs[side] = [dof_of[j] for j in self._arm[side]]
        self._shoulder: dict[str, np.ndarray] = {}
        self._reach: dict[str, float] = {}
        for side in SIDES:
            self._shoulder[side], self._reach[side] = self._reach_bound(side)
        # Small damping: pybullet's default DLS damping converges too slowly for 1 mm / 0.01 rad.
        self._damping = [0.005] * len(movable)

    def close(self) -> None:
        """Disconnect the private pybullet client (no-op for a client passed in)."""
        if self._own_client:
            self._p.disconnect()
            self._own_client = False

    # -- public API --------------------------------------------------------------------------

    def fk(
        self, side: str, joints: Mapping[str, float]
    ) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
        """Pose of ``<side>_gripper`` in ``base`` (position, quaternion xyzw) for 7 arm angles."""
        names = arm_joint_names(side)
        missing = [n for n in names if n not in joints]
        if missing:
            raise ValueError(f"fk: missing joint angles {missing}")
        pos, quat = self._fk(side, np.array([joints[n] for n in names], dtype=float))
        x, y, z = (float(v) for v in pos)
        qx, qy, qz, qw = (float(v) for v in quat)
        return (x, y, z), (qx, qy, qz, qw)

    def solve(
        self,
        side: str,
        position: Sequence[float],
        orientation_xyzw: Sequence[float],
        seed_mode: int = SEED_AUTO,
        user_seed: Mapping[str, float] | None = None,
        current: Mapping[str, float] | None = None,
    ) -> IKResult:
        """Solve one pose of the SDK's ``SolvePositionIK`` request.

        Args:
            side: "left" or "right".
            position: endpoint position in ``base`` (m).
            orientation_xyzw: endpoint orientation in ``base`` (normalised here).
            seed_mode: SEED_AUTO, SEED_USER, SEED_CURRENT or SEED_NS_MAP.
            user_seed: the request's ``seed_angles`` by joint name (missing joints are taken
                from ``current``, else from the neutral pose).
            current: the arm's current angles by joint name.

        Returns:
            The first valid solution in seed order, with ``result_type`` = the seed type that
            produced it; or ``valid=False, result_type=RESULT_INVALID``.
        """
        names = arm_joint_names(side)
        target_p = np.asarray(position, dtype=float)
        target_q = np.asarray(orientation_xyzw, dtype=float)
        with np.errstate(over="ignore", invalid="ignore"):  # a 1e308 component: inf, refused below
            norm = float(np.linalg.norm(target_q)) if target_q.shape == (4,) else 0.0
        if target_p.shape != (3,) or not np.all(np.isfinite(target_p)) or not math.isfinite(norm) or norm < 1e-9:
            return IKResult(False, dict(zip(names, NEUTRAL)), RESULT_INVALID)
        target_q = target_q / norm
        with np.errstate(over="ignore"):
            far = np.linalg.norm(target_p - self._shoulder[side]) > self._reach[side] + self.position_tolerance
        if far:
            return IKResult(False, dict(zip(names, NEUTRAL)), RESULT_INVALID)  # out of reach: skip seeds
        fallback = self._as_vector(names, current, np.array(NEUTRAL)) if current else np.array(NEUTRAL)
        seeds: list[tuple[int, np.ndarray]] = []
        if seed_mode in (SEED_AUTO, SEED_USER) and user_seed:
            seeds.append((SEED_USER, self._as_vector(names, user_seed, fallback)))
        if seed_mode in (SEED_AUTO, SEED_CURRENT) and current:
            seeds.append((SEED_CURRENT, fallback))
        if seed_mode in (SEED_AUTO, SEED_NS_MAP):
            mirror = _MIRROR if side == "right" else np.ones(7)
            seeds.extend((SEED_NS_MAP, np.array(s) * mirror) for s in _NS_SEEDS_LEFT)
        best_q, best_err = fallback, math.inf
        failed: list[float] = []
        for seed_type, seed in seeds:
            ok, q, err = self._refine(side, target_p, target_q, seed)
            if ok:
                return IKResult(True, dict(zip(names, q.tolist())), seed_type)
            if err < best_err:
                best_q, best_err = q, err
            failed.append(err)
            if self._beyond_workspace(failed, best_err):
                break
        return IKResult(False, dict(zip(names, best_q.tolist())), RESULT_INVALID)

    def _beyond_workspace(self, failed: list[float], best: float) -> bool:
        """True when ``agree`` seeds have stalled at about the same error (within 15 % + 3 mm) of at least 2 cm:
        the pose lies beyond the edge of the workspace, which every seed converges to. Such a pose
        (a far position for one arm) cost all 17 seeds, 60-300 ms, and the reach check asks many;
        a reachable pose is solved by one of the first seeds, or they stall at different errors.
        Measured on 600 random reachable poses and 300 far-side gripper-down poses: the same poses
        solved as with every seed, failures 4-5x faster (benchmarks/bench_ik.py, "far side")."""
        if self._agree <= 0 or best < 0.02:
            return False
        return sum(e < 1.15 * best + 0.003 for e in failed) >= self._agree

    # -- internals ---------------------------------------------------------------------------

    def _load_kinematics(self, urdf_path: Path) -> int:
        root = ET.parse(urdf_path).getroot()
        for link in root.iter("link"):
            for tag in ("visual", "collision"):
                for el in link.findall(tag):
                    link.remove(el)
        fd, tmp = tempfile.mkstemp(suffix=".urdf", prefix="baxter_ik_")
        try:
            with os.fdopen(fd, "w") as f:
                f.write(ET.tostring(root, encoding="unicode"))
            return self._p.loadURDF(tmp, useFixedBase=True)
        finally:
            os.unlink(tmp)

    def _reach_bound(self, side: str) -> tuple[np.ndarray, float]:
        """Shoulder point and an upper bound of its distance to the endpoint.

        Consecutive joint origins along the chain are rigidly linked, so the sum of their
        distances (measured in any configuration) bounds the reach by the triangle inequality.
        """
        p, body = self._p, self._body
        self._fk(side, np.array(NEUTRAL))
        points = [np.array(p.getLinkState(body, j, computeForwardKinematics=True)[4]) for j in self._arm[side]]
        points.append(np.array(p.getLinkState(body, self._tip[side], computeForwardKinematics=True)[4]))
        return points[0], float(sum(np.linalg.norm(b - a) for a, b in zip(points, points[1:])))

    @staticmethod
    def _as_vector(names: list[str], angles: Mapping[str, float], default: np.ndarray) -> np.ndarray:
        q = np.array([float(angles.get(n, d)) for n, d in zip(names, default)])
        return _into_limits(np.where(np.isfinite(q), q, default))

    def _fk(self, side: str, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        for j, v in zip(self._arm[side], q):
            self._p.resetJointState(self._body, j, float(v))
        state = self._p.getLinkState(self._body, self._tip[side], computeForwardKinematics=True)
        return np.array(state[4]), np.array(state[5])  # URDF link frame, not the COM frame

    def _errors(self, side: str, q: np.ndarray, tp: np.ndarray, tq: np.ndarray) -> tuple[float, float]:
        pos, quat = self._fk(side, q)
        dot = min(1.0, abs(float(np.dot(quat, tq))))
        return float(np.linalg.norm(pos - tp)), 2.0 * math.acos(dot)

    def _refine(self, side: str, tp: np.ndarray, tq: np.ndarray, seed: np.ndarray) -> tuple[bool, np.ndarray, float]:
        """Iterate pybullet IK from ``seed``; returns (valid, angles, combined error)."""
        q = _into_limits(seed)
        best_q, best, stalls = q, math.inf, 0
        dofs = self._arm_dofs[side]
        for _ in range(self._rounds):
            self._fk(side, q)  # pybullet IK starts from the body's current joint state
            sol = self._p.calculateInverseKinematics(
                self._body,
                self._tip[side],
                tp.tolist(),
                tq.tolist(),
                jointDamping=self._damping,
                maxNumIterations=self._iterations,
                residualThreshold=1e-6,
            )
            q = _into_limits(np.array([sol[d] for d in dofs]))
            dp, dq = self._errors(side, q, tp, tq)
            if dp <= self.position_tolerance and dq <= self.orientation_tolerance:
                return True, q, dp + 0.1 * dq
            err = dp + 0.1 * dq
            stalls = stalls + 1 if err > 0.8 * best else 0
            if err < best:
                best_q, best = q, err
            if stalls >= 2:  # not converging from this seed: let the next seed try
                break
        return False, best_q, best


def _into_limits(q: np.ndarray) -> np.ndarray:
    """Wrap angles by 2π into the joint range where that fits, then clip (roll joints span ~2π)."""
    q = np.nan_to_num(np.array(q, dtype=float), nan=0.0, posinf=0.0, neginf=0.0)
    two_pi = 2.0 * math.pi
    down = q - np.ceil((q - _UPPER) / two_pi) * two_pi  # largest q - n·2π that is <= upper
    up = q + np.ceil((_LOWER - q) / two_pi) * two_pi  # smallest q + n·2π that is >= lower
    q = np.where((q > _UPPER) & (down >= _LOWER), down, q)
    q = np.where((q < _LOWER) & (up <= _UPPER), up, q)
    return np.clip(q, _LOWER, _UPPER)
