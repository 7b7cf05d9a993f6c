"""A side grasp of a pile's bottom CUBE carries the pile (Table I task 4): the claw pinches the
CUBE above too, and CUBEs resting on held ones are held by static friction, not left to creep."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
from simkit import arm_q, make_world

from baxter_sim.ik import IKSolver
from iropro_baxter.core import baxter as rm
from iropro_baxter.core.geometry import gripper_down_tilted, tool_axis

SIDE = "left"


@pytest.fixture(scope="module")
def solver() -> IKSolver:
    d = Path(tempfile.mkdtemp())
    return IKSolver(rm.write_urdf(d / "b.urdf", rm.RobotConfig()))


def _pose_mover(w, solver: IKSolver, q):  # type: ignore[no-untyped-def]
    cur = {n: v for n, v in zip(rm.arm_joint_names(SIDE), arm_q(w, SIDE))}

    def go(p: tuple[float, float, float], threshold: float = 0.002) -> None:
        nonlocal cur
        r = solver.solve(SIDE, p, q, user_seed=cur, current=cur)
        assert r.valid, p
        cur = r.joints
        w.arm(SIDE).set_positions(cur)
        goal = np.array([cur[n] for n in rm.arm_joint_names(SIDE)])
        for _ in range(800):
            w.step()
            if np.max(np.abs(arm_q(w, SIDE) - goal)) < threshold:
                break

    return go


@pytest.mark.parametrize("y", [0.25, 0.05])
def test_side_grasp_lifts_a_three_cube_pile(solver: IKSolver, y: float) -> None:
    w = make_world(
        {
            "objects": [
                {"name": "c1", "type": "CUBE", "xy": [0.656, y]},
                {"name": "c2", "type": "CUBE", "on": "c1"},
                {"name": "c3", "type": "CUBE", "on": "c2"},
            ]
        }
    )
    try:
        pos = lambda n: np.array(w.pb.getBasePositionAndOrientation(w.bodies[n])[0])  # noqa: E731
        w.set_enabled(True)
        w.set_fingers(SIDE, 100.0, 50.0)
        for _ in range(100):
            w.step()
        q = gripper_down_tilted(0.0, 1.3)
        axis = np.asarray(tool_axis(q))
        c1 = pos("c1")
        grasp = c1 + np.array([0.0, 0.0, 0.003])  # fingertips round the lower half, under the centre
        go = _pose_mover(w, solver, q)
        start = grasp - 0.10 * axis
        go(tuple(start + [0, 0, 0.15]))
        for k in range(1, 9):
            go(tuple(start + (grasp - start) * k / 8))
        w.set_fingers(SIDE, 0.0, 50.0)
        for _ in range(150):
            w.step()
        assert w.grasped(SIDE) == "c1"
        before = {n: pos(n) - pos("c1") for n in ("c2", "c3")}
        for _ in range(300):  # held still for 3 s: nothing creeps
            w.step()
        for k in range(1, 11):
            go(tuple(grasp + [0, 0, 0.01 * k]), threshold=0.01)
        assert pos("c1")[2] > c1[2] + 0.09
        for n in ("c2", "c3"):
            moved = np.linalg.norm(pos(n) - pos("c1") - before[n])
            assert moved < 0.005, f"{n} moved {moved * 1000:.1f} mm on the pile during the lift"
        # put it down and let go: nothing stays tied to anything
        for k in range(9, -1, -1):
            go(tuple(grasp + [0, -0.0, 0.01 * k + 0.002]), threshold=0.01)
        w.set_fingers(SIDE, 100.0, 50.0)
        for _ in range(150):
            w.step()
        assert w.grasped(SIDE) is None
        assert w.pb.getNumConstraints() == 0
    finally:
        w.pb.disconnect()
