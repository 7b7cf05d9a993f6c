"""RosRobotIO's trajectory stream (robot/io.py ``stream_trajectory``) against a fake limb and a fake
ROS clock: POSITION set-points along the trajectory, never more than two ticks of it per tick when
the robot's clock runs ahead, never faster than the clock after a stall, a halt stops it at the
next tick, arrival waited for at the end."""

from __future__ import annotations

from typing import Mapping

import numpy as np
import pytest

from iropro_baxter.core import baxter as rm
from iropro_baxter.core.ports import ArmTrajectory
from iropro_baxter.core.trajectory import time_parameterize
from iropro_baxter.robot import io as rio
from iropro_baxter.robot.limb import MotionHalted

NAMES = tuple(rm.arm_joint_names("left"))
A = rm.NEUTRAL
B = tuple(v + d for v, d in zip(rm.NEUTRAL, (0.4, -0.3, 0.2, 0.3, -0.5, 0.2, 0.6)))


class Beat:
    def check(self) -> None:
        pass


class FakeLimb:
    side = "left"

    def __init__(self, halt_after: int = -1) -> None:
        self.sent: list[tuple[dict[str, float], bool]] = []
        self.arrived: list[dict[str, float]] = []
        self.heartbeat = Beat()
        self.halted = False
        self._halt_after = halt_after

    def set_joint_positions(self, positions: Mapping[str, float], raw: bool = False) -> None:
        self.sent.append((dict(positions), raw))
        if len(self.sent) == self._halt_after:
            self.halted = True  # halt() from another thread, right after this set-point

    def joint_angles(self) -> dict[str, float]:
        return dict(self.sent[-1][0]) if self.sent else dict(zip(NAMES, A))

    def move_to_joint_positions(self, positions: Mapping[str, float], timeout: float, threshold: float) -> bool:
        self.arrived.append(dict(positions))
        return True


@pytest.fixture
def fast_clock(monkeypatch: pytest.MonkeyPatch) -> list[float]:
    """ROS time advancing 50 ms per call (a simulation five times faster than the stream)."""
    now = [100.0]

    def get_time() -> float:
        now[0] += 0.05
        return now[0]

    monkeypatch.setattr(rio.rospy, "get_time", get_time)
    monkeypatch.setattr(rio.rospy, "is_shutdown", lambda: False)
    monkeypatch.setattr(rio.time, "sleep", lambda s: None)
    return now


def _motion(speed: float = 0.6) -> ArmTrajectory:
    return ArmTrajectory("left", NAMES, time_parameterize([A, B], speed), "test")


def test_set_points_follow_the_trajectory_slowed_to_the_stream_and_end_at_arrival(fast_clock) -> None:  # type: ignore[no-untyped-def]
    limb, m = FakeLimb(), _motion()
    rio.stream_trajectory(limb, m, 0.6, timeout=5.0)  # type: ignore[arg-type]
    assert all(not raw for _, raw in limb.sent)  # POSITION mode
    pts = [[p[n] for n in NAMES] for p, _ in limb.sent]
    # each tick advances at most MAX_ADVANCE of trajectory time: compare with the samples themselves
    ticks = [m.trajectory.at(min(k * rio.MAX_ADVANCE, m.duration)).positions for k in range(1, len(pts) + 1)]
    assert np.allclose(pts, ticks, atol=1e-9)
    assert len(pts) == pytest.approx(m.duration / rio.MAX_ADVANCE, abs=2)
    assert limb.arrived == [m.final()] and np.allclose(pts[-1], B)


def test_a_halt_stops_the_stream_at_the_next_tick_and_holds(fast_clock) -> None:  # type: ignore[no-untyped-def]
    limb = FakeLimb(halt_after=5)
    with pytest.raises(MotionHalted, match="halted during its move"):
        rio.stream_trajectory(limb, _motion(), 0.6, timeout=5.0)  # type: ignore[arg-type]
    assert len(limb.sent) == 6 and limb.sent[-1][1] is True  # the hold where the arm is, as halt() sends
    assert limb.arrived == []


def test_a_trajectory_too_fast_for_the_speed_ratio_or_of_the_other_arm_is_refused(fast_clock) -> None:  # type: ignore[no-untyped-def]
    limb = FakeLimb()
    with pytest.raises(ValueError, match="exceeds the limit"):
        rio.stream_trajectory(limb, _motion(1.0), 0.3, timeout=5.0)  # type: ignore[arg-type]
    right = ArmTrajectory("right", tuple(rm.arm_joint_names("right")), time_parameterize([A, B], 0.3))
    with pytest.raises(ValueError, match="not the left arm's"):
        rio.stream_trajectory(limb, right, 0.3, timeout=5.0)  # type: ignore[arg-type]
    assert limb.sent == []


def test_after_a_stall_the_stream_resumes_where_it_was_never_faster_than_planned(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """The loop starves for 1 s of robot time (a loaded machine) while the robot's clock runs at
    one tick per tick: the trajectory time of consecutive set-points then never advances more
    than the clock did (a catch-up at twice the planned speed let the speed-limited joints lag
    unevenly and cut the checked path's corner into a tower)."""
    now = [100.0]
    calls = [0]

    def get_time() -> float:
        calls[0] += 1
        now[0] += 1.0 if calls[0] == 20 else rio.MAX_ADVANCE / 2  # one 1 s stall, else 10 ms per tick
        return now[0]

    monkeypatch.setattr(rio.rospy, "get_time", get_time)
    monkeypatch.setattr(rio.rospy, "is_shutdown", lambda: False)
    monkeypatch.setattr(rio.time, "sleep", lambda s: None)
    limb, m = FakeLimb(), _motion()
    rio.stream_trajectory(limb, m, 0.6, timeout=5.0)  # type: ignore[arg-type]
    pts = np.array([[p[n] for n in NAMES] for p, _ in limb.sent])
    times = [m.trajectory.at(k * rio.MAX_ADVANCE / 2).positions for k in range(1, 16)]
    assert np.allclose(pts[:15], times, atol=1e-9)  # before the stall: one clock tick of trajectory per tick
    steps = np.abs(np.diff(pts, axis=0)).max(axis=1)
    tick = rio.MAX_ADVANCE / 2  # the robot's clock per tick, outside the stall
    grid = np.arange(0, m.duration + tick, tick / 4)
    per_tick = np.abs(
        np.array([m.trajectory.at(t + tick).positions for t in grid]) - [m.trajectory.at(t).positions for t in grid]
    ).max()
    # the robot's clock runs 10 ms per tick: no set-point moves a joint further than the plan
    # does in 10 ms (the old catch-up moved it 20 ms of plan per tick for 50 ticks), except at
    # the one tick after the stall (at most MAX_ADVANCE of plan)
    assert sorted(steps)[-2] <= per_tick + 1e-6, sorted(steps)[-3:]
    assert len(pts) >= m.duration / rio.MAX_ADVANCE  # the stall delayed the motion, nothing skipped
    assert limb.arrived == [m.final()]


class SteppedSim:
    """A simulator under a lease: free-running (5 ticks per stream tick) until the stream paces
    it, then exactly one 10 ms tick past each ``acted`` time, as baxter_sim's LeaseBook allows."""

    def __init__(self) -> None:
        self.now = 100.0
        self.limit: float | None = None  # latest time the pacer lets the clock show
        self.caps: list[float] = []
        self.closed = False

    def get_time(self) -> float:
        if self.limit is None:
            self.now += 0.05
        elif self.now + 0.01 <= self.limit + 1e-9:
            self.now = round(self.now + 0.01, 6)
        return self.now

    # the lease side: SimLease.pace() -> Pacer
    def pace(self) -> SteppedSim:
        return self

    def __enter__(self) -> SteppedSim:
        return self

    def __exit__(self, *exc: object) -> None:
        self.closed = True
        self.limit = None

    def acted(self, at: float) -> None:
        self.caps.append(at)
        self.limit = at + 0.01

    def reach(self, until: float) -> None:  # the stream holds the clock from the call
        self.limit = until


def test_under_a_sim_lease_the_stream_paces_the_clock_and_runs_as_planned_in_sim_time(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """Under sim time the stream holds the simulator to itself: one tick of the robot's clock per
    set-point, so the motion takes its planned duration in sim time (without the pacer, the same
    free-running clock makes it MAX_ADVANCE of plan per 50 ms of clock: 2.5x slower)."""
    sim = SteppedSim()
    monkeypatch.setattr(rio, "current_lease", lambda: sim)
    monkeypatch.setattr(rio.rospy, "get_time", sim.get_time)
    monkeypatch.setattr(rio.rospy, "is_shutdown", lambda: False)
    monkeypatch.setattr(rio.time, "sleep", lambda s: None)
    limb, m = FakeLimb(), _motion()
    start = sim.now
    rio.stream_trajectory(limb, m, 0.6, timeout=5.0)  # type: ignore[arg-type]
    elapsed = sim.now - start
    assert elapsed == pytest.approx(m.duration, abs=0.1)  # sim time as planned (+ the first free tick)
    assert np.diff(sim.caps) == pytest.approx(0.01)  # one set-point per 10 ms tick of the clock
    assert sim.closed and limb.arrived == [m.final()]
    # the same clock with no pacer: the stream falls 2.5x behind in sim time, never faster
    free = SteppedSim()
    monkeypatch.setattr(rio, "current_lease", lambda: None)
    monkeypatch.setattr(rio.rospy, "get_time", free.get_time)
    start = free.now
    rio.stream_trajectory(FakeLimb(), m, 0.6, timeout=5.0)  # type: ignore[arg-type]
    assert free.now - start > 2.0 * m.duration
