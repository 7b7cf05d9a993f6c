"""The collision checker against real pybullet geometry: boxes, margin, held objects, the other arm."""

from __future__ import annotations

import math
from typing import Iterator

import numpy as np
import pytest
import trimesh
from motionkit import ik, scene_of, stack

from iropro_baxter.core import baxter as rm
from iropro_baxter.core.baxter import ARM_LIMITS, ARM_SUFFIXES, NEUTRAL
from iropro_baxter.core.planning_scene import Box, PlanningScene, grasp_transform
from iropro_baxter.core.trajectory import JointPath
from iropro_baxter.motion.collision import CollisionChecker
from iropro_baxter.motion.robot_geometry import BODY_PRISMS


@pytest.fixture(scope="module")
def checker() -> Iterator[CollisionChecker]:
    c = CollisionChecker()
    yield c
    c.close()


def _segment(c: CollisionChecker, a: list[float], b: list[float]) -> list[np.ndarray]:
    return [q for _, q in JointPath([a, b]).points(c.lever_arms("left"), 0.02)]


def test_a_box_on_the_straight_path_is_found_and_free_space_is_free(checker: CollisionChecker, solver) -> None:  # type: ignore[no-untyped-def]
    qa = ik(solver, "left", (0.60, 0.05, -0.05))
    qb = ik(solver, "left", (0.60, 0.30, -0.05))
    empty = PlanningScene()
    checker.sync(empty)
    pts = _segment(checker, qa, qb)
    assert len(pts) > 10 and all(checker.check("left", q) is None for q in pts)
    mid = pts[len(pts) // 2]
    (x, y, z), _ = checker.fk("left", mid)
    box = Box("cube9", "cube", (x, y, z), dims=(0.066, 0.066, 0.05), support=None)
    checker.sync(scene_of({"cube9": box}))
    hits = [checker.check("left", q) for q in pts]
    assert hits[0] is None and hits[-1] is None  # only the middle of the segment is blocked
    first = next(h for h in hits if h is not None)
    assert first.obstacle == "cube9" and not first.robot_obstacle and first.distance < 0.01
    assert first.link.startswith(("l_gripper", "left_gripper", "left_hand", "left_wrist"))
    # allowed contact is ignored, for that query only
    assert checker.check("left", mid, allow={"cube9"}) is None and checker.check("left", mid) is not None


def test_the_margin_counts_as_contact_and_results_do_not_depend_on_history(checker: CollisionChecker, solver) -> None:  # type: ignore[no-untyped-def]
    q = ik(solver, "left", (0.65, 0.10, -0.10))
    (x, y, z), _ = checker.fk("left", q)
    gaps = {}
    for gap in (0.005, 0.015):
        # the claw's fingers end 5 mm below the endpoint; a 4 cm high box `gap` below them
        top = z - 0.005 - gap
        checker.sync(scene_of({"b": Box("b", "base", (x, y, top - 0.02), dims=(0.11, 0.11, 0.04))}))
        gaps[gap] = checker.check("left", q)
        again = [checker.check("left", qq) for qq in (NEUTRAL, q, NEUTRAL, q)]
        assert again[0] is None and again[2] is None and again[1] == gaps[gap] == again[3]
    assert gaps[0.015] is None
    near = gaps[0.005]
    assert near is not None and near.obstacle == "b" and near.distance == pytest.approx(0.005, abs=0.002)


def test_a_held_object_moves_with_the_gripper(checker: CollisionChecker, solver) -> None:  # type: ignore[no-untyped-def]
    qa = ik(solver, "left", (0.65, 0.10, -0.10))
    qb = ik(solver, "left", (0.65, 0.25, -0.10))
    ee_a = checker.fk("left", qa)
    cube = Box("cube1", "cube", (ee_a[0][0], ee_a[0][1], ee_a[0][2] - 0.005), dims=(0.066, 0.066, 0.05))
    # an obstacle 3 cm below the empty fingers: free without the load, hit by the hanging CUBE
    low = Box("base1", "base", (ee_a[0][0], ee_a[0][1], ee_a[0][2] - 0.005 - 0.03 - 0.02), dims=(0.11, 0.11, 0.04))
    sc = scene_of({"cube1": cube, "base1": low}).attach(
        "cube1", "left", grasp_transform(ee_a, (cube.center, cube.orientation))
    )
    checker.sync(scene_of({"base1": low}))
    assert checker.check("left", qa) is None
    checker.sync(sc)
    hit = checker.check("left", qa)
    assert hit is not None and (hit.link, hit.obstacle) == ("cube1", "base1")
    assert checker.check("left", qb) is None  # carried away with the gripper: free again
    assert checker.lever_arms("left", sc.held_by("left"))[0] > checker.lever_arms("left")[0]


def test_the_other_arm_is_an_obstacle_where_it_is(checker: CollisionChecker, solver) -> None:  # type: ignore[no-untyped-def]
    q_right = ik(solver, "right", (0.62, -0.02, -0.05))
    q_left = ik(solver, "left", (0.62, 0.02, -0.05))
    checker.sync(PlanningScene())
    assert checker.check("left", q_left) is None  # the right arm is at neutral
    checker.sync(PlanningScene().with_joints("right", q_right))
    hit = checker.check("left", q_left)
    assert hit is not None and hit.robot_obstacle and hit.obstacle.startswith(("right", "r_"))


def test_over_table_poses_do_not_touch_the_robot_body(checker: CollisionChecker, solver) -> None:  # type: ignore[no-untyped-def]
    """The torso's convex hull held the upper elbow in 3 of 4 of these poses: prisms do not."""
    checker.sync(PlanningScene())
    rng = np.random.default_rng(3)
    body_hits, n = 0, 0
    for k in range(40):
        arm = ("left", "right")[k % 2]
        sign = 1 if arm == "left" else -1
        xyz = (rng.uniform(0.5, 0.8), sign * rng.uniform(-0.15, 0.35), rng.uniform(-0.19, 0.05))
        try:
            q = ik(solver, arm, xyz, yaw=rng.uniform(-1.5, 1.5))
        except AssertionError:
            continue
        n += 1
        hit = checker.check(arm, q)
        body_hits += hit is not None and hit.obstacle in ("torso", "pedestal")
    assert n >= 25 and body_hits == 0


def test_lever_arms_bound_every_point_displacement(checker: CollisionChecker) -> None:
    """Σ r_i |Δq_i| bounds how far any link frame of the arm moves (what the step relies on)."""
    lo = np.array([ARM_LIMITS[s][0] for s in ARM_SUFFIXES])
    hi = np.array([ARM_LIMITS[s][1] for s in ARM_SUFFIXES])
    rng = np.random.default_rng(7)
    p = checker._p
    links = [i for i, (side, _) in checker._host.items() if side == "left"]
    lever = checker.lever_arms("left")

    def frames(q: np.ndarray) -> np.ndarray:
        checker.fk("left", q)
        checker._set_arm_q("left", q)
        return np.array([p.getLinkState(checker.body, i, computeForwardKinematics=1)[4] for i in links])

    worst = 0.0
    for _ in range(200):
        q = rng.uniform(lo, hi)
        dq = rng.normal(0, 0.05, 7) * rng.integers(0, 2, 7)
        q2 = np.clip(q + dq, lo, hi)
        moved = float(np.linalg.norm(frames(q2) - frames(q), axis=1).max())
        bound = float(np.dot(lever, np.abs(q2 - q)))
        assert moved <= bound + 1e-9
        worst = max(worst, moved / bound if bound > 0 else 0.0)
    checker.sync(PlanningScene())
    assert worst > 0.3  # the bound is not vacuous


@pytest.mark.parametrize(
    "link,mesh",
    [("torso", "meshes/torso/base_link_collision.DAE"), ("pedestal", "meshes/base/pedestal_link_collision.DAE")],
)
def test_body_prisms_contain_the_whole_mesh(link: str, mesh: str) -> None:
    m = trimesh.load(rm.description_dir() / mesh, force="mesh")
    pts = np.vstack([m.vertices, trimesh.sample.sample_surface(m, 20000, seed=0)[0]])
    inside = np.zeros(len(pts), dtype=bool)
    for z0, z1, poly in BODY_PRISMS[link]:
        band = (pts[:, 2] >= z0) & (pts[:, 2] <= z1)
        ok = np.ones(len(pts), dtype=bool)
        for (x0, y0), (x1, y1) in zip(poly, poly[1:] + poly[:1]):  # counter-clockwise: inside is left of every edge
            ok &= (x1 - x0) * (pts[:, 1] - y0) - (y1 - y0) * (pts[:, 0] - x0) >= -1e-6
        inside |= band & ok
    assert inside.all(), pts[~inside][:5]
    hull = trimesh.convex.convex_hull(m).volume
    prisms = sum(
        (z1 - z0) * 0.5 * abs(sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(p, p[1:] + p[:1])))
        for z0, z1, p in BODY_PRISMS[link]
    )
    assert prisms < hull * (0.8 if link == "torso" else 1.0)


def test_a_tall_stack_blocks_the_low_straight_path(checker: CollisionChecker, solver) -> None:  # type: ignore[no-untyped-def]
    qa = ik(solver, "left", (0.656, -0.15, -0.12))
    qb = ik(solver, "left", (0.656, 0.25, -0.12))
    tower = stack([f"cube{k}" for k in range(4)], ["cube"] * 4, (0.656, 0.05))
    checker.sync(scene_of(tower))
    hits = [h for h in (checker.check("left", q) for q in _segment(checker, qa, qb)) if h]
    assert hits and {h.obstacle for h in hits} <= set(tower) and not math.isnan(hits[0].distance)


def test_the_pruned_collision_model_keeps_every_colliding_link_where_it_was(monkeypatch: pytest.MonkeyPatch) -> None:
    """Links that collide with nothing are dropped for speed; the rest move exactly as before."""
    import tempfile
    from pathlib import Path

    import pybullet
    from pybullet_utils.bullet_client import BulletClient

    from iropro_baxter.motion import robot_geometry

    pruned_text = robot_geometry.collision_urdf(rm.RobotConfig())
    monkeypatch.setattr(robot_geometry, "_prune_leaves", lambda root, keep: None)
    full_text = robot_geometry.collision_urdf(rm.RobotConfig())
    p = BulletClient(pybullet.DIRECT)
    try:
        bodies = []
        for text in (full_text, pruned_text):
            f = Path(tempfile.mkdtemp()) / "b.urdf"
            f.write_text(text)
            bodies.append(p.loadURDF(str(f), useFixedBase=True))

        def links(b: int) -> dict[str, int]:
            return {p.getJointInfo(b, i)[12].decode(): i for i in range(p.getNumJoints(b))}

        full, pruned = links(bodies[0]), links(bodies[1])
        assert len(pruned) < len(full) * 0.7 and {"left_gripper", "right_gripper"} <= set(pruned)
        colliding = {n for n, i in full.items() if p.getCollisionShapeData(bodies[0], i)}
        assert colliding and colliding <= set(pruned)
        rng = np.random.default_rng(5)
        for _ in range(5):
            q = rng.uniform(-1.0, 1.0, 7)
            for b, idx in zip(bodies, (full, pruned)):
                for side in rm.SIDES:
                    for n, v in zip(rm.arm_joint_names(side), q):
                        p.resetJointState(
                            b, next(i for i in range(p.getNumJoints(b)) if p.getJointInfo(b, i)[1].decode() == n), v
                        )
            for n in pruned:
                a = p.getLinkState(bodies[0], full[n], computeForwardKinematics=1)[4]
                b = p.getLinkState(bodies[1], pruned[n], computeForwardKinematics=1)[4]
                assert np.allclose(a, b, atol=1e-9), n
    finally:
        p.disconnect()
