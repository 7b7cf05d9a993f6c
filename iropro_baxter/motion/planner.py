"""Collision-free joint motion for one arm: a straight joint segment when it is free, else OMPL.

The executor's three calls (issue 15):

* :meth:`MotionPlanner.plan` — a transit from the current joints to a goal configuration;
* :meth:`MotionPlanner.plan_line` — a straight Cartesian segment given as its IK waypoints
  (approach, retreat, a demonstrated line), checked densely and kept straight;
* both return a :class:`MotionPlan` whose ``trajectory`` (:mod:`iropro_baxter.core.trajectory`)
  is streamed to the arm, e.g. ``plan.sample(100.0)`` at 100 Hz.

Every failure raises a :mod:`~iropro_baxter.motion.errors` class before anything moves, with
the obstacle in words ("the path to posB is blocked by cube2 on posM").

How: the start and the goal are checked first (fail fast). Most motions are free on the straight
joint segment, which costs one dense check. If it is blocked, a few via points over the obstacle
(the midpoint with the shoulder raised) are tried, two segments each; otherwise OMPL's
RRTConnect searches the 7-D joint space within Baxter's limits, followed by path simplification. The search runs in joint angles
scaled by each joint's lever arm (metres per radian, :meth:`CollisionChecker.lever_arms`), so
the L1 distance between two states bounds how far any point of the arm (or what it carries)
moves. Every segment (OMPL's edges, the straight segment, the blends) is checked every ``step``
= 2 cm of that bound: between two checks no point moves more than 2 cm, so a point touching an
obstacle anywhere between them is within 1 cm, the margin, at one of the two checks. A motion
that passes is therefore free of contact with the table, the objects and the body, not only at
its samples (the other arm and the head are checked without margin: sampled every 2 cm).
Corners of the result are blended (no stop per waypoint) and the blends are checked too; a
blocked blend becomes a sharp corner, where the arm stops.

Allowed contacts (``allow``) hold for the whole query: pass the grasped object or the support
only for the grasp's or the place's own approach, configuration and retreat, never for a transit.
"""

from __future__ import annotations

import functools
import threading
import time
from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np

from ..core import baxter as rm
from ..core.planning_scene import PlanningScene, check_joints
from ..core.trajectory import (
    DEFAULT_DEVIATION,
    DEFAULT_SPEED_RATIO,
    JointPath,
    Trajectory,
    TrajectoryPoint,
    time_parameterize,
)
from . import _ompl
from .collision import DEFAULT_MARGIN, Collision, CollisionChecker
from .errors import GoalInCollision, LineBlocked, LineNotStraight, MotionError, PathBlocked, StartInCollision

DEFAULT_STEP: float = 0.02  # m: the most any point of the arm moves between two checks
DEFAULT_BUDGET: float = 1.0  # s of planning per motion
DEFAULT_LINE_TOLERANCE: float = 0.005  # m a Cartesian line's endpoint may leave the line
LINE_DEVIATION: float = 0.005  # rad: corner blends of a line's joint path stay this close
#: Joint offsets (s0..w2) added to the start-goal midpoint to try as a via point before OMPL:
#: shoulder up (s1 < 0), then with the elbow opened and the wrist pitched to keep the gripper low.
VIA_LIFTS: tuple[tuple[float, ...], ...] = (
    (0.0, -0.3, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, -0.6, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, -0.5, 0.0, -0.4, 0.0, 0.4, 0.0),
    (0.0, -0.8, 0.0, 0.0, 0.0, 0.4, 0.0),
)
_LO = np.array([rm.ARM_LIMITS[j][0] for j in rm.ARM_SUFFIXES])
_HI = np.array([rm.ARM_LIMITS[j][1] for j in rm.ARM_SUFFIXES])


@dataclass(frozen=True)
class MotionPlan:
    """A checked motion: the joint waypoints, the trajectory to stream, how it was found."""

    arm: str
    waypoints: tuple[tuple[float, ...], ...]
    trajectory: Trajectory
    method: str  # "direct" (straight joint segment), "via" (two segments), "rrt" (OMPL), "line" (Cartesian)
    planning_time: float
    checks: int
    stats: dict[str, float] = field(default_factory=dict)

    def sample(self, rate: float = 100.0) -> list[TrajectoryPoint]:
        """(t, positions, velocities) every 1/rate s, from rest to rest."""
        return self.trajectory.sample(rate)


def _off_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance of point ``p`` from the segment a-b."""
    d = b - a
    t = 0.0 if not d.any() else float(np.clip(np.dot(p - a, d) / np.dot(d, d), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * d)))


@functools.lru_cache(maxsize=512)
def _order(n: int) -> tuple[int, ...]:
    """0..n-1 in bisection order (middle first): a blocked segment is found after few checks."""
    out, seen = [], set()
    span = 1
    while span < 2 * n:
        for k in range(span):
            i = int((2 * k + 1) * n / (2 * span))
            if i < n and i not in seen:
                seen.add(i)
                out.append(i)
        span *= 2
    out += [i for i in range(n) if i not in seen]
    return tuple(out)


class MotionPlanner:
    """Plans and checks motions of either arm of one robot (single-threaded: one pybullet client)."""

    def __init__(
        self,
        robot: rm.RobotConfig | None = None,
        margin: float = DEFAULT_MARGIN,
        step: float = DEFAULT_STEP,
        deviation: float = DEFAULT_DEVIATION,
        vias: bool = True,
    ) -> None:
        """``vias``: try the raised-shoulder via points before OMPL (False: OMPL only)."""
        if not 0.001 <= step <= 0.04:
            raise ValueError(f"step: {step} m must be in [0.001, 0.04] (a 4 cm obstacle must not fit between checks)")
        self.checker = CollisionChecker(robot, margin)
        self.step = float(step)
        self.deviation = float(deviation)
        self.vias = bool(vias)

    def close(self) -> None:
        self.checker.close()

    # ----------------------------------------------------------------- primitives
    def check(self, arm: str, q: Sequence[float], scene: PlanningScene, allow: Iterable[str] = ()) -> Collision | None:
        """The nearest too-close pair at ``q`` (None: free)."""
        self.checker.sync(scene)
        return self.checker.check(arm, check_joints(q, "q"), scene.resolve_allow(allow))

    def fk(self, arm: str, q: Sequence[float]) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
        """Endpoint pose (``<arm>_gripper`` in base) at ``q``: for attach/detach poses."""
        return self.checker.fk(arm, check_joints(q, "q"))  # type: ignore[return-value]

    def words(self, c: Collision, scene: PlanningScene) -> str:
        """What ``c`` touches, in words: 'cube2 on posM', 'the table', 'the right arm'."""
        if not c.robot_obstacle:
            return scene.describe(c.obstacle)
        side = c.obstacle.split("_")[0]
        if side in rm.SIDES or c.obstacle.startswith(("l_gripper", "r_gripper")):
            return f"the {'left' if c.obstacle.startswith(('left', 'l_')) else 'right'} arm"
        if "head" in c.obstacle:
            return "the robot's head"
        return f"the robot's {c.obstacle}"

    def _segment_blocked(self, arm: str, pts: Sequence[np.ndarray], allow: frozenset[str]) -> Collision | None:
        for i in _order(len(pts)):
            c = self.checker.check(arm, pts[i], allow, nearest=False)
            if c is not None:
                return c
        return None

    # ----------------------------------------------------------------- transit
    def plan(
        self,
        arm: str,
        q_start: Sequence[float],
        q_goal: Sequence[float],
        scene: PlanningScene,
        allow: Iterable[str] = (),
        budget: float = DEFAULT_BUDGET,
        label: str = "the goal",
        speed_ratio: float = DEFAULT_SPEED_RATIO,
    ) -> MotionPlan:
        """A collision-free motion of ``arm`` from ``q_start`` to ``q_goal`` in ``scene``.

        Args:
            allow: scene names contact with which this motion may make (the object being
                grasped, the support being placed on; a position stands for the table there).
            budget: seconds for the whole query; past it the motion is :class:`PathBlocked`.
            label: the goal in words for messages ("posB", "above cube1").
        Raises:
            StartInCollision, GoalInCollision, PathBlocked (all :class:`MotionError`).
        """
        t0 = time.perf_counter()
        qs, qg = np.array(check_joints(q_start, "q_start")), np.array(check_joints(q_goal, "q_goal"))
        self.checker.sync(scene)
        allowed = scene.resolve_allow(allow)
        lever = self.checker.lever_arms(arm, scene.held_by(arm))
        n0 = self.checker.checks
        c = self.checker.check(arm, qs, allowed)
        if c is not None:
            raise StartInCollision(
                f"the {arm} arm cannot start moving to {label}: {self._link(c, scene)} already "
                f"touches {self.words(c, scene)}",
                arm=arm,
                obstacle=c.obstacle,
                link=c.link,
            )
        c = self.checker.check(arm, qg, allowed)
        if c is not None:
            raise GoalInCollision(
                f"{label} is blocked for the {arm} arm: there {self._link(c, scene)} would touch "
                f"{self.words(c, scene)}",
                arm=arm,
                obstacle=c.obstacle,
                link=c.link,
            )
        straight = JointPath([qs, qg])
        blocker = self._segment_blocked(arm, [q for _, q in straight.points(lever, self.step)], allowed)
        if blocker is None:
            return self._finish(arm, [qs, qg], "direct", t0, n0, speed_ratio, allowed, lever, scene, label)
        if self.vias and budget > time.perf_counter() - t0:
            via = self._via(arm, qs, qg, lever, allowed)
            if via is not None:
                return self._finish(arm, [qs, via, qg], "via", t0, n0, speed_ratio, allowed, lever, scene, label)
        remaining = budget - (time.perf_counter() - t0)
        path = None
        if remaining > 0:
            path = _ompl.rrt_connect(
                lambda q: self.checker.check(arm, q, allowed, nearest=False) is None,
                lambda a, b: self._segment_blocked(arm, self._dense(lever, a, b), allowed) is None,
                qs,
                qg,
                lever,
                remaining,
            )
        if path is None:
            raise PathBlocked(
                f"the path to {label} is blocked by {self.words(blocker, scene)} "
                f"(no way around it found in {budget:.1f} s)",
                arm=arm,
                obstacle=blocker.obstacle,
                link=blocker.link,
            )
        return self._finish(arm, path, "rrt", t0, n0, speed_ratio, allowed, lever, scene, label)

    def _via(
        self, arm: str, qs: np.ndarray, qg: np.ndarray, lever: np.ndarray, allowed: frozenset[str]
    ) -> np.ndarray | None:
        """A free two-segment path over the obstacle: the joint midpoint with the shoulder raised
        (what a person does over a tall pile). It solves most blocked motions in a fifth of the
        checks an RRT search and its simplification take (benchmarks/bench_motion.py)."""
        mid = (qs + qg) / 2.0
        for lift in VIA_LIFTS:
            v = np.clip(mid + np.asarray(lift), _LO, _HI)
            if self.checker.check(arm, v, allowed, nearest=False) is not None:
                continue
            if self._segment_blocked(arm, self._dense(lever, qs, v), allowed) is None and (
                self._segment_blocked(arm, self._dense(lever, v, qg), allowed) is None
            ):
                return v
        return None

    def _dense(self, lever: np.ndarray, a: np.ndarray, b: np.ndarray) -> list[np.ndarray]:
        return [q for _, q in JointPath([a, b]).points(lever, self.step)[1:]]

    def _link(self, c: Collision, scene: PlanningScene) -> str:
        return f"the held {c.link}" if c.link in scene.attached else f"its {c.link}"

    # ----------------------------------------------------------------- Cartesian lines
    def plan_line(
        self,
        arm: str,
        waypoints: Sequence[Sequence[float]],
        scene: PlanningScene,
        allow: Iterable[str] = (),
        label: str = "the line's end",
        speed_ratio: float = DEFAULT_SPEED_RATIO,
        tolerance: float = DEFAULT_LINE_TOLERANCE,
    ) -> MotionPlan:
        """Check a straight Cartesian segment given as IK waypoints (the first is where the arm
        is) densely along its joint path; raise :class:`LineBlocked` naming the obstacle.

        The joint path between IK waypoints is only nearly straight for the endpoint, so the
        trajectory's own path is also measured against the line from the first to the last
        waypoint's endpoint: farther than ``tolerance`` (m) anywhere raises :class:`LineNotStraight`
        (waypoints too sparse, or an IK answer on another arm configuration). The largest
        deviation is ``stats["line_error"]``."""
        t0 = time.perf_counter()
        if len(waypoints) < 2:
            raise ValueError(f"waypoints: a line needs at least 2 configurations, got {len(waypoints)}")
        qs = [np.array(check_joints(q, f"waypoints[{i}]")) for i, q in enumerate(waypoints)]
        self.checker.sync(scene)
        allowed = scene.resolve_allow(allow)
        lever = self.checker.lever_arms(arm, scene.held_by(arm))
        n0 = self.checker.checks
        pts = [qs[0]] + [q for a, b in zip(qs, qs[1:]) for q in self._dense(lever, a, b)]
        c = self._segment_blocked(arm, pts, allowed)
        if c is not None:
            raise LineBlocked(
                f"the straight move to {label} is blocked by {self.words(c, scene)} "
                f"({self._link(c, scene)} would touch it)",
                arm=arm,
                obstacle=c.obstacle,
                link=c.link,
            )
        plan = self._finish(arm, qs, "line", t0, n0, speed_ratio, allowed, lever, scene, label)
        a, b = (np.array(self.checker.fk(arm, q)[0]) for q in (qs[0], qs[-1]))
        err = max(
            _off_segment(np.array(self.checker.fk(arm, q)[0]), a, b)
            for _, q in plan.trajectory.path.points(lever, self.step)
        )
        if err > tolerance:
            raise LineNotStraight(
                f"the straight move to {label} would leave its line by {err * 100:.1f} cm "
                f"(more than {tolerance * 100:.1f} cm): give IK waypoints closer together, on one arm configuration",
                arm=arm,
            )
        plan.stats["line_error"] = err
        return plan

    # ----------------------------------------------------------------- trajectory
    def _finish(
        self,
        arm: str,
        path: Sequence[np.ndarray],
        method: str,
        t0: float,
        n0: int,
        speed_ratio: float,
        allowed: frozenset[str],
        lever: np.ndarray,
        scene: PlanningScene,
        label: str,
    ) -> MotionPlan:
        """Blend the corners, check the blends (a blocked one becomes a sharp corner), time it."""
        dev = [LINE_DEVIATION if method == "line" else self.deviation] * max(0, len(path) - 2)
        for _ in range(len(dev) + 1):
            jp = JointPath(path, dev)
            blocked = {
                k
                for k, q in jp.points(lever, self.step, arcs_only=True)
                if self.checker.check(arm, q, allowed, nearest=False) is not None
            }
            if not blocked:
                break
            for k in blocked:
                dev[k] = 0.0
        else:  # pragma: no cover - sharp corners lie on checked segments
            raise MotionError(f"the motion to {label} could not be smoothed", arm=arm)
        traj = time_parameterize(jp, speed_ratio)
        wps = tuple(tuple(float(x) for x in q) for q in path)
        return MotionPlan(
            arm,
            wps,
            traj,
            method,
            time.perf_counter() - t0,
            self.checker.checks - n0,
            {"duration": traj.duration, "joint_length": float(jp.length)},
        )


_local = threading.local()


def planner_for(robot: rm.RobotConfig) -> MotionPlanner:
    """This thread's planner for ``robot`` (pybullet clients are single-threaded; one per thread)."""
    cache: dict[rm.RobotConfig, MotionPlanner] = getattr(_local, "planners", None) or {}
    _local.planners = cache
    if robot not in cache:
        cache[robot] = MotionPlanner(robot)
    return cache[robot]


def plan(
    arm: str,
    q_start: Sequence[float],
    q_goal: Sequence[float],
    scene: PlanningScene,
    allow: Iterable[str] = (),
    budget: float = DEFAULT_BUDGET,
    label: str = "the goal",
    speed_ratio: float = DEFAULT_SPEED_RATIO,
) -> MotionPlan:
    """:meth:`MotionPlanner.plan` with this thread's planner for ``scene.robot``."""
    return planner_for(scene.robot).plan(arm, q_start, q_goal, scene, allow, budget, label, speed_ratio)
