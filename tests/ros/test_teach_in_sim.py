"""Teach "move BASE with suction" in the simulator through ROS, then replay it on another binding.

The demonstration is scripted teleoperation (target pose → IK service → joint commands); the
recorder reads the pose back from endpoint_state/joint_states as it would on a real Baxter moved
by hand. World states come from the TESTS-ONLY ground-truth world source. Scene: tests/data/
grasp_scene.yaml (cube1 on posA, roof1 on posC, base1 on posM; posB free), so the demo moves
base1 posM → posB and the replay moves it back posB → posM.
"""

from __future__ import annotations

import math
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Optional

import pytest

from iropro_baxter.api import Teacher
from iropro_baxter.core.actions.program import PoseKeyframe
from iropro_baxter.core.geometry import top_down
from iropro_baxter.core.library import Library
from iropro_baxter.core.moves import teleop_to
from iropro_baxter.core.world import Atom, Literal, Perceived
from iropro_baxter.robot.io import RosRobotIO
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS, TABLE_Z, GroundTruthWorld
from iropro_testbed.sim_tools import ground_truth

pytestmark = pytest.mark.ros
Q = top_down(0.0)


def _lit(*a: str) -> Literal:
    return Literal(Atom(a[0], tuple("?" + x for x in a[1:])))


def _demonstrate_move(
    t: Teacher,
    io: RosRobotIO,
    obj: str,
    dest: str,
    arm: str = "right",
    name: str = "move-base",
    grasp_dz: float | None = None,
    q: tuple = Q,
    motion: Any = None,
) -> None:
    """The 'user': open, go above obj, down to the grasp, save, grip, lift, over dest, down, save, release.

    ``grasp_dz`` is the grasp height above the object's centre (default: its top face, for suction).
    With ``motion`` (the product's motion port) every move is planned over the scene, as the GUI's
    gizmo does; without, the moves are unchecked joint moves (a scene with nothing in their way).
    """
    t.begin_demonstration("house", name, arm)
    t.gripper(close=False)
    o = ground_truth()["objects"][obj]
    x, y, z = o["position"]
    top = z + (o["dims"][2] / 2 if grasp_dz is None else grasp_dz)

    def move(p: tuple[float, float, float], steps: int = 0) -> None:
        teleop_to(io, arm, p, q, linear_steps=steps if motion is None else 4, motion=motion)

    if motion is None:
        move((x, y, io.endpoint_pose(arm)[0][2]))  # across high up (no sweep through objects)
        move((x, y, top + 0.10), 2)
    move((x, y, top), 4)
    t.save_pose()
    assert t.gripper(close=True), f"the {arm} gripper did not grip {obj} during the demonstration"
    move((x, y, top + 0.10), 3)
    dx, dy = DEFAULT_POSITIONS[dest]
    place = TABLE_Z + o["dims"][2] / 2 + (top - z) + 0.005
    if motion is None:
        move((dx, dy, place + 0.10))
    move((dx, dy, place), 4)
    t.save_pose()
    t.gripper(close=False)
    move((dx, dy, place + 0.10), 3)


def _check_the_bag_and_replay_it(lib: Library, io: RosRobotIO) -> None:
    """The demonstration's rosbag (README "Recording every demonstration"): attached to the action,
    every robot-side topic and both detections in it (``rosbag info``), and ``iropro replay``
    publishes its joint states under /replay while the robot stays where it is."""
    import rospy
    import yaml
    from sensor_msgs.msg import JointState

    (bag,) = lib.recordings("house", "move-base")
    assert bag.parent == tmp_lib_bags(lib) and bag.is_file()
    info = yaml.safe_load(
        subprocess.run(["rosbag", "info", "--yaml", str(bag)], capture_output=True, text=True, check=True).stdout
    )
    counts = {t["topic"]: t["messages"] for t in info["topics"]}
    for topic in (
        "/robot/joint_states",
        "/robot/limb/right/endpoint_state",
        "/robot/limb/left/endpoint_state",
        "/robot/end_effector/right_gripper/state",
        "/iropro/demonstration/before",
        "/iropro/demonstration/after",
    ):
        assert counts.get(topic, 0) > 0, f"{topic} not recorded: {counts}"
    assert counts["/iropro/demonstration/before"] == counts["/iropro/demonstration/after"] == 1
    assert counts["/robot/joint_states"] > 10 * info["duration"]  # recorded all along, not sampled
    # the recorder shares rospy's subscriptions with the robot IO and must leave its latest-only queue
    manager = rospy.topics.get_topic_manager()
    for topic in ("/robot/joint_states", "/robot/limb/right/endpoint_state", "/robot/end_effector/right_gripper/state"):
        assert manager.get_subscriber_impl(topic).queue_size == 1, topic

    got: list[float] = []
    sub = rospy.Subscriber("/replay/robot/joint_states", JointState, lambda m: got.append(time.monotonic()))
    still = io.joint_angles("right")
    rate = max(20.0, info["duration"] / 2.0)  # the whole demonstration in about 2 s
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "iropro_testbed.cli",
            "replay",
            "move-base",
            "--library",
            str(lib.path),
            "--rate",
            str(rate),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    sub.unregister()
    assert out.returncode == 0, out.stderr[-2000:]
    assert f"/replay/robot/joint_states: {counts['/robot/joint_states']} messages" in out.stdout, out.stdout
    assert len(got) > 0.5 * counts["/robot/joint_states"], (len(got), out.stdout)
    moved = max(abs(still[j] - v) for j, v in io.joint_angles("right").items())
    assert moved < 0.01, f"the replay moved the robot ({moved:.3f} rad)"


def tmp_lib_bags(lib: Library) -> Path:
    return lib.path.with_name(lib.path.stem + ".bags")


def test_teach_move_base_with_suction_and_replay_elsewhere(fresh_sim, tmp_path: Path) -> None:
    from iropro_baxter.robot.demo_bag import BagRecorder

    lib = Library(tmp_path / "library.db")
    lib.create_domain("house")
    io = RosRobotIO()
    t = Teacher(lib, io, GroundTruthWorld(), bags=BagRecorder())
    others = {n: ground_truth()["objects"][n]["position"] for n in ("cube1", "roof1")}
    _demonstrate_move(t, io, "base1", "posB")
    for n, before in others.items():
        pushed = math.dist(ground_truth()["objects"][n]["position"], before)
        assert pushed < 0.005, f"the demonstration pushed {n} by {pushed * 100:.1f} cm"
    action = t.finish()
    _check_the_bag_and_replay_it(lib, io)

    s = action.schema
    assert [(p.name, p.type) for p in s.parameters] == [("obj", "base"), ("from", "position"), ("to", "position")]
    assert s.preconditions == {_lit("on", "obj", "from"), _lit("clear", "obj"), _lit("clear", "to")}
    assert s.add_effects == {Atom("on", ("?obj", "?to")), Atom("clear", ("?from",))}
    assert s.del_effects == {Atom("on", ("?obj", "?from")), Atom("clear", ("?to",))}
    kinds = [(k.kind, getattr(k, "reference", getattr(k, "close", None))) for k in action.program.steps]
    assert kinds == [("gripper", False), ("pose", "obj"), ("gripper", True), ("pose", "to"), ("gripper", False)]
    grasp = action.program.steps[1]
    # grasp relative to the object's top face (suction: at the top), place with the held height taken off
    assert isinstance(grasp, PoseKeyframe) and abs(grasp.pose[0][2]) < 0.01 and len(grasp.seed) == 7
    place = action.program.steps[3]
    assert isinstance(place, PoseKeyframe) and abs(place.pose[0][2] - 0.005) < 0.01
    pddl = lib.export_pddl("house")
    assert "move-base" in pddl and "?obj" in pddl
    print("\ninferred schema:\n" + pddl)

    gt = ground_truth()["objects"]["base1"]["position"]
    assert math.dist(gt[:2], DEFAULT_POSITIONS["posB"]) < 0.02  # the demo itself moved it

    Library(tmp_path / "library.db").close()  # the action is on disk
    t.execute_action("house", "move-base", {"obj": "base1", "from": "posB", "to": "posM"})
    gt = ground_truth()
    assert gt["grasped"]["right"] is None
    assert math.dist(gt["objects"]["base1"]["position"][:2], DEFAULT_POSITIONS["posM"]) < 0.02
    assert Atom("on", ("base1", "posM")) in GroundTruthWorld().detect().state.atoms
    lib.close()


def test_teach_move_roof_with_the_claw_and_replay(fresh_sim, tmp_path: Path) -> None:
    """The user's moves are planned over the detected scene, as in the product: the unchecked
    joint move from posC to posB carried the roof through base1 on posM (1.9-2.0 cm pushed on every
    run, once in CI far enough that the demonstration seemed to move base1 too)."""
    from iropro_baxter import compose

    lib = Library(tmp_path / "library.db")
    lib.create_domain("house")
    world = _Latest(GroundTruthWorld())
    io, motion = compose.motion_service(RosRobotIO(), latest=lambda: world.last)
    t = Teacher(lib, io, world, executor=compose.program_executor(io, motion))
    base_before = ground_truth()["objects"]["base1"]["position"]
    world.detect()
    _demonstrate_move(
        t, io, "roof1", "posB", arm="left", name="move-roof", grasp_dz=0.0, q=top_down(-math.pi / 2), motion=motion
    )
    pushed = math.dist(ground_truth()["objects"]["base1"]["position"], base_before)
    assert pushed < 0.005, f"the demonstration pushed base1 by {pushed * 100:.1f} cm"
    action = t.finish()
    assert action.schema.signature() == "move-roof(ROOF, POSITION, POSITION)"
    assert action.program.arm == "left" and action.program.references() == ["obj", "to"]
    t.execute_action("house", "move-roof", {"obj": "roof1", "from": "posB", "to": "posC"})
    gt = ground_truth()
    assert gt["grasped"]["left"] is None
    assert math.dist(gt["objects"]["roof1"]["position"][:2], DEFAULT_POSITIONS["posC"]) < 0.02
    lib.close()


# ---------------------------------------------------------------- the issue's demo, its own scene
MOVE_SCENE = Path(__file__).parent.parent / "data" / "move_scene.yaml"
#: the table's marked positions plus posD and posE, where the move scene's CUBE and second BASE stand
MOVE_POSITIONS = {**DEFAULT_POSITIONS, "posD": (0.5, -0.24), "posE": (0.55, -0.02)}


class _Latest:
    """A world source that remembers its last detection (the motion port's planning scene)."""

    def __init__(self, world: GroundTruthWorld) -> None:
        self.world = world
        self.last: Optional[Perceived] = None

    def detect(self) -> Perceived:
        self.last = self.world.detect()
        return self.last


@pytest.fixture(scope="module")
def move_sim(sim, ros_master, tmp_path_factory):  # type: ignore[no-untyped-def]
    """The simulator with move_scene.yaml for this module's last test (one simulator per master:
    the session one is stopped, and restarted in place with its scene afterwards)."""
    from simfixtures import GRASP_SCENE, launch_sim

    sim.stop()
    mine = launch_sim(ros_master, tmp_path_factory.mktemp("move_sim") / "sim.log", scene=str(MOVE_SCENE))
    yield mine
    mine.stop()
    back = launch_sim(ros_master, tmp_path_factory.mktemp("sim_again") / "sim.log", scene=str(GRASP_SCENE))
    sim.p, sim._log, sim.log_path = back.p, back._log, back.log_path


def test_issue_demo_posA_to_posB_replayed_posE_to_posM_then_a_cube_after_a_type_change(
    move_sim, tmp_path: Path
) -> None:
    """Keep this test last in the module (its fixture swaps the session simulator)."""
    from iropro_baxter import compose
    from iropro_baxter.core.actions import edits

    lib = Library(tmp_path / "library.db")
    lib.create_domain("house")
    world = _Latest(GroundTruthWorld(MOVE_POSITIONS))
    # the user's moves and the replays are planned over the detected scene, as in the product
    # (compose): the unchecked joint moves of the user swept cube1 off posD on some runs
    io, motion = compose.motion_service(RosRobotIO(), latest=lambda: world.last)
    t = Teacher(lib, io, world, executor=compose.program_executor(io, motion))
    assert Atom("on", ("base1", "posA")) in world.detect().state.atoms
    _demonstrate_move(t, io, "base1", "posB", motion=motion)  # type: ignore[arg-type]
    cube_after_demo = ground_truth()["objects"]["cube1"]
    assert math.dist(cube_after_demo["position"][:2], MOVE_POSITIONS["posD"]) < 0.03, ("demo", cube_after_demo)
    action = t.finish()
    s = action.schema
    assert s.signature() == "move-base(BASE, POSITION, POSITION)"
    assert s.preconditions == {_lit("on", "obj", "from"), _lit("clear", "obj"), _lit("clear", "to")}
    assert s.add_effects == {Atom("on", ("?obj", "?to")), Atom("clear", ("?from",))}
    assert s.del_effects == {Atom("on", ("?obj", "?from")), Atom("clear", ("?to",))}
    print("\ninferred schema (posA -> posB):\n" + lib.export_pddl("house"))

    t.execute_action("house", "move-base", {"obj": "base2", "from": "posE", "to": "posM"})
    gt = ground_truth()["objects"]
    assert math.dist(gt["base2"]["position"][:2], DEFAULT_POSITIONS["posM"]) < 0.02
    assert math.dist(gt["base1"]["position"][:2], DEFAULT_POSITIONS["posB"]) < 0.02
    assert math.dist(gt["cube1"]["position"][:2], MOVE_POSITIONS["posD"]) < 0.03, gt["cube1"]  # not knocked

    # BASE -> OBJECT: the same program moves the taller CUBE (grasped at its top, released above posA)
    types = lib.domain("house").types
    lib.edit_action("house", "move-base", lambda a: edits.change_type(a, "obj", "object", types))
    t.execute_action("house", "move-base", {"obj": "cube1", "from": "posD", "to": "posA"})
    gt = ground_truth()
    assert gt["grasped"]["right"] is None
    cube = gt["objects"]["cube1"]
    assert math.dist(cube["position"][:2], DEFAULT_POSITIONS["posA"]) < 0.02
    assert abs(cube["position"][2] - (TABLE_Z + 0.025)) < 0.01  # resting on the table, upright
    assert Atom("on", ("cube1", "posA")) in world.detect().state.atoms
    lib.close()
