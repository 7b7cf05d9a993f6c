"""The motion planner with real pybullet and real OMPL: direct moves, detours, failures in words."""

from __future__ import annotations

import time
from typing import Iterator

import numpy as np
import pytest
from motionkit import TABLE_TOP, ik, scene_of, stack

from iropro_baxter.core.errors import IroproRobotError
from iropro_baxter.core.planning_scene import Box, PlanningScene, grasp_transform
from iropro_baxter.core.trajectory import JointPath
from iropro_baxter.motion.errors import (
    GoalInCollision,
    LineBlocked,
    LineNotStraight,
    MotionError,
    PathBlocked,
    StartInCollision,
)
from iropro_baxter.motion.planner import MotionPlan, MotionPlanner, plan


@pytest.fixture(scope="module")
def planner() -> Iterator[MotionPlanner]:
    mp = MotionPlanner()
    yield mp
    mp.close()


def _tower() -> dict[str, Box]:
    return stack(["cube1", "cube2", "cube3", "cube4", "cube5"], ["cube"] * 5, (0.656, 0.05), "posM")


def _assert_free(mp: MotionPlanner, p: MotionPlan, scene: PlanningScene, allow: frozenset[str] = frozenset()) -> None:
    """Re-check the trajectory's own path, twice as densely as the planner does."""
    mp.checker.sync(scene)
    lever = mp.checker.lever_arms(p.arm, scene.held_by(p.arm))
    for _, q in p.trajectory.path.points(lever, mp.step / 2):
        c = mp.checker.check(p.arm, q, allow)
        assert c is None, f"planned path touches {c}"
    samples = p.sample(100.0)
    assert np.allclose(samples[0].positions, p.waypoints[0]) and np.allclose(samples[-1].positions, p.waypoints[-1])


def test_a_free_motion_is_the_straight_joint_segment(planner: MotionPlanner, solver) -> None:  # type: ignore[no-untyped-def]
    qa = ik(solver, "left", (0.60, 0.05, -0.05))
    qb = ik(solver, "left", (0.70, 0.30, -0.10))
    sc = scene_of({"cube1": Box("cube1", "cube", (0.5, -0.3, -0.195), dims=(0.066, 0.066, 0.05), support="posA")})
    p = planner.plan("left", qa, qb, sc, label="posC")
    assert p.method == "direct" and len(p.waypoints) == 2 and p.trajectory.duration > 0.5
    _assert_free(planner, p, sc)
    same = plan("left", qa, qb, sc)  # the module-level call uses this thread's planner
    assert same.method == "direct" and same.waypoints == p.waypoints


def test_the_planner_goes_around_a_tall_stack(planner: MotionPlanner, solver) -> None:  # type: ignore[no-untyped-def]
    qa = ik(solver, "left", (0.656, -0.15, -0.12))
    qb = ik(solver, "left", (0.656, 0.25, -0.12))
    sc = scene_of(_tower())
    assert planner.plan("left", qa, qb, PlanningScene()).method == "direct"  # without the tower
    p = planner.plan("left", qa, qb, sc, budget=2.0, label="posC")
    assert p.method in ("via", "rrt") and len(p.waypoints) >= 3
    _assert_free(planner, p, sc)
    # it really leaves the straight segment: some sample is far from it
    straight = JointPath([qa, qb])
    far = max(
        float(
            np.linalg.norm(
                np.array(s.positions)
                - straight.eval(min(float(np.dot(np.array(s.positions) - qa, straight.pieces[0].u)), straight.length))[
                    0
                ]
            )
        )
        for s in p.sample(20.0)
    )
    assert far > 0.1


def test_ompl_finds_the_way_when_no_via_point_is_tried(solver) -> None:  # type: ignore[no-untyped-def]
    mp = MotionPlanner(vias=False)
    try:
        qa = ik(solver, "left", (0.656, -0.15, -0.12))
        qb = ik(solver, "left", (0.656, 0.25, -0.12))
        sc = scene_of(_tower())
        p = mp.plan("left", qa, qb, sc, budget=2.0, label="posC")
        assert p.method == "rrt" and len(p.waypoints) >= 3
        _assert_free(mp, p, sc)
    finally:
        mp.close()


def test_a_blocked_path_names_the_obstacle_and_its_support(planner: MotionPlanner, solver) -> None:  # type: ignore[no-untyped-def]
    qa = ik(solver, "left", (0.656, -0.15, -0.12))
    qb = ik(solver, "left", (0.656, 0.25, -0.12))
    with pytest.raises(PathBlocked) as err:
        planner.plan("left", qa, qb, scene_of(_tower()), budget=0.0, label="posC")
    msg = str(err.value)
    assert msg.startswith("the path to posC is blocked by cube") and " on posM" in msg
    assert err.value.obstacle.startswith("cube") and err.value.arm == "left"
    # a wall across the table (an unknown object, 1.1 m high) the arm does not get past in its
    # budget: blocked, in words, once the budget is spent
    wall = Box("obj7", "unknown", (0.875, 0.05, 0.34), dims=(0.85, 0.03, 1.12))
    t0 = time.perf_counter()
    with pytest.raises(PathBlocked, match=r"the path to posC is blocked by obj7 at \(0\.88, 0\.05\)"):
        planner.plan("left", qa, qb, scene_of({"obj7": wall}), budget=0.3, label="posC")
    assert 0.3 <= time.perf_counter() - t0 < 1.0


def test_a_goal_inside_an_obstacle_fails_fast_unless_allowed(planner: MotionPlanner, solver) -> None:  # type: ignore[no-untyped-def]
    """The claw's grasp pose around a CUBE touches it: fine only when that CUBE is allowed."""
    top = TABLE_TOP + 0.05
    tower = stack(["cube1"], ["cube"], (0.66, 0.15), "posC")
    sc = scene_of(tower)
    start = ik(solver, "left", (0.66, 0.15, top + 0.12))
    grasp = ik(solver, "left", (0.66, 0.15, top - 0.02), seed=start)
    t0 = time.perf_counter()
    with pytest.raises(GoalInCollision, match="cube1 on posC") as err:
        planner.plan("left", start, grasp, sc, label="the grasp of cube1")
    assert time.perf_counter() - t0 < 0.05 and err.value.link
    p = planner.plan("left", start, grasp, sc, allow={"cube1"}, label="the grasp of cube1")
    assert p.method == "direct"


def test_the_start_must_be_free_too(planner: MotionPlanner, solver) -> None:  # type: ignore[no-untyped-def]
    q = ik(solver, "left", (0.66, 0.15, TABLE_TOP + 0.005))  # fingertips into the table
    with pytest.raises(StartInCollision, match="already touches the table"):
        planner.plan("left", q, ik(solver, "left", (0.66, 0.15, 0.0)), PlanningScene())


def test_a_cartesian_line_is_checked_densely_and_stays_straight(planner: MotionPlanner, solver) -> None:  # type: ignore[no-untyped-def]
    top = TABLE_TOP + 0.05
    sc = scene_of(stack(["cube1"], ["cube"], (0.66, 0.15), "posC"))
    zs = np.linspace(top + 0.10, top - 0.02, 13)
    wps: list[list[float]] = []
    for z in zs:
        wps.append(ik(solver, "left", (0.66, 0.15, float(z)), seed=wps[-1] if wps else None))
    with pytest.raises(LineBlocked, match="the straight move to the grasp of cube1 is blocked by cube1 on posC"):
        planner.plan_line("left", wps, sc, label="the grasp of cube1")
    p = planner.plan_line("left", wps, sc, allow={"cube1"}, label="the grasp of cube1")
    assert p.method == "line"
    ends = [planner.fk("left", s.positions)[0] for s in p.sample(50.0)]
    assert max(abs(e[0] - 0.66) for e in ends) < 0.003 and max(abs(e[1] - 0.15) for e in ends) < 0.003
    assert p.stats["line_error"] < 0.003


def test_a_line_whose_joint_path_bends_away_is_refused(planner: MotionPlanner, solver) -> None:  # type: ignore[no-untyped-def]
    """30 cm sideways with only its two ends solved: the joint segment between them bows."""
    a = ik(solver, "left", (0.55, 0.0, -0.05))
    b = ik(solver, "left", (0.80, 0.30, -0.15), seed=a)
    with pytest.raises(LineNotStraight, match="would leave its line by .* cm"):
        planner.plan_line("left", [a, b], PlanningScene(), label="posC")


def test_a_carried_object_is_checked_with_the_arm(planner: MotionPlanner, solver) -> None:  # type: ignore[no-untyped-def]
    """Empty, the claw passes 5 cm over a BASE; carrying a CUBE that hangs 5.5 cm below the
    endpoint, the same line hits it, and a transit finds a way that is free for the load too."""
    z = TABLE_TOP + 0.04 + 0.055
    wps: list[list[float]] = []
    for y in np.linspace(0.0, 0.30, 16):
        wps.append(ik(solver, "left", (0.66, float(y), z), seed=wps[-1] if wps else None))
    obstacles = stack(["base1"], ["base"], (0.66, 0.15), None)
    ee = planner.fk("left", wps[0])
    held = Box("cube9", "cube", (ee[0][0], ee[0][1], ee[0][2] - 0.03), dims=(0.066, 0.066, 0.05))
    loaded = scene_of({**obstacles, "cube9": held}).attach(
        "cube9", "left", grasp_transform(ee, (held.center, held.orientation))
    )
    assert planner.plan_line("left", wps, scene_of(obstacles)).method == "line"
    with pytest.raises(LineBlocked, match="blocked by base1 at .*the held cube9 would touch it"):
        planner.plan_line("left", wps, loaded)
    p = planner.plan("left", wps[0], wps[-1], loaded, budget=2.0)
    _assert_free(planner, p, loaded)


def test_bad_input_is_a_clear_error(planner: MotionPlanner) -> None:
    with pytest.raises(ValueError, match="q_goal: joint e1"):
        planner.plan("left", [0.0] * 7, [0, 0, 0, 9.0, 0, 0, 0], PlanningScene())
    with pytest.raises(ValueError, match="allow: 'cube7' is not in the planning scene"):
        planner.plan("left", [0.0] * 7, [0.1] * 7, PlanningScene(), allow={"cube7"})
    assert issubclass(PathBlocked, MotionError) and issubclass(MotionError, RuntimeError)
    assert issubclass(MotionError, IroproRobotError)
