"""Joint trajectory interpolation for the trajectory action server (numpy only, no ROS).

Why our own: the server streams a set-point every control tick (100 Hz) between the waypoints a
client sends (MoveIt sends 5-50, baxter_examples' client 2-4). The three methods have the names
of the upstream server's ``--interpolation`` choices, with the same intent:

* ``bezier`` (default): a smooth (C2) cubic curve through every waypoint position, in time;
  the first and last point's velocities are kept (0 when not given), intermediate given
  velocities are not enforced.
* ``bezier_with_velocity``: a cubic through every waypoint with the waypoint's *given*
  velocity (every point must carry velocities).
* ``minjerk``: a quintic (minimum-jerk) segment between each pair of waypoints with their
  velocities and accelerations; missing velocities are estimated from the neighbouring slopes,
  missing accelerations are 0.

The trajectory always ends at rest: the last point's velocity and acceleration are forced to 0
(upstream does the same), so the arm stops at the final position.
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from ...core.errors import IroproInputError

METHODS = ("bezier", "bezier_with_velocity", "minjerk")


class TrajectoryError(IroproInputError, ValueError):
    """The waypoints cannot be interpolated (bad times, sizes or values); the text says why."""


class Interpolator:
    """Positions, velocities and accelerations at any time of a multi-joint waypoint trajectory.

    ``times`` (s from the trajectory's start, strictly increasing), ``positions`` (n x joints),
    optional ``velocities`` / ``accelerations`` of the same shape.
    """

    def __init__(
        self,
        times: Sequence[float],
        positions: Sequence[Sequence[float]],
        velocities: Optional[Sequence[Sequence[float]]] = None,
        accelerations: Optional[Sequence[Sequence[float]]] = None,
        method: str = "bezier",
    ) -> None:
        if method not in METHODS:
            raise TrajectoryError(f"interpolation must be one of {list(METHODS)}, got {method!r}")
        t = np.asarray(times, dtype=float)
        p = np.asarray(positions, dtype=float)
        if t.ndim != 1 or len(t) < 2:
            raise TrajectoryError("a trajectory needs at least two points (start and end)")
        if p.shape[0] != len(t) or p.ndim != 2:
            raise TrajectoryError(f"{len(t)} times but positions of shape {p.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(p))):
            raise TrajectoryError("times and positions must be finite numbers (no NaN or inf)")
        if np.any(np.diff(t) <= 0):
            k = int(np.argmax(np.diff(t) <= 0)) + 1
            raise TrajectoryError(
                f"time_from_start must increase strictly: point {k} is at {t[k]:.3f} s, "
                f"not after point {k - 1} at {t[k - 1]:.3f} s"
            )
        v = self._optional(velocities, p.shape, "velocities")
        a = self._optional(accelerations, p.shape, "accelerations")
        if method == "bezier_with_velocity" and v is None:
            raise TrajectoryError("interpolation 'bezier_with_velocity' needs velocities on every point")
        self.method, self.t, self.p = method, t, p
        self.end_time = float(t[-1])
        if v is not None:
            v = v.copy()
            v[-1] = 0.0
        if a is not None:
            a = a.copy()
            a[-1] = 0.0
        if method == "bezier":
            v0 = v[0] if v is not None else np.zeros(p.shape[1])
            self._v = _clamped_spline_velocities(t, p, v0, np.zeros(p.shape[1]))
            self._a = None
        elif method == "bezier_with_velocity":
            self._v, self._a = v, None
        else:
            self._v = v if v is not None else _estimated_velocities(t, p)
            self._a = a if a is not None else np.zeros_like(p)

    @staticmethod
    def _optional(values: Optional[Sequence[Sequence[float]]], shape: tuple, what: str) -> Optional[np.ndarray]:
        if values is None:
            return None
        arr = np.asarray(values, dtype=float)
        if arr.shape != shape:
            raise TrajectoryError(
                f"{what} must have one value per joint on every point: shape {arr.shape}, not {shape}"
            )
        if not np.all(np.isfinite(arr)):
            raise TrajectoryError(f"{what} must be finite numbers (no NaN or inf)")
        return arr

    def sample(self, time: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(positions, velocities, accelerations) at ``time`` s; before the start the first point,
        after the end the last point at rest."""
        t = self.t
        if time <= t[0]:
            return self.p[0].copy(), np.zeros(self.p.shape[1]), np.zeros(self.p.shape[1])
        if time >= t[-1]:
            return self.p[-1].copy(), np.zeros(self.p.shape[1]), np.zeros(self.p.shape[1])
        k = int(np.searchsorted(t, time, side="right")) - 1
        h = t[k + 1] - t[k]
        s = (time - t[k]) / h
        p0, p1 = self.p[k], self.p[k + 1]
        v0, v1 = self._v[k] * h, self._v[k + 1] * h  # velocities in units of the segment's parameter s
        if self._a is None:
            return _cubic(s, h, p0, p1, v0, v1)
        return _quintic(s, h, p0, p1, v0, v1, self._a[k] * h * h, self._a[k + 1] * h * h)


def _cubic(s: float, h: float, p0, p1, v0, v1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # noqa: ANN001
    """Cubic Hermite segment at parameter s in [0, 1] (derivatives converted back to seconds)."""
    s2, s3 = s * s, s * s * s
    pos = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * v0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * v1
    vel = (6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * v0 + (-6 * s2 + 6 * s) * p1 + (3 * s2 - 2 * s) * v1
    acc = (12 * s - 6) * p0 + (6 * s - 4) * v0 + (-12 * s + 6) * p1 + (6 * s - 2) * v1
    return pos, vel / h, acc / (h * h)


def _quintic(s: float, h: float, p0, p1, v0, v1, a0, a1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # noqa: ANN001
    """Quintic Hermite segment (the minimum-jerk curve between these boundary states)."""
    s2, s3, s4, s5 = s**2, s**3, s**4, s**5
    h0 = 1 - 10 * s3 + 15 * s4 - 6 * s5
    h1 = s - 6 * s3 + 8 * s4 - 3 * s5
    h2 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5
    h3 = 0.5 * s3 - s4 + 0.5 * s5
    h4 = -4 * s3 + 7 * s4 - 3 * s5
    h5 = 10 * s3 - 15 * s4 + 6 * s5
    d0 = -30 * s2 + 60 * s3 - 30 * s4
    d1 = 1 - 18 * s2 + 32 * s3 - 15 * s4
    d2 = s - 4.5 * s2 + 6 * s3 - 2.5 * s4
    d3 = 1.5 * s2 - 4 * s3 + 2.5 * s4
    d4 = -12 * s2 + 28 * s3 - 15 * s4
    e0 = -60 * s + 180 * s2 - 120 * s3
    e1 = -36 * s + 96 * s2 - 60 * s3
    e2 = 1 - 9 * s + 18 * s2 - 10 * s3
    e3 = 3 * s - 12 * s2 + 10 * s3
    e4 = -24 * s + 84 * s2 - 60 * s3
    pos = h0 * p0 + h1 * v0 + h2 * a0 + h3 * a1 + h4 * v1 + h5 * p1
    vel = d0 * p0 + d1 * v0 + d2 * a0 + d3 * a1 + d4 * v1 - d0 * p1
    acc = e0 * p0 + e1 * v0 + e2 * a0 + e3 * a1 + e4 * v1 - e0 * p1
    return pos, vel / h, acc / (h * h)


def _clamped_spline_velocities(t: np.ndarray, p: np.ndarray, v0: np.ndarray, vn: np.ndarray) -> np.ndarray:
    """Waypoint velocities of the C2 cubic spline through ``p`` with end velocities v0, vn."""
    n = len(t)
    if n == 2:
        return np.stack([v0, vn])
    h = np.diff(t)
    slope = np.diff(p, axis=0) / h[:, None]
    # continuity of acceleration at each interior point k: h[k] v[k-1] + 2 (h[k-1] + h[k]) v[k] + h[k-1] v[k+1]
    #   = 3 (h[k] slope[k-1] + h[k-1] slope[k])
    m = n - 2
    lhs = np.zeros((m, m))
    rhs = 3 * (h[1:, None] * slope[:-1] + h[:-1, None] * slope[1:])
    for i in range(m):
        lhs[i, i] = 2 * (h[i] + h[i + 1])
        if i > 0:
            lhs[i, i - 1] = h[i + 1]
        if i < m - 1:
            lhs[i, i + 1] = h[i]
    rhs[0] -= h[1] * v0
    rhs[-1] -= h[-2] * vn
    inner = np.linalg.solve(lhs, rhs)
    return np.vstack([v0, inner, vn])


def _estimated_velocities(t: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Velocities at the waypoints for minjerk when none are given: the mean of the two adjacent
    slopes, 0 where the motion turns back (a local extremum) and at both ends."""
    slope = np.diff(p, axis=0) / np.diff(t)[:, None]
    v = np.zeros_like(p)
    if len(t) > 2:
        left, right = slope[:-1], slope[1:]
        v[1:-1] = np.where(left * right > 0, 0.5 * (left + right), 0.0)
    return v
