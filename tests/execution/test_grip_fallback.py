"""Equivalent grips as fallbacks: when the cheapest grip's motions are blocked, the executor plans
the program again with the next cheapest grip the gripped object's symmetry allows.

Why: the executor picks among a symmetric object's grips (a box's or ROOF's two, a CUBE's four)
only by the least joint motion, and a blocked line of that one failed the step although the
other grip, which holds the object the same way, may be free. Two parts: the real motion layer
in-process (pybullet checker, the simulator's IK) on a BASE gripped 1 cm off its centre, so a
half turn moves the claw 2 cm; and the kinematic wrist fake of ``test_wrist_turns`` with a
motion port that refuses chosen lines, for the order of a CUBE's four grips and a side grasp's
single one.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Iterable, Iterator, Mapping, Optional, Sequence

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "motion"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from motionkit import ik_solver  # noqa: E402
from test_planned_motion import POSITIONS, _rig  # noqa: E402
from test_wrist_turns import WristArm, _cube, _yaw_of  # noqa: E402

from iropro_baxter.core.actions.program import GripperStep, JointKeyframe, PoseKeyframe, Program  # noqa: E402
from iropro_baxter.core.errors import IroproRobotError  # noqa: E402
from iropro_baxter.core.geometry import gripper_down_tilted, top_down  # noqa: E402
from iropro_baxter.core.moves import UncheckedMotion  # noqa: E402
from iropro_baxter.core.ports import ArmTrajectory  # noqa: E402
from iropro_baxter.core.tabletop import OBJECT_TYPES, TABLE  # noqa: E402
from iropro_baxter.core.world import Perceived  # noqa: E402
from iropro_baxter.execution.program_executor import ExecutionError, ProgramExecutor  # noqa: E402
from iropro_testbed.ground_truth_world import perceived_from_truth  # noqa: E402

BX, BY = POSITIONS["posM"]
#: the claw across the BASE's 4 cm side, 1 cm off its centre across it (its fingers open 7.8 cm)
OFF_CENTRE = Program(
    "left",
    (GripperStep(False), PoseKeyframe("obj", ((0.01, 0.0, -0.02), top_down(-math.pi / 2))), GripperStep(True)),
)


def _world(objects: Mapping[str, tuple[str, tuple[float, float], int]]) -> Perceived:
    """Objects (name -> (type, xy, level)): level 0 on the table, level n on n CUBEs."""
    truth: dict = {"objects": {}}
    for name, (typ, (x, y), level) in objects.items():
        d = OBJECT_TYPES[typ].dims
        z = TABLE.top_z + 0.0505 * level + d[2] / 2
        truth["objects"][name] = {"type": typ, "position": [x, y, z], "orientation": [0, 0, 0, 1], "dims": list(d)}
    return perceived_from_truth(truth, POSITIONS)


def _wall(name: str, side: float) -> dict[str, tuple[str, tuple[float, float], int]]:
    """Two CUBEs beside the BASE on posM, 4.5 cm from it (``side`` < 0: towards the robot): the
    outer finger of a grip 1 cm off-centre towards them ends 2.6 mm from them, of the other 2.3 cm."""
    x = BX + math.copysign(0.02 + 0.045 + 0.033, side)
    return {f"{name}1": ("CUBE", (x, BY), 0), f"{name}2": ("CUBE", (x, BY), 1)}


@pytest.fixture(scope="module")
def solver() -> Iterator:  # type: ignore[type-arg]
    s = ik_solver()
    yield s
    s.close()


def _closed_at(solver, objects):  # type: ignore[no-untyped-def]
    """(where the claw closed, the preferred grip, the arm) running OFF_CENTRE on base1 among ``objects``."""
    world = _world({"base1": ("BASE", (BX, BY), 0), **objects})
    arm, service, io = _rig(solver, world)
    ex = ProgramExecutor(io, motion=service)
    frames = ex.resolve(OFF_CENTRE, world.landmarks, {"obj": "base1"})
    preferred = ex.plan(OFF_CENTRE, frames, service.scene(world.landmarks))[1]
    closed: list[tuple[float, ...]] = []
    gripper = arm.gripper

    def spy(a: str, close: bool) -> bool:
        if close:
            closed.append(io.endpoint_pose(a)[0])
        return gripper(a, close)

    arm.gripper = spy  # type: ignore[method-assign]
    ex.run(OFF_CENTRE, world.landmarks, {"obj": "base1"})
    return closed, preferred, arm


@pytest.fixture(scope="module")
def free(solver):  # type: ignore[no-untyped-def]
    """OFF_CENTRE with nothing near: (where it closed, the preferred grip, the arm)."""
    return _closed_at(solver, {})


def test_a_blocked_grip_falls_back_to_the_other_half_turn(solver, free) -> None:  # type: ignore[no-untyped-def]
    # free: the cheaper of the two grips, 1 cm off the centre on one side (towards the robot from neutral)
    closed, preferred, _ = free
    side = math.copysign(1.0, preferred.pose[0][0] - BX)
    assert preferred.spare == 1 and abs(abs(preferred.pose[0][0] - BX) - 0.01) < 1e-6
    assert len(closed) == 1 and closed[0][0] - BX == pytest.approx(0.01 * side, abs=0.004)
    # a CUBE tower on that side: the cheaper grip's outer finger would come 2.6 mm from it on
    # the way down, so the claw grips 1 cm off-centre the other way, as well as it would have
    closed, preferred2, arm = _closed_at(solver, _wall("wall", side))
    assert preferred2.pose == preferred.pose
    assert len(closed) == 1 and closed[0][0] - BX == pytest.approx(-0.01 * side, abs=0.004)
    assert closed[0][2] == pytest.approx(TABLE.top_z + 0.04 - 0.02, abs=0.004)
    assert all(m.checked for m in arm.followed)


def test_when_every_equivalent_grip_is_blocked_the_preferred_grips_obstacle_is_named(solver, free) -> None:  # type: ignore[no-untyped-def]
    _, preferred, _ = free
    side = math.copysign(1.0, preferred.pose[0][0] - BX)
    world = _world({"base1": ("BASE", (BX, BY), 0), **_wall("near", side), **_wall("far", -side)})
    arm, service, io = _rig(solver, world)
    with pytest.raises(ExecutionError) as e:
        ProgramExecutor(io, motion=service).run(OFF_CENTRE, world.landmarks, {"obj": "base1"})
    msg = str(e.value)
    assert arm.events == [] and arm.followed == []
    assert msg.startswith("keyframe 2") and "blocked by near" in msg and "far" not in msg, msg
    assert msg.endswith("; the 1 other equivalent grip tried failed too; nothing was moved"), msg


def _roof_next_to_cube(roof_x: float) -> Perceived:
    """table1_task5_house_defaults seed 4 before its first step: roof1 on base1 on posB, cube1 on
    posM; the ROOF 3 mm off the BASE's centre towards the CUBE."""
    d = {t: list(OBJECT_TYPES[t].dims) for t in ("BASE", "ROOF", "CUBE")}
    z = TABLE.top_z
    truth = {
        "objects": {
            "base1": {
                "type": "BASE",
                "position": [0.755, -0.01, z + 0.02],
                "orientation": [0, 0, 0, 1],
                "dims": d["BASE"],
            },
            "roof1": {
                "type": "ROOF",
                "position": [roof_x, -0.01, z + 0.065],
                "orientation": [0, 0, 0, 1],
                "dims": d["ROOF"],
            },
            "cube1": {
                "type": "CUBE",
                "position": [0.6593, -0.0247, z + 0.025],
                "orientation": [0, 0, 0, 1],
                "dims": d["CUBE"],
            },
        }
    }
    return perceived_from_truth(truth, {"posB": (0.76, -0.01), "posM": (0.656, -0.02), "posC": (0.656, 0.25)})


#: the claw across the ROOF's 4 cm side, 7 mm below its top (the shipped scenarios' ROOF grasp)
ROOF_PICK = Program(
    "left",
    (GripperStep(False), PoseKeyframe("obj", ((0.0, 0.0, -0.032), top_down(-math.pi / 2))), GripperStep(True)),
)


def test_a_roof_next_to_a_cube_is_grasped_keeping_near_gap_from_it(solver) -> None:  # type: ignore[no-untyped-def]
    """The open claw round the ROOF comes 7.6 mm from cube1 with either of its two grips (the
    claw is symmetric): within the 1 cm margin, so the margin alone refused the grasp. A line
    into contact may pass a neighbour NEAR_GAP (5 mm) away; 3 mm away it is still refused."""
    from iropro_baxter.motion.service import NEAR_GAP

    world = _roof_next_to_cube(0.7523)
    arm, service, io = _rig(solver, world)
    ProgramExecutor(io, motion=service).run(ROOF_PICK, world.landmarks, {"obj": "roof1"})
    down = next(m for m in arm.followed if m.label == "roof1")
    mp, scene = service.planner(), service.scene(world.landmarks)
    gaps = []
    for pt in down.trajectory.sample(100.0):
        c = mp.check("left", pt.positions, scene, allow=("roof1", "base1"))
        gaps.append(1.0 if c is None else c.distance)
        assert c is None or c.obstacle == "cube1", c
    assert NEAR_GAP <= min(gaps) < 0.01  # within the margin at the bottom, never nearer than NEAR_GAP

    world = _roof_next_to_cube(0.748)  # 4.3 mm nearer
    arm, service, io = _rig(solver, world)
    with pytest.raises(ExecutionError) as e:
        ProgramExecutor(io, motion=service).run(ROOF_PICK, world.landmarks, {"obj": "roof1"})
    assert "blocked by cube1" in str(e.value) and "the 1 other equivalent grip tried failed too" in str(e.value)
    assert arm.followed == []


# ------------------------------------------------------------------ kinematic: the order of the grips


class RefusingMotion(UncheckedMotion):
    """Unchecked motions, except that a straight line into a pose whose tool yaw is in ``refuse``
    (rad, within 0.05) is blocked by 'wall'; records the yaw of every line planned into a grasp."""

    def __init__(self, arm: WristArm, refuse: Sequence[float]) -> None:
        super().__init__()
        self.arm, self.refuse, self.tried = arm, list(refuse), []  # type: list[float]

    def line(
        self,
        arm: str,
        waypoints: Sequence[Mapping[str, float]],
        scene: object = None,
        *,
        allow: Iterable[str] = (),
        label: str = "",
    ) -> ArmTrajectory:
        end = waypoints[-1]
        yaw = _yaw_of((end["qx"], end["qy"], end["qz"], end["qw"]))
        if not label.startswith("the retreat"):
            self.tried.append(yaw)
            if any(abs(math.remainder(yaw - r, 2 * math.pi)) < 0.05 for r in self.refuse):
                raise IroproRobotError(f"the straight move to {label} is blocked by wall (yaw {yaw:.2f})")
        return super().line(arm, waypoints, scene, allow=allow, label=label)


def _pick(q: tuple[float, float, float, float]) -> Program:
    return Program("left", (GripperStep(False), PoseKeyframe("obj", ((0.0, 0.0, -0.02), q)), GripperStep(True)))


def _run(program: Program, motion: RefusingMotion, cube_yaw: float = 0.3) -> Optional[ExecutionError]:
    try:
        ProgramExecutor(motion.arm, approach=0.1, motion=motion).run(program, {"obj": _cube(cube_yaw)})
    except ExecutionError as e:
        return e
    return None


def test_a_cubes_four_grips_are_tried_cheapest_first() -> None:
    """From a wrist at 0, a CUBE turned by 0.3 rad is gripped at 0.3, then 0.3 - π/2, 0.3 + π/2,
    0.3 ± π (the order of the wrist turn); the first two refused, the third is used."""
    cheapest = [0.3, 0.3 - math.pi / 2, 0.3 + math.pi / 2]
    arm = WristArm()
    motion = RefusingMotion(arm, refuse=cheapest[:2])
    assert _run(_pick(top_down(0.0)), motion) is None
    assert [round(math.remainder(y, 2 * math.pi), 3) for y in motion.tried] == [round(y, 3) for y in cheapest]
    assert _yaw_of(arm.closed[0][1]) == pytest.approx(cheapest[2], abs=1e-6)


def test_a_cube_with_every_grip_refused_fails_naming_the_first() -> None:
    arm = WristArm()
    motion = RefusingMotion(arm, refuse=[0.3 + k * math.pi / 2 for k in range(4)])
    e = _run(_pick(top_down(0.0)), motion)
    assert e is not None and "(yaw 0.30)" in str(e) and "the 3 other equivalent grips tried failed too" in str(e)
    assert len(motion.tried) == 4 and arm.closed == [] and arm.moves == []


def test_a_side_grasp_has_no_other_grip_to_fall_back_to() -> None:
    """A side grasp comes only from the robot's side, as shown: refused, it fails at once."""
    arm = WristArm()
    q = gripper_down_tilted(0.0, 1.2)
    motion = RefusingMotion(arm, refuse=[_yaw_of(q) + 0.3])  # the demonstrated grip, on the CUBE turned by 0.3
    e = _run(_pick(q), motion, cube_yaw=0.3)
    assert e is not None and "blocked by wall" in str(e) and "other equivalent grip" not in str(e)
    assert len(motion.tried) == 1


def test_a_failure_no_grip_choice_led_to_is_not_tried_again() -> None:
    """A joint keyframe's transit is the same whatever grip follows: one attempt, its own error."""
    arm = WristArm()

    class Blocked(RefusingMotion):
        def transit(self, arm, start, goal, scene=None, *, label=""):  # type: ignore[no-untyped-def]
            self.tried.append(-99.0)
            raise IroproRobotError(f"the path to {label} is blocked by wall")

    motion = Blocked(arm, refuse=[])
    prog = Program("left", (JointKeyframe(dict(arm.joint_angles("left"))),) + _pick(top_down(0.0)).steps)
    e = _run(prog, motion)
    assert e is not None and str(e).startswith("keyframe 1") and motion.tried == [-99.0]
