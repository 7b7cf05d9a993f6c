"""IKSolver: FK round trips, unreachable poses and the SDK seed modes."""

from __future__ import annotations

import math
from typing import Iterator

import numpy as np
import pytest

from baxter_sim.ik import RESULT_INVALID, SEED_AUTO, SEED_CURRENT, SEED_NS_MAP, SEED_USER, IKSolver
from iropro_baxter.core.baxter import ARM_LIMITS, ARM_SUFFIXES, NEUTRAL, RobotConfig, arm_joint_names, write_urdf

LOWER = np.array([ARM_LIMITS[s][0] for s in ARM_SUFFIXES])
UPPER = np.array([ARM_LIMITS[s][1] for s in ARM_SUFFIXES])


@pytest.fixture(scope="module")
def solver(tmp_path_factory: pytest.TempPathFactory) -> Iterator[IKSolver]:
    urdf = write_urdf(tmp_path_factory.mktemp("ik") / "baxter.urdf", RobotConfig())
    s = IKSolver(urdf)
    yield s
    s.close()


def angles(side: str, q: np.ndarray | tuple[float, ...]) -> dict[str, float]:
    return dict(zip(arm_joint_names(side), [float(v) for v in q]))


def quat_angle(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    return 2.0 * math.acos(min(1.0, abs(float(np.dot(a, b)))))


def assert_reaches(solver: IKSolver, side: str, joints: dict[str, float], pos, quat) -> None:
    assert list(joints) == arm_joint_names(side)
    q = np.array(list(joints.values()))
    assert np.all(q >= LOWER - 1e-9) and np.all(q <= UPPER + 1e-9)
    p2, q2 = solver.fk(side, joints)
    assert np.linalg.norm(np.subtract(p2, pos)) <= 1e-3
    assert quat_angle(q2, quat) <= 0.01


def test_fk_neutral_matches_contract(solver: IKSolver) -> None:
    pos, quat = solver.fk("left", angles("left", NEUTRAL))
    assert np.allclose(pos, (0.646, 0.841, 0.063), atol=2e-3)  # electric gripper, contract §5.1
    assert quat_angle(quat, (-0.382, 0.923, 0.021, 0.051)) < 0.01
    rpos, _ = solver.fk("right", angles("right", NEUTRAL))
    assert rpos[1] == pytest.approx(-pos[1], abs=0.01)  # mirrored arm (suction endpoint is shorter)


@pytest.mark.parametrize("side", ["left", "right"])
def test_round_trip_random_reachable_poses(solver: IKSolver, side: str) -> None:
    rng = np.random.default_rng(42 if side == "left" else 7)
    valid = 0
    for _ in range(20):
        truth = rng.uniform(LOWER, UPPER)
        pos, quat = solver.fk(side, angles(side, truth))
        other = rng.uniform(LOWER, UPPER)  # seed far from the truth
        res = solver.solve(side, pos, quat, SEED_AUTO, user_seed=angles(side, other), current=angles(side, NEUTRAL))
        if res.valid:
            valid += 1
            assert res.result_type in (SEED_USER, SEED_CURRENT, SEED_NS_MAP)
            assert_reaches(solver, side, res.joints, pos, quat)
        else:
            assert res.result_type == RESULT_INVALID
    assert valid >= 19


def test_unreachable_pose_is_invalid(solver: IKSolver) -> None:
    res = solver.solve("left", (3.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), current=angles("left", NEUTRAL))
    assert not res.valid and res.result_type == RESULT_INVALID
    assert len(res.joints) == 7
    assert not solver.solve("left", (0.6, 0.8, 0.1), (0.0, 0.0, 0.0, 0.0)).valid  # no orientation
    assert not solver.solve("left", (math.nan, 0.8, 0.1), (0.0, 1.0, 0.0, 0.0)).valid


def test_seed_modes_report_the_seed_that_worked(solver: IKSolver) -> None:
    truth = np.array([0.3, -0.4, 0.2, 1.2, -0.3, 0.9, 0.4])
    pos, quat = solver.fk("left", angles("left", truth))
    near = angles("left", truth + 0.05)
    far = angles("left", (1.6, 1.0, 3.0, 0.0, 3.0, -1.5, 3.0))
    assert solver.solve("left", pos, quat, SEED_USER, user_seed=near).result_type == SEED_USER
    assert solver.solve("left", pos, quat, SEED_CURRENT, current=near).result_type == SEED_CURRENT
    res = solver.solve("left", pos, quat, SEED_NS_MAP, user_seed=near, current=near)
    assert res.valid and res.result_type == SEED_NS_MAP
    assert_reaches(solver, "left", res.joints, pos, quat)
    # AUTO: user seed first, then current.
    assert solver.solve("left", pos, quat, SEED_AUTO, user_seed=near, current=near).result_type == SEED_USER
    assert solver.solve("left", pos, quat, SEED_AUTO, current=near).result_type == SEED_CURRENT
    assert solver.solve("left", pos, quat, SEED_AUTO).result_type == SEED_NS_MAP
    # A single-seed mode without that seed cannot succeed.
    assert solver.solve("left", pos, quat, SEED_USER).result_type == RESULT_INVALID
    assert solver.solve("left", pos, quat, SEED_CURRENT).result_type == RESULT_INVALID
    # A bad user seed does not stop AUTO from falling back.
    res = solver.solve("left", pos, quat, SEED_AUTO, user_seed=far, current=near)
    assert res.valid and res.result_type in (SEED_USER, SEED_CURRENT)


def test_partial_user_seed_and_solver_does_not_need_the_live_sim(solver: IKSolver) -> None:
    truth = np.array([-0.3, -0.6, -0.2, 1.0, 0.3, 1.1, -0.4])
    pos, quat = solver.fk("right", angles("right", truth))
    res = solver.solve("right", pos, quat, SEED_USER, user_seed={"right_s0": -0.3, "right_e1": 1.0})
    assert res.valid
    assert_reaches(solver, "right", res.joints, pos, quat)
    with pytest.raises(ValueError):
        solver.fk("left", {"left_s0": 0.0})


def test_a_pose_beyond_the_workspace_edge_stops_after_the_seeds_agree(solver: IKSolver, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """The left claw at posA (0.656, -0.33) just above the table: every seed stalls 2-5 cm short,
    so the solver gives up after 5 agreeing seeds instead of trying all 17; a reachable pose near it
    is still solved (the early stop never fires before a seed succeeds)."""
    from iropro_baxter.core.geometry import gripper_down_tilted

    calls: list[float] = []
    refine = solver._refine

    def counted(*a):  # type: ignore[no-untyped-def]
        out = refine(*a)
        calls.append(out[2])
        return out

    monkeypatch.setattr(solver, "_refine", counted)
    down = gripper_down_tilted(0.0, 0.0)
    assert not solver.solve("left", (0.656, -0.33, -0.2), down).valid
    assert len(calls) == 5 and min(calls) > 0.02, calls
    calls.clear()
    monkeypatch.setattr(solver, "_agree", 0)
    assert not solver.solve("left", (0.656, -0.33, -0.2), down).valid
    assert len(calls) > 15  # every stock seed without the early stop
    monkeypatch.setattr(solver, "_agree", 5)
    assert solver.solve("left", (0.656, -0.10, -0.2), down).valid
