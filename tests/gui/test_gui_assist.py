"""Assisted teaching through the controller, headless (fake robot and world): the study's task 1
taught with the target buttons, a knocked object stopping the save until the user decides, redo
from the last pose, pointing down from a pose where the default heading is out of reach, and a
click in the 3D view picking a landmark."""

from __future__ import annotations

import math

from iropro_baxter.core.geometry import quat_from_euler, tool_axis
from iropro_baxter.core.world import Atom
from iropro_baxter.teaching.targets import heading
from iropro_gui.assist import ABOVE, DOWN, PLACE, pick
from iropro_gui.jobs import JobRunner, JobState
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS


def teach_with_targets(ctl, knock=None) -> bool:  # type: ignore[no-untyped-def]
    """The clicks of task 1 (as controller calls): target base1, above, down, save, close,
    target posM, place, save, open, finish. ``knock()`` runs while carrying."""
    ed, a = ctl.actions_ed, ctl.actions_ed.assist
    assert ed.start_demo("move-base", "right"), ctl.message("demo")
    assert a.choices()[0] == "base1 (BASE)" and "posM (position)" in a.choices()
    assert a.choose("base1 (BASE)") == "base1"
    assert a.go(ABOVE) and a.go(DOWN), ctl.message("demo")
    assert "The gripper is 0.0 cm above base1 (BASE)" in a.where()
    assert ed.save_pose() and ed.gripper(True) and "holding" in ctl.message("demo")
    if knock:
        knock()
    a.choose("posM (position)")
    assert a.go(PLACE), ctl.message("demo")
    assert a.where().startswith("Holding base1: its bottom is 0.5 cm above posM")
    assert ed.save_pose() and ctl.message("demo").startswith(
        "Saved: relative to posM (position): gripper 4.5 cm above it holding base1"
    )
    assert ed.gripper(False)
    return ed.finish_demo()


def test_task1_with_the_target_buttons(ctl, world) -> None:  # type: ignore[no-untyped-def]
    ctl.create_domain("study")
    assert teach_with_targets(ctl), ctl.message("demo")
    assert Atom("on", ("base1", "posM")) in world.detect().state.atoms
    assert ctl.message("demo").startswith(
        "Robot learned the action move-base(BASE, POSITION, POSITION): move-base: take a BASE from one "
        "position and put it on another position."
    )
    words = ctl.actions_ed.assist.ctl.library.action("study", "move-base").program.steps
    assert len(words) == 4


def test_a_knocked_object_stops_the_save_until_accepted(ctl, world) -> None:  # type: ignore[no-untyped-def]
    ctl.create_domain("study")
    ed = ctl.actions_ed

    def knock() -> None:
        world.objects["cube1"]["position"][1] += 0.05  # the arm brushed the CUBE on posC

    assert not teach_with_targets(ctl, knock)
    msg = ctl.message("demo")
    assert msg.startswith("Not saved yet: cube1 (CUBE) moved 5.0 cm but was not carried.") and ed.demonstrating
    assert "Redo from the last pose" in msg and ed.pending is not None and ctl.actions() == []
    runner = JobRunner()  # pressed as the button does: the status line says why, not "see the message"
    job = runner.submit("Detecting the effects and learning the action", lambda job: ed.finish_demo())
    assert job.wait(10) and job.state is JobState.FAILED and job.error == msg == ctl.message("demo")
    runner.shutdown()
    assert ed.finish_demo(accept=True), ctl.message("demo")
    a = ctl.library.action("study", "move-base")
    assert [p.name for p in a.schema.parameters] == ["obj", "from", "to"]  # no parameter for the knocked CUBE


def test_redo_from_the_last_pose_drops_what_came_after_and_goes_back(ctl, world) -> None:  # type: ignore[no-untyped-def]
    ctl.create_domain("study")
    ed = ctl.actions_ed
    assert not teach_with_targets(ctl, lambda: world.objects["cube1"]["position"].__setitem__(0, 0.7))
    place_pose = ed.step_words()[2]
    world.teleop("right", (0.6, 0.2, 0.1))  # the arm went elsewhere meanwhile
    assert ed.redo_from_last_pose(), ctl.message("demo")
    assert ed.pending is None and len(ed.step_words()) == 3 and ed.step_words()[2] == place_pose
    x, y = DEFAULT_POSITIONS["posM"]
    assert math.dist(world.endpoint_pose("right")[0][:2], (x, y)) < 1e-6
    assert ctl.message("demo").startswith("Back at step 3 (relative to posM (position): gripper 4.5 cm above it")


def test_point_down_tries_other_headings_and_failures_are_words(ctl, world, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    ctl.create_domain("study")
    ed, a = ctl.actions_ed, ctl.actions_ed.assist
    assert ed.start_demo("x", "right")
    world.pose["right"] = ((0.64, -0.3, 0.1), quat_from_euler(0.5, 0.3, 0.0))  # tilted, heading 0
    real = world.solve_ik
    monkeypatch.setattr(
        world, "solve_ik", lambda arm, pose, seed: None if abs(heading(pose[1])) < 0.1 else real(arm, pose, seed)
    )
    assert a.point_down(), ctl.message("demo")
    q = world.endpoint_pose("right")[1]
    assert tool_axis(q)[2] < -0.999 and abs(heading(q)) > 1.0  # down, at another quarter turn
    world.pose["right"] = ((0.64, -0.835, 0.14), quat_from_euler(0.5, 0.3, 0.0))  # stretched out: no down here
    monkeypatch.setattr(world, "solve_ik", lambda arm, pose, seed: None if pose[0][1] < -0.6 else real(arm, pose, seed))
    assert a.point_down(), ctl.message("demo")
    assert world.endpoint_pose("right")[0][1] >= -0.6 and "nearer the table" in ctl.message("demo")
    monkeypatch.setattr(world, "solve_ik", lambda arm, pose, seed: None)
    a.choose("base1")
    assert not a.go(ABOVE)
    msg = ctl.message("demo")
    assert "cannot reach (0.656, -0.330, " in msg and "np.float" not in msg and "other arm" in msg
    assert not a.go(DOWN, "posM") and "posM is a position" in ctl.message("demo")
    assert not a.go(PLACE, "posM") and "nothing is held" in ctl.message("demo")


def test_a_click_ray_picks_the_first_landmark_it_hits(ctl, world) -> None:  # type: ignore[no-untyped-def]
    lms = world.detect().landmarks
    x, y = DEFAULT_POSITIONS["posA"]
    assert pick((x, y, 1.0), (0.0, 0.0, -1.0), lms) == "base1"  # from above: the BASE on posA, not posA
    assert pick((x - 1.0, y, -0.19), (1.0, 0.0, 0.0), lms) == "base1"  # from the side, at its middle
    mx, my = DEFAULT_POSITIONS["posM"]
    assert pick((mx, my, 1.0), (0.0, 0.0, -1.0), lms) == "posM"
    assert pick((2.0, 2.0, 1.0), (0.0, 0.0, -1.0), lms) is None
