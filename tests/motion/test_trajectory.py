"""Time parameterisation: properties over random joint paths (hypothesis), and the blend shape."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iropro_baxter.core.baxter import ARM_LIMITS, ARM_SUFFIXES, NEUTRAL
from iropro_baxter.core.trajectory import ACCEL_LIMITS, VELOCITY_LIMITS, JointPath, TrajectoryError, time_parameterize

LO = np.array([ARM_LIMITS[s][0] for s in ARM_SUFFIXES])
HI = np.array([ARM_LIMITS[s][1] for s in ARM_SUFFIXES])

joint_vec = st.lists(st.floats(0.0, 1.0), min_size=7, max_size=7).map(lambda u: LO + np.array(u) * (HI - LO))
paths = st.lists(joint_vec, min_size=2, max_size=6)


def _dist_to_polyline(q: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Distance of each row of ``q`` to the polyline through ``pts``."""
    best = np.full(len(q), np.inf)
    for a, b in zip(pts, pts[1:]):
        d = b - a
        t = np.zeros(len(q)) if not d.any() else np.clip((q - a) @ d / np.dot(d, d), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(q - (a + t[:, None] * d), axis=1))
    return best


@settings(max_examples=50, deadline=None, database=None)
@given(paths, st.floats(0.1, 1.0), st.sampled_from([0.0, 0.02, 0.1]))
def test_limits_endpoints_time_and_path(wps: list[np.ndarray], ratio: float, dev: float) -> None:
    traj = time_parameterize(wps, speed_ratio=ratio, deviation=dev)
    samples = traj.sample(100.0)
    t = np.array([s.t for s in samples])
    q = np.array([s.positions for s in samples])
    v = np.array([s.velocities for s in samples])
    # endpoints exact, at rest
    assert np.array_equal(q[0], wps[0]) and np.array_equal(q[-1], wps[-1])
    assert not v[0].any() and not v[-1].any()
    # time strictly increasing, 10 ms apart but for the last sample, which ends exactly at duration
    assert np.all(np.diff(t) > 0) and t[0] == 0.0 and t[-1] == pytest.approx(traj.duration)
    assert np.allclose(np.diff(t)[:-1], 0.01)
    # velocity limits at the speed ratio; acceleration limits between samples (mean over 10 ms)
    assert np.all(np.abs(v) <= np.array(VELOCITY_LIMITS) * ratio * (1 + 1e-9) + 1e-12)
    if len(t) > 2:
        acc = np.diff(v, axis=0) / np.diff(t)[:, None]
        assert np.all(np.abs(acc) <= np.array(ACCEL_LIMITS) * (1 + 1e-6) + 1e-9)
    # every sample lies on the path: on the waypoint polyline, or within its corners' blends
    assert np.all(_dist_to_polyline(q, np.asarray(wps)) <= dev + 1e-9)


@settings(max_examples=30, deadline=None, database=None)
@given(joint_vec, joint_vec, st.floats(0.1, 1.0))
def test_a_straight_segment_moves_all_joints_together(a: np.ndarray, b: np.ndarray, ratio: float) -> None:
    """The SDK's per-joint speed limit lets the wrist arrive first; here every joint is the same
    fraction of the way at every instant, so the arm stays on the checked segment."""
    traj = time_parameterize([a, b], speed_ratio=ratio)
    span = b - a
    if not np.any(np.abs(span) > 1e-6):
        return
    k = int(np.argmax(np.abs(span)))
    for s in traj.sample(50.0):
        frac = (np.array(s.positions)[k] - a[k]) / span[k]
        assert np.allclose(np.array(s.positions), a + frac * span, atol=1e-9)


def test_the_slowest_joint_sets_the_pace_at_the_speed_ratio() -> None:
    """s0 turning 1 rad at 0.3 x 1.5 rad/s cruises at 0.45 rad/s: about 1/0.45 s plus the ramps."""
    a = np.array(NEUTRAL)
    b = a + np.array([1.0, 0, 0, 0, 0, 0, 1.0])
    traj = time_parameterize([a, b], speed_ratio=0.3)
    peak = max(abs(s.velocities[0]) for s in traj.sample(100.0))
    assert peak == pytest.approx(0.45, rel=1e-6)
    ramp = 0.45 / ACCEL_LIMITS[0]
    assert traj.duration == pytest.approx(1.0 / 0.45 + ramp, rel=1e-3)


def test_a_corner_is_blended_without_stopping_and_a_zero_deviation_stops() -> None:
    a, m, b = np.zeros(7), np.array([0.5, 0, 0, 0.5, 0, 0, 0]), np.array([0.5, 0.5, 0, 1.0, 0, 0, 0])
    blended = time_parameterize([a, m, b], deviation=0.05)
    sharp = time_parameterize([a, m, b], deviation=0.0)
    assert any(p.y is not None for p in blended.path.pieces) and not sharp.path.stops == []

    def speed_near_corner(traj):  # type: ignore[no-untyped-def]
        return min(
            np.linalg.norm(s.velocities) for s in traj.sample(200.0) if np.linalg.norm(np.array(s.positions) - m) < 0.06
        )

    assert speed_near_corner(sharp) < 0.01 < speed_near_corner(blended)
    assert blended.duration < sharp.duration
    # the blend's middle passes the corner at the allowed deviation
    closest = min(np.linalg.norm(np.array(s.positions) - m) for s in blended.sample(500.0))
    assert closest == pytest.approx(0.05, abs=1e-4)


def test_points_for_checking_are_no_farther_apart_than_the_step() -> None:
    a, m, b = np.zeros(7), np.array([0.5, 0, 0, 0.5, 0, 0, 0]), np.array([0.5, 0.5, 0, 1.0, 0, 0, 0])
    path = JointPath([a, m, b], 0.05)
    w = np.array([1.4, 1.1, 1.0, 0.8, 0.7, 0.4, 0.3])
    pts = [q for _, q in path.points(w, 0.02)]
    assert np.array_equal(pts[0], a) and np.array_equal(pts[-1], b)
    gaps = [float(np.dot(w, np.abs(q2 - q1))) for q1, q2 in zip(pts, pts[1:])]
    assert max(gaps) <= 0.02 + 1e-12
    arcs = path.points(w, 0.02, arcs_only=True)
    assert arcs and all(k == 0 for k, _ in arcs)


def test_bad_input_is_named() -> None:
    with pytest.raises(TrajectoryError, match="speed_ratio"):
        time_parameterize([np.zeros(7), np.ones(7)], speed_ratio=0.0)
    with pytest.raises(TrajectoryError, match="deviation"):
        time_parameterize([np.zeros(7), np.ones(7), np.zeros(7)], deviation=[0.1, 0.2])
    with pytest.raises(TrajectoryError, match="waypoints"):
        time_parameterize([[0.0, float("nan")]])
    single = time_parameterize([NEUTRAL])
    assert single.duration == 0.0 and [s.positions for s in single.sample()] == [tuple(NEUTRAL)]
