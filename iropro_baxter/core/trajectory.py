"""One smooth, time-parameterised joint trajectory along a joint path.

Why: the SDK's POSITION mode moves each joint toward its target at its own speed limit, so the
wrist (4 rad/s) arrives long before the shoulder (1.5 rad/s) and the gripper leaves the line that
was checked (issue 15: a "move to 10 cm above" dipped to the table). Here all joints follow one
path parameter s, so the path the arm takes *is* the checked path, and each corner of a planned
path is rounded by a circular blend of bounded size instead of a stop (Kunz & Stilman, "Time-
optimal trajectory generation for path following with bounded acceleration and velocity", RSS
2012). The blended path is what must be collision-checked: :meth:`JointPath.points` samples it.

Timing: on a fine grid along s the fastest speed allowed by every joint's velocity limit (scaled
by the speed ratio) and, on blends, by the centripetal acceleration; then forward and backward
passes with bounded tangential acceleration from rest to rest. Between grid points s̈ is
constant, so velocities and accelerations stay within the limits everywhere, not only at samples.

Pure numpy. Angles in rad, order s0..w2 (any length n works; Baxter's arms have 7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .baxter import ARM_LIMITS, ARM_SUFFIXES
from .errors import IroproInputError

#: Baxter's joint velocity limits (rad/s, URDF): s0, s1, e0, e1 1.5; w0, w1, w2 4.0.
VELOCITY_LIMITS: tuple[float, ...] = tuple(ARM_LIMITS[s][2] for s in ARM_SUFFIXES)
#: Acceleration bounds (rad/s²; our choice, Baxter publishes none): full speed in ~0.75 s at
#: speed ratio 1, ~0.2 s at the SDK's default 0.3.
ACCEL_LIMITS: tuple[float, ...] = (2.0, 2.0, 2.0, 2.0, 5.0, 5.0, 5.0)
DEFAULT_SPEED_RATIO: float = 0.3  # as the SDK's POSITION mode
DEFAULT_DEVIATION: float = 0.05  # rad: how far a corner's blend may pass from the waypoint
_GRID: float = 0.01  # rad of path length between timing grid points


class TrajectoryError(IroproInputError, ValueError):
    """Bad trajectory input; the message names the field and the fix."""


@dataclass(frozen=True)
class TrajectoryPoint:
    """One sample: time from the start (s), joint positions (rad), joint velocities (rad/s)."""

    t: float
    positions: tuple[float, ...]
    velocities: tuple[float, ...]


@dataclass(frozen=True)
class _Piece:
    """A line (radius 0) from ``a`` along unit ``u``, or a circular arc c + r(x cos φ + y sin φ)."""

    start: float  # path parameter s at its beginning
    length: float
    a: np.ndarray  # line start, or arc centre
    u: np.ndarray  # line direction, or arc x
    y: np.ndarray | None = None  # arc y (None: a line)
    r: float = 0.0
    corner: int = -1  # an arc's interior waypoint (0-based among the interior ones)

    def eval(self, ds: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, dq/ds, d²q/ds²) at ``ds`` from the piece's start."""
        if self.y is None:
            return self.a + self.u * ds, self.u, np.zeros_like(self.u)
        phi = ds / self.r
        c, s = math.cos(phi), math.sin(phi)
        return (
            self.a + self.r * (self.u * c + self.y * s),
            -self.u * s + self.y * c,
            -(self.u * c + self.y * s) / self.r,
        )


class JointPath:
    """The geometric path: the waypoints' straight segments with each corner blended by an arc
    that passes at most ``deviation[k]`` from interior waypoint k (0: a sharp corner, where the
    arm must stop)."""

    def __init__(
        self, waypoints: Sequence[Sequence[float]], deviation: float | Sequence[float] = DEFAULT_DEVIATION
    ) -> None:
        pts = np.asarray(waypoints, dtype=float)
        if pts.ndim != 2 or len(pts) < 1 or not np.all(np.isfinite(pts)):
            raise TrajectoryError(f"waypoints: need a list of finite joint vectors, got shape {pts.shape}")
        n_int = max(0, len(pts) - 2)
        if isinstance(deviation, (int, float)):
            dev_all = np.full(n_int, float(deviation))
        else:
            dev_all = np.asarray(deviation, dtype=float)
        if dev_all.shape != (n_int,) or np.any(~(dev_all >= 0)):
            raise TrajectoryError(
                f"deviation: need one value >= 0 per interior waypoint ({n_int}), got {dev_all.tolist()}"
            )
        # repeated waypoints are dropped; each kept corner keeps its own deviation
        keep = [0] + [k for k in range(1, len(pts)) if np.linalg.norm(pts[k] - pts[k - 1]) > 1e-9]
        self.waypoints = pts[keep]
        self.deviation = np.array([dev_all[k - 1] for k in keep[1:-1]], dtype=float)
        self.pieces: list[_Piece] = []
        self.stops: list[float] = []  # s of sharp corners (speed 0 there)
        self._build()
        self.length = self.pieces[-1].start + self.pieces[-1].length if self.pieces else 0.0

    def _build(self) -> None:
        w = self.waypoints
        s, cur = 0.0, w[0]
        for k in range(1, len(w) - 1):
            y1 = (w[k] - w[k - 1]) / np.linalg.norm(w[k] - w[k - 1])
            y2 = (w[k + 1] - w[k]) / np.linalg.norm(w[k + 1] - w[k])
            alpha = math.acos(float(np.clip(np.dot(y1, y2), -1.0, 1.0)))
            ell = 0.0
            if 1e-6 < alpha < math.pi - 1e-3 and self.deviation[k - 1] > 0:
                ell = min(
                    float(np.linalg.norm(w[k] - w[k - 1])) / 2,
                    float(np.linalg.norm(w[k + 1] - w[k])) / 2,
                    self.deviation[k - 1] * math.sin(alpha / 2) / (1 - math.cos(alpha / 2)),
                )
            end = w[k] - ell * y1
            s = self._line(s, cur, end)
            if ell > 1e-9:
                r = ell / math.tan(alpha / 2)
                centre = w[k] + (y2 - y1) / np.linalg.norm(y2 - y1) * r / math.cos(alpha / 2)
                x = (end - centre) / np.linalg.norm(end - centre)
                self.pieces.append(_Piece(s, r * alpha, centre, x, y1, r, k - 1))
                s += r * alpha
                cur = w[k] + ell * y2
            else:
                cur = end
                if alpha > 1e-6:
                    self.stops.append(s)
        self._line(s, cur, w[-1])

    def _line(self, s: float, a: np.ndarray, b: np.ndarray) -> float:
        d = float(np.linalg.norm(b - a))
        if d > 1e-12:
            self.pieces.append(_Piece(s, d, a.copy(), (b - a) / d))
        return s + d

    def _piece_at(self, s: float) -> _Piece:
        for p in self.pieces:
            if s <= p.start + p.length:
                return p
        return self.pieces[-1]

    def eval(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, dq/ds, d²q/ds²) at path parameter ``s`` (clamped to [0, length])."""
        if not self.pieces:
            z = np.zeros(self.waypoints.shape[1])
            return self.waypoints[0].copy(), z, z
        p = self._piece_at(s)
        return p.eval(min(max(s - p.start, 0.0), p.length))

    def points(self, weights: Sequence[float], step: float, arcs_only: bool = False) -> list[tuple[int, np.ndarray]]:
        """Configurations along the path, as (corner of the arc or -1, q), such that between
        neighbours Σ weights_i |Δq_i| <= ``step``: with lever arms (m/rad) as weights, no point of
        the arm moves more than ``step`` between two checked configurations. ``arcs_only``: only
        the blends (the straight parts lie on segments checked before)."""
        wts = np.abs(np.asarray(weights, dtype=float))
        if not step > 0 or wts.shape != (self.waypoints.shape[1],):
            raise TrajectoryError(f"points: need step > 0 and one weight per joint, got {step}, {wts.tolist()}")
        out: list[tuple[int, np.ndarray]] = [] if arcs_only else [(-1, self.waypoints[0].copy())]
        for p in self.pieces:
            if arcs_only and p.y is None:
                continue
            if p.y is None:
                bound = float(np.dot(wts, np.abs(p.u))) * p.length
            else:  # |dq_i/ds| <= hypot(x_i, y_i) along an arc
                bound = float(np.dot(wts, np.hypot(p.u, p.y))) * p.length
            n = max(1, int(math.ceil(bound / step)))
            out += [(p.corner, p.eval(p.length * j / n)[0]) for j in range(1, n + 1)]
        if not arcs_only:
            out[-1] = (-1, self.waypoints[-1].copy())
        return out


class Trajectory:
    """A time-parameterised :class:`JointPath`: rest at both ends, joints synchronised."""

    def __init__(self, path: JointPath, s: np.ndarray, v: np.ndarray) -> None:
        self.path = path
        self._s, self._v = s, v
        ds = np.diff(s)
        dt = np.where(ds > 0, 2.0 * ds / np.maximum(v[:-1] + v[1:], 1e-12), 0.0)
        self._t = np.concatenate([[0.0], np.cumsum(dt)])
        self.duration = float(self._t[-1])

    def at(self, t: float) -> TrajectoryPoint:
        """Positions and velocities at time ``t`` (clamped to [0, duration])."""
        t = min(max(float(t), 0.0), self.duration)
        if t >= self.duration:
            q = self.path.waypoints[-1]
            return TrajectoryPoint(t, tuple(float(x) for x in q), (0.0,) * len(q))
        k = int(np.searchsorted(self._t, t, side="right")) - 1
        k = min(max(k, 0), len(self._s) - 2)
        ds = self._s[k + 1] - self._s[k]
        v0, v1 = self._v[k], self._v[k + 1]
        acc = (v1 * v1 - v0 * v0) / (2.0 * ds) if ds > 0 else 0.0
        tau = t - self._t[k]
        s = min(self._s[k] + v0 * tau + 0.5 * acc * tau * tau, self._s[k + 1])
        sd = max(v0 + acc * tau, 0.0)
        q, dq, _ = self.path.eval(s)
        if t == 0.0:
            q = self.path.waypoints[0]
        return TrajectoryPoint(t, tuple(float(x) for x in q), tuple(float(x) for x in dq * sd))

    def sample(self, rate: float = 100.0) -> list[TrajectoryPoint]:
        """Samples every 1/``rate`` s from 0, plus the exact end (what is streamed to the arm)."""
        if not rate > 0:
            raise TrajectoryError(f"rate: {rate} Hz must be > 0")
        n = int(math.floor(self.duration * rate + 1e-9))
        out = [self.at(k / rate) for k in range(n + 1)]
        if out[-1].t < self.duration - 1e-9:
            out.append(self.at(self.duration))
        return out


def _limits(vec: Sequence[float] | None, default: Sequence[float], n: int, what: str) -> np.ndarray:
    a = np.asarray(default if vec is None else vec, dtype=float)
    if a.shape != (n,) or np.any(~np.isfinite(a)) or np.any(a <= 0):
        raise TrajectoryError(f"{what}: need {n} positive limits, got {a.tolist()}")
    return a


def time_parameterize(
    waypoints: Sequence[Sequence[float]] | JointPath,
    speed_ratio: float = DEFAULT_SPEED_RATIO,
    deviation: float | Sequence[float] = DEFAULT_DEVIATION,
    velocity_limits: Sequence[float] | None = None,
    accel_limits: Sequence[float] | None = None,
) -> Trajectory:
    """The fastest rest-to-rest trajectory along the (blended) path within the limits.

    Args:
        waypoints: joint vectors (or a :class:`JointPath` already built and checked).
        speed_ratio: fraction (0, 1] of the joint velocity limits, as the SDK's speed ratio.
        deviation: max distance (rad) of each corner's blend from its waypoint; 0 stops there.
        velocity_limits / accel_limits: per joint; default Baxter's (:data:`VELOCITY_LIMITS`,
            :data:`ACCEL_LIMITS`).
    """
    if not 0.0 < speed_ratio <= 1.0:
        raise TrajectoryError(f"speed_ratio: {speed_ratio} must be in (0, 1] (the SDK's default is 0.3)")
    path = waypoints if isinstance(waypoints, JointPath) else JointPath(waypoints, deviation)
    n = path.waypoints.shape[1]
    vmax = _limits(velocity_limits, VELOCITY_LIMITS if n == 7 else [1.0] * n, n, "velocity_limits") * speed_ratio
    amax = _limits(accel_limits, ACCEL_LIMITS if n == 7 else [1.0] * n, n, "accel_limits")
    if path.length == 0.0:
        return Trajectory(path, np.array([0.0, 0.0]), np.array([0.0, 0.0]))
    s, vlim_iv, acc_iv = _grid(path, vmax, amax)
    vl = np.minimum(np.concatenate([[vlim_iv[0]], vlim_iv]), np.concatenate([vlim_iv, [vlim_iv[-1]]]))
    vl[0] = vl[-1] = 0.0
    for stop in path.stops:
        vl[int(np.argmin(np.abs(s - stop)))] = 0.0
    v = vl.tolist()
    ds, acc = np.diff(s).tolist(), acc_iv.tolist()
    for k in range(len(ds)):  # forward: accelerate as hard as allowed
        v[k + 1] = min(v[k + 1], math.sqrt(v[k] * v[k] + 2.0 * acc[k] * ds[k]))
    for k in range(len(ds) - 1, -1, -1):  # backward: brake in time
        v[k] = min(v[k], math.sqrt(v[k + 1] * v[k + 1] + 2.0 * acc[k] * ds[k]))
    return Trajectory(path, s, np.array(v))


def _grid(path: JointPath, vmax: np.ndarray, amax: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grid points along s, and per interval the speed limit and the tangential acceleration
    bound. On a line dq/ds is constant. On an arc |dq_i/ds| can grow by at most |q''_i|·h inside
    an interval of length h, and half of each joint's acceleration is kept for the centripetal
    part q''·ṡ², which bounds ṡ² <= 0.5·a_i / |q''_i|."""
    s_parts: list[np.ndarray] = [np.zeros(1)]
    v_parts: list[np.ndarray] = []
    a_parts: list[np.ndarray] = []
    for p in path.pieces:
        m = max(2, int(math.ceil(p.length / _GRID)))
        h = p.length / m
        s_parts.append(p.start + h * np.arange(1, m + 1))
        with np.errstate(divide="ignore", invalid="ignore"):
            if p.y is None:
                bound = np.abs(p.u)
                v = float(np.min(np.where(bound > 1e-12, vmax / bound, np.inf)))
                a = float(np.min(np.where(bound > 1e-12, amax / bound, np.inf)))
                v_parts.append(np.full(m, v))
                a_parts.append(np.full(m, a))
                continue
            phi = h * np.arange(m + 1) / p.r
            dq = np.abs(-np.outer(np.sin(phi), p.u) + np.outer(np.cos(phi), p.y))
            curv = np.hypot(p.u, p.y) / p.r
            bound = np.maximum(dq[:-1], dq[1:]) + curv * h
            v_iv = np.min(np.where(bound > 1e-12, vmax / bound, np.inf), axis=1)
            v_cen = float(np.min(np.where(curv > 1e-12, np.sqrt(0.5 * amax / curv), np.inf)))
            v_parts.append(np.minimum(v_iv, v_cen))
            a_parts.append(np.min(np.where(bound > 1e-12, 0.5 * amax / bound, np.inf), axis=1))
    return np.concatenate(s_parts), np.concatenate(v_parts), np.concatenate(a_parts)
