"""The program executor with the real motion layer in-process (pybullet checker, OMPL) and a
kinematic fake robot whose IK is the simulator's solver: every motion is planned before the
first one starts, goes around a tall stack, fails before moving with the obstacle named, and
carries the grasped object attached to the gripper."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Iterator, Mapping, Optional

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "motion"))

from motionkit import ik_solver  # noqa: E402

from iropro_baxter.core import baxter as rm  # noqa: E402
from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program  # noqa: E402
from iropro_baxter.core.geometry import Pose, top_down  # noqa: E402
from iropro_baxter.core.moves import teleop_to  # noqa: E402
from iropro_baxter.core.planning_scene import PlanningScene  # noqa: E402
from iropro_baxter.core.ports import ArmTrajectory  # noqa: E402
from iropro_baxter.core.tabletop import OBJECT_TYPES, TABLE  # noqa: E402
from iropro_baxter.core.world import Perceived  # noqa: E402
from iropro_baxter.execution.program_executor import ExecutionError, ProgramExecutor  # noqa: E402
from iropro_baxter.motion.service import MotionService, TrackedIO  # noqa: E402
from iropro_testbed.ground_truth_world import perceived_from_truth  # noqa: E402

CUBE = OBJECT_TYPES["CUBE"].dims if "CUBE" in OBJECT_TYPES else (0.05, 0.05, 0.05)
POSITIONS = {"posA": (0.656, -0.16), "posM": (0.656, 0.05), "posC": (0.656, 0.25)}
Q = top_down(0.0)
#: open, claw round the CUBE's upper part, close, set it down 5 mm above ``to``, open
PICK_PLACE = Program(
    "left",
    (
        GripperStep(False),
        PoseKeyframe("obj", ((0.0, 0.0, -0.02), Q)),
        GripperStep(True),
        PoseKeyframe("to", ((0.0, 0.0, -0.015), Q)),
        GripperStep(False),
    ),
)


class KinematicArm:
    """Both arms go exactly where a trajectory ends; IK is baxter_sim's solver; closes hold."""

    def __init__(self, solver, service_fk) -> None:  # type: ignore[no-untyped-def]
        self.solver, self.fk = solver, service_fk
        self.q = {s: dict(zip(rm.arm_joint_names(s), rm.NEUTRAL)) for s in rm.SIDES}
        self.followed: list[ArmTrajectory] = []
        self.events: list[str] = []
        self.holds = True

    def joint_angles(self, arm: str) -> dict[str, float]:
        return dict(self.q[arm])

    def endpoint_pose(self, arm: str) -> Pose:
        return self.fk(arm, self.q[arm])

    def solve_ik(self, arm: str, pose: Pose, seed: Optional[Mapping[str, float]]) -> Optional[dict[str, float]]:
        r = self.solver.solve(arm, pose[0], pose[1], user_seed=dict(seed) if seed else None)
        return dict(r.joints) if r.valid else None

    def move_joints(self, arm: str, joints: Mapping[str, float], timeout: float, threshold: float) -> None:
        self.q[arm].update(joints)
        self.events.append("move")

    def follow_trajectory(self, arm: str, motion: ArmTrajectory, timeout: float, threshold: float) -> None:
        self.followed.append(motion)
        self.events.append(f"follow {motion.label}")
        self.q[arm].update(motion.final())

    def gripper(self, arm: str, close: bool) -> bool:
        self.events.append("close" if close else "open")
        return self.holds if close else True

    def hold(self, arm: str) -> None:
        pass


def _perceived(objects: dict[str, tuple[str, tuple[float, float], int]]) -> Perceived:
    """CUBEs (name → (type, xy, level)) standing on the table or on each other."""
    truth: dict = {"objects": {}}
    for name, (typ, (x, y), level) in objects.items():
        d = OBJECT_TYPES[typ].dims
        truth["objects"][name] = {
            "type": typ,
            "position": [x, y, TABLE.top_z + d[2] * (level + 0.5) + 0.001 * level],
            "orientation": [0.0, 0.0, 0.0, 1.0],
            "dims": list(d),
        }
    return perceived_from_truth(truth, POSITIONS)


@pytest.fixture(scope="module")
def solver() -> Iterator:  # type: ignore[type-arg]
    s = ik_solver()
    yield s
    s.close()


def _rig(solver, perceived: Perceived):  # type: ignore[no-untyped-def]
    holder: dict = {}
    service = MotionService(None, rm.RobotConfig(), latest=lambda: perceived)  # type: ignore[arg-type]
    arm = KinematicArm(solver, service.endpoint)
    service.io = arm
    holder["io"] = TrackedIO(arm, service)
    return arm, service, holder["io"]


def _assert_free(service: MotionService, motion: ArmTrajectory, scene: PlanningScene, allow: tuple = ()) -> None:
    """The trajectory's own samples (10 ms apart) touch nothing but ``allow``."""
    mp = service.planner()
    for pt in motion.trajectory.sample(100.0):
        c = mp.check(motion.arm, pt.positions, scene, allow=allow)
        assert c is None, f"{motion.label} touches {c}"


def test_a_transit_goes_around_a_tall_stack_and_everything_is_planned_first(solver) -> None:  # type: ignore[no-untyped-def]
    tower = {f"t{i}": ("CUBE", POSITIONS["posM"], i) for i in range(5)}
    perceived = _perceived({"cube1": ("CUBE", POSITIONS["posA"], 0), **tower})
    arm, service, io = _rig(solver, perceived)
    scenes: dict[str, PlanningScene] = {}
    transit = service.transit

    def spy(a, s, g, scene=None, *, label=""):  # type: ignore[no-untyped-def]
        scenes[label] = scene
        arm.events.append(f"plan {label}")
        return transit(a, s, g, scene, label=label)

    service.transit = spy  # type: ignore[method-assign]
    ProgramExecutor(io, motion=service).run(PICK_PLACE, perceived.landmarks, {"obj": "cube1", "to": "posC"})
    assert all(m.checked for m in arm.followed)
    # every motion was planned before the first one started
    first_move = next(i for i, e in enumerate(arm.events) if not e.startswith("plan"))
    assert [e for e in arm.events[first_move:] if e.startswith("plan")] == []
    labels = [m.label for m in arm.followed]
    assert labels == [
        "the approach to cube1",
        "cube1",
        "the retreat from keyframe 2",
        "the approach to posC",
        "posC",
        "the retreat from keyframe 4",
    ]
    carry = arm.followed[3]
    carry_scene = scenes["the approach to posC"]
    assert [a.box.name for a in carry_scene.held_by("left")] == ["cube1"]  # the held CUBE moves with the claw
    _assert_free(service, carry, carry_scene)
    # the straight joint segment of that carry would hit the 5-CUBE tower at posM
    mp = service.planner()
    a, b = np.array(carry.trajectory.at(0).positions), np.array([carry.final()[n] for n in carry.names])
    hits = [mp.check("left", a + (b - a) * t, carry_scene) for t in np.linspace(0, 1, 80)]
    assert any(h is not None and h.obstacle.startswith("t") for h in hits), "the carry was not blocked straight"


def test_a_blocked_step_fails_before_any_move_naming_the_obstacle(solver) -> None:  # type: ignore[no-untyped-def]
    """posC already has a CUBE on it: the place line down onto posC would push the carried CUBE
    into it. Nothing moves; the message names keyframe and obstacle."""
    perceived = _perceived({"cube1": ("CUBE", POSITIONS["posA"], 0), "cube9": ("CUBE", POSITIONS["posC"], 0)})
    arm, service, io = _rig(solver, perceived)
    ex = ProgramExecutor(io, motion=service)
    with pytest.raises(ExecutionError) as e:
        ex.run(PICK_PLACE, perceived.landmarks, {"obj": "cube1", "to": "posC"})
    assert arm.events == [] and arm.followed == [], arm.events
    assert "cube9" in str(e.value) and "keyframe 4" in str(e.value) and "nothing was moved" in str(e.value), str(
        e.value
    )


def test_the_held_object_is_attached_while_carried_and_set_down_at_the_release(solver) -> None:  # type: ignore[no-untyped-def]
    perceived = _perceived({"cube1": ("CUBE", POSITIONS["posA"], 0)})
    arm, service, io = _rig(solver, perceived)
    ex = ProgramExecutor(io, motion=service)
    ex.run(PICK_PLACE, perceived.landmarks, {"obj": "cube1", "to": "posC"})
    # the service followed the gripper through the tracked IO: cube1 is an obstacle at posC again
    sc = service.scene()
    assert not sc.attached and "cube1" in sc.objects
    x, y, z = sc.objects["cube1"].center
    assert math.dist((x, y), POSITIONS["posC"]) < 0.01 and z == pytest.approx(TABLE.top_z + 0.025 + 0.005, abs=0.004)
    assert sc.objects["cube1"].support == "posC"


def test_teleoperation_plans_through_the_port_and_may_touch_only_its_target(solver) -> None:  # type: ignore[no-untyped-def]
    perceived = _perceived({"cube1": ("CUBE", POSITIONS["posA"], 0)})
    arm, service, io = _rig(solver, perceived)
    x, y = POSITIONS["posA"]
    top = TABLE.top_z + 0.05
    teleop_to(io, "left", (x, y, top + 0.10), Q, motion=service)  # a joint move above it
    teleop_to(io, "left", (x, y, top - 0.02), Q, linear_steps=4, motion=service)  # straight down onto it
    # a joint motion, then (onto the CUBE: a new contact) one to 10 cm back along the tool axis and the line in
    assert len(arm.followed) == 3 and all(m.checked for m in arm.followed)
    assert math.dist(io.endpoint_pose("left")[0], (x, y, top - 0.02)) < 0.005
    assert io.gripper("left", True) and [a.box.name for a in service.scene().held_by("left")] == ["cube1"]


def test_a_short_teleoperation_that_would_drag_a_held_object_first_lifts_it(solver) -> None:  # type: ignore[no-untyped-def]
    """Holding a CUBE on the table, a target 10 cm aside on another CUBE is close: a straight line
    there (allowed to touch the table and the CUBE it ends on) would slide the held CUBE over the
    table into it (seen in scenarios/tower5.yaml). It lifts straight up first, then comes down."""
    perceived = _perceived({"cube1": ("CUBE", (0.656, -0.10), 0), "cube2": ("CUBE", (0.656, 0.0), 0)})
    arm, service, io = _rig(solver, perceived)
    top = TABLE.top_z + 0.05
    teleop_to(io, "left", (0.656, -0.10, top - 0.02), Q, linear_steps=4, motion=service)
    assert io.gripper("left", True)
    n = len(arm.followed)
    teleop_to(io, "left", (0.656, 0.0, top + 0.033), Q, linear_steps=4, motion=service)
    lift = arm.followed[n]
    z0, z1 = (
        service.endpoint("left", dict(zip(lift.names, lift.trajectory.at(t).positions)))[0][2]
        for t in (0.0, lift.duration)
    )
    assert z1 - z0 > 0.09 and lift.label.startswith("the pose at")
    assert math.dist(io.endpoint_pose("left")[0], (0.656, 0.0, top + 0.033)) < 0.005
    io.gripper("left", False)  # let go on cube2: the fingers still round cube1
    n = len(arm.followed)
    teleop_to(io, "left", (0.656, 0.0, top + 0.133), Q, linear_steps=3, motion=service)  # straight up 10 cm
    assert len(arm.followed) == n + 1 and "cube1" in service.scene().objects  # one line, leaving it
