"""A planned teleoperation (the scripted user's and the GUI gizmo's moves, ``core/moves.py``)
plans its straight line in from the approach configuration before the arm moves, so where
exactly the arm arrives (within the 0.004 rad tolerance) cannot break a line that keeps the
body margin by a hair, and a blocked line fails before the transit starts.

The scene is table1 task 4 seed 6 as perceived: the side grasp (gripper tilted 1.3 rad) of the
CUBE on posM, whose line in passes the left forearm millimetres from the torso. Re-solved from
the arm's arrival, that line was refused in 5 of 20 noisy arrivals."""

from __future__ import annotations

from typing import Any

import pytest
from motionkit import SolverIO

from iropro_baxter.core import baxter as rm
from iropro_baxter.core.geometry import gripper_down_tilted
from iropro_baxter.core.moves import teleop_to
from iropro_baxter.core.planning_scene import Box, PlanningScene
from iropro_baxter.core.ports import ArmTrajectory
from iropro_baxter.motion.errors import LineBlocked
from iropro_baxter.motion.service import MotionService, TrackedIO

SIDE = gripper_down_tilted(0.0, 1.3)
TARGET = (0.655, 0.048, -0.188)  # the lower half of the CUBE on posM, under its centre
OBJECTS = {  # perceived (centre, quaternion xyzw, support)
    "obj1": ((0.6548, 0.0480, -0.1926), (0.0, 0.0, 0.7066, 0.7076), "posM"),
    "obj2": ((0.6559, 0.2467, -0.1936), (0.0, 0.0, -0.7022, 0.7120), "posC"),
    "obj3": ((0.6563, 0.2456, -0.1422), (0.0, 0.0, -0.7032, 0.7110), "obj2"),
}


def _setup(solver: Any, noise: float, seed: int) -> tuple[SolverIO, MotionService, TrackedIO]:
    io = SolverIO(solver, noise, seed)
    svc = MotionService(io, robot=rm.RobotConfig())  # type: ignore[arg-type]
    io.service = svc
    objs = {n: Box(n, "cube", c, q, (0.066, 0.066, 0.05), sup) for n, (c, q, sup) in OBJECTS.items()}
    base = PlanningScene(objects=objs, robot=rm.RobotConfig())
    svc.scene = lambda landmarks=None: base.with_joints("left", svc._vec("left", None)).with_joints(  # type: ignore[method-assign]
        "right", svc._vec("right", None)
    )
    return io, svc, TrackedIO(io, svc)  # type: ignore[arg-type]


@pytest.mark.parametrize("seed", range(8))
def test_the_side_grasp_line_survives_any_arrival_within_tolerance(solver, seed: int) -> None:  # type: ignore[no-untyped-def]
    io, svc, tio = _setup(solver, noise=0.004, seed=seed)
    teleop_to(tio, "left", TARGET, SIDE, linear_steps=4, motion=svc)
    here = io.endpoint_pose("left")[0]
    assert max(abs(a - b) for a, b in zip(here, TARGET)) < 0.02  # at the grasp (the noise of the last arrival aside)
    assert len(io.followed) == 2  # one transit to the approach point, one line in


def test_a_blocked_line_fails_before_the_transit_moves_the_arm(solver) -> None:  # type: ignore[no-untyped-def]
    io, svc, tio = _setup(solver, noise=0.0, seed=0)

    def refuse(*_a: Any, **_k: Any) -> ArmTrajectory:
        raise LineBlocked("the straight move is blocked by the robot's torso (test)")

    svc.line = refuse  # type: ignore[method-assign]
    with pytest.raises(LineBlocked, match="torso"):
        teleop_to(tio, "left", TARGET, SIDE, linear_steps=4, motion=svc)
    assert io.followed == []  # nothing moved


# A side release: the claw (tilted 1.3 rad) has set a 3-CUBE tower down on posM by its bottom
# CUBE (table1 task 4 seed 3 as perceived after the release; the arm's joints at the release).
TOWER = {
    "obj1": ((0.6557, 0.0501, -0.1932), (0.0002, 0.0001, 0.7089, 0.7053), "posM"),
    "obj2": ((0.6561, 0.0519, -0.1424), (0.0002, 0.0001, 0.6921, 0.7218), "obj1"),
    "obj3": ((0.6605, 0.0527, -0.0917), (0.0002, 0.0001, 0.6820, 0.7313), "obj2"),
}
RELEASE = (-1.1563, 0.232, -0.2734, 1.7231, 2.7765, 1.7552, 0.1183)


def test_a_side_release_under_a_pile_has_a_retreat_that_ends_free(solver) -> None:  # type: ignore[no-untyped-def]
    """Backing off along the tool meets the torso, and the 15 cm slide ends 9.5 mm above the top
    CUBE (inside its 1 cm margin): without the higher slide every way out left the fingers round
    the tower, and the move out of the camera's view could not start."""
    from iropro_baxter.core.moves import line_joints, retreat_paths

    io, svc, _ = _setup(solver, noise=0.0, seed=0)
    names = rm.arm_joint_names("left")
    io.q["left"] = dict(zip(names, RELEASE))
    objs = {n: Box(n, "cube", c, q, (0.066, 0.066, 0.05), sup) for n, (c, q, sup) in TOWER.items()}
    sc = PlanningScene(objects=objs, robot=rm.RobotConfig()).with_joints("left", RELEASE)
    sc = sc.with_joints("right", tuple(rm.NEUTRAL))
    mp = svc.planner()
    assert mp.check("left", RELEASE, sc) is not None  # the open claw is round the tower
    pose = svc.endpoint("left", io.q["left"])
    free_ends = []
    for path in retreat_paths(pose, 0.10, holding=False):
        here, seed = pose, io.q["left"]
        try:
            for end in path:
                configs = line_joints(io, "left", here, end, seed)  # type: ignore[arg-type]
                svc.line("left", configs, sc, allow=[*TOWER, "posM", "table"])
                here, seed = end, configs[-1]
        except Exception:  # noqa: BLE001 - this way out is blocked or unreachable
            continue
        if mp.check("left", tuple(seed[n] for n in names), sc) is None:
            free_ends.append(path)
    assert free_ends, "no retreat from the side release ends clear of the tower"
    assert all(end[0][2] > pose[0][2] + 0.15 for path in free_ends for end in path[-1:])  # up and out, above the pile
