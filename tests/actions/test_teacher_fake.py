"""The Teacher API end to end on a kinematic fake robot: demo → schema → stored → executed elsewhere;
and the executor's errors (landmark missing, no IK, gripper missed) and cancellation."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from teachkit_fakes import FakeRobotWorld

from iropro_baxter.api import Teacher, TeachingError
from iropro_baxter.core.actions.program import BASE, GripperStep, PoseKeyframe
from iropro_baxter.core.library import Library
from iropro_baxter.core.world import Atom
from iropro_baxter.execution.program_executor import ExecutionError, StepCancelled
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS


@pytest.fixture
def setup(tmp_path: Path):  # type: ignore[no-untyped-def]
    w = FakeRobotWorld({"base1": ("base", DEFAULT_POSITIONS["posA"]), "cube1": ("cube", DEFAULT_POSITIONS["posC"])})
    lib = Library(tmp_path / "lib.db")
    lib.create_domain("house")
    yield w, lib, Teacher(lib, w, w)
    lib.close()


def demo_move(w: FakeRobotWorld, t: Teacher, src: str, dst: str, name: str = "move") -> None:
    t.begin_demonstration("house", name, "right")
    t.gripper(close=False)
    x, y = DEFAULT_POSITIONS[src]
    w.teleop("right", (x, y, -0.10))
    w.teleop("right", (x, y, -0.18))  # on the BASE's top face
    t.save_pose()
    assert t.gripper(close=True)
    w.teleop("right", (x, y, -0.05))
    x, y = DEFAULT_POSITIONS[dst]
    w.teleop("right", (x, y, -0.175))
    t.save_pose()
    t.gripper(close=False)
    w.teleop("right", (x, y, 0.0))


def test_demo_infers_stores_and_replays_on_another_binding(setup) -> None:  # type: ignore[no-untyped-def]
    w, lib, t = setup
    demo_move(w, t, "posA", "posB")
    a = t.finish()
    assert a.schema.signature() == "move(BASE, POSITION, POSITION)"
    assert [s.reference for s in a.program.steps if isinstance(s, PoseKeyframe)] == ["obj", "to"]
    assert lib.action("house", "move") == a
    st = w.detect().state
    assert Atom("on", ("base1", "posB")) in st.atoms
    t.execute_action("house", "move", {"obj": "base1", "from": "posB", "to": "posM"})
    assert math.dist(w.objects["base1"]["position"][:2], DEFAULT_POSITIONS["posM"]) < 0.005
    # approached from above: the move before each grasp point is 10 cm higher than it
    zs = [m[1][2] for m in w.moves[-20:]]
    assert max(zs) > -0.18 + 0.09


def test_preconditions_and_teaching_misuse_are_explained(setup) -> None:  # type: ignore[no-untyped-def]
    w, lib, t = setup
    demo_move(w, t, "posA", "posB")
    t.finish()
    with pytest.raises(ExecutionError, match="cannot run now; these conditions do not hold: .*base1 is on posM"):
        t.execute_action("house", "move", {"obj": "base1", "from": "posM", "to": "posA"})
    with pytest.raises(TeachingError, match="Move already exists"):
        t.begin_demonstration("house", "Move", "right")
    with pytest.raises(TeachingError, match="no demonstration in progress"):
        t.save_pose()
    t.begin_demonstration("house", "nothing", "right")
    with pytest.raises(TeachingError, match="no saved pose"):
        t.finish()
    t.save_pose(BASE)
    with pytest.raises(TeachingError, match="not saved: the world looks the same"):
        t.finish()
    with pytest.raises(TeachingError, match="'posZ' is not a detected landmark"):
        t.save_pose("posZ")
    k = t.set_reference(0, "posM")
    assert k.reference == "posM"
    assert [x.name for x in lib.actions("house")] == ["move"]


def test_executor_errors_name_the_keyframe_and_cause(setup) -> None:  # type: ignore[no-untyped-def]
    w, lib, t = setup
    demo_move(w, t, "posA", "posB")
    prog = t.finish().program
    scene = w.detect()
    lms = dict(scene.landmarks)
    with pytest.raises(ExecutionError, match=r"keyframe 2 \(move to .* relative to obj\): landmark missing: 'obj'"):
        t.executor.run(prog, {k: v for k, v in lms.items() if k != "base1"}, {"obj": "base1", "to": "posM"})
    w.reach = 0.7  # posB (x 0.76) is out of reach now
    with pytest.raises(ExecutionError, match="keyframe 2 .*no IK solution"):
        t.executor.run(prog, lms, {"obj": "base1", "to": "posM"})
    assert w.gripper_log.count(True) == 1  # nothing ran: every target is checked before moving
    w.reach = 1.0
    w.sticky = False
    with pytest.raises(ExecutionError, match=r"keyframe 3 \(close gripper\): the gripper missed"):
        t.executor.run(prog, lms, {"obj": "base1", "to": "posM"})


def test_stop_cancels_between_motions_and_holds(setup) -> None:  # type: ignore[no-untyped-def]
    w, lib, t = setup
    demo_move(w, t, "posA", "posB")
    prog = t.finish().program
    w.on_move = lambda arm: t.stop()
    n = len(w.moves)
    with pytest.raises(StepCancelled, match="stopped by the user"):
        t.executor.run(prog, w.detect().landmarks, {"obj": "base1", "to": "posM"})
    assert len(w.moves) == n + 1
    assert isinstance(prog.steps[0], GripperStep)


def test_a_knocked_over_object_seen_as_unknown_is_named_in_the_refusal(setup) -> None:  # type: ignore[no-untyped-def]
    """The demonstration knocks the CUBE over: perception sees a new 'unknown' box where it was,
    the action is not saved, and the message names it and says what to do (not only 'use one
    of [types]')."""
    w, lib, t = setup
    t.begin_demonstration("house", "move", "right")
    t.gripper(close=False)
    x, y = DEFAULT_POSITIONS["posA"]
    w.teleop("right", (x, y, -0.18))
    t.save_pose()
    assert t.gripper(close=True)
    x, y = DEFAULT_POSITIONS["posB"]
    w.teleop("right", (x, y, -0.175))
    t.save_pose()
    t.gripper(close=False)
    knocked = w.objects.pop("cube1")  # on its side a few cm away: a new, untyped box
    knocked["type"], knocked["position"][0] = "UNKNOWN", knocked["position"][0] + 0.1
    w.objects["obj9"] = knocked
    with pytest.raises(TeachingError, match=r"not saved: .*saw obj9 as 'unknown'.*knocked over"):
        t.finish()
    assert lib.actions("house") == []


def test_an_object_pushed_during_the_demonstration_is_named_in_the_refusal(setup) -> None:  # type: ignore[no-untyped-def]
    """The carry pushes the CUBE from posC next to posB: both objects now seem to stand on posB,
    inference refuses, and the message says which object changed without being carried (the CI
    failure of session 10 said only "You can't place two objects on one position")."""
    w, lib, t = setup
    demo_move(w, t, "posA", "posB")
    x, y = DEFAULT_POSITIONS["posB"]
    w.objects["cube1"]["position"][:2] = [x + 0.03, y]
    with pytest.raises(
        TeachingError, match=r"not saved: .*not carried but changed: cube1 \(CUBE\) moved [\d.]+ cm but was not carried"
    ):
        t.finish()
    assert lib.actions("house") == []
