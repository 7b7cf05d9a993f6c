"""The demonstration review (iropro_baxter.teaching.review): accidental moves found by comparing
the two detections with what the program carried, the inferred action as a sentence, the
recorded steps in words (and that the words match what is stored)."""

from __future__ import annotations

import copy
import math

from teachkit_fakes import FakeRobotWorld

from iropro_baxter.core.actions.inference import infer_action
from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program
from iropro_baxter.core.geometry import quat_from_euler, top_down
from iropro_baxter.core.world import Atom, TypeHierarchy
from iropro_baxter.teaching.recorder import Recorder
from iropro_baxter.teaching.review import action_sentence, ignoring, review, step_words
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS, perceived_from_truth


def scene() -> FakeRobotWorld:
    return FakeRobotWorld(
        {
            "base1": ("base", DEFAULT_POSITIONS["posA"]),
            "roof1": ("roof", DEFAULT_POSITIONS["posC"]),
            "base2": ("base", DEFAULT_POSITIONS["posB"]),
        }
    )


def demonstrate(w: FakeRobotWorld, knock=None) -> tuple[Program, object, object]:  # type: ignore[no-untyped-def]
    """base1 posA -> posM with the fake arm; ``knock(objects)`` runs while carrying."""
    before = w.detect()
    rec = Recorder(w, "right", before.landmarks)
    x, y = DEFAULT_POSITIONS["posA"]
    w.teleop("right", (x, y, -0.18))
    rec.save_pose()
    rec.gripper(True)
    if knock:
        knock(w.objects)
    mx, my = DEFAULT_POSITIONS["posM"]
    w.teleop("right", (mx, my, -0.1675))
    rec.save_pose()
    rec.gripper(False)
    return rec.program, before, w.detect()


def test_a_clean_demonstration_passes_and_perception_noise_is_not_a_move() -> None:
    w = scene()

    def noise(objs):  # type: ignore[no-untyped-def]
        objs["base2"]["position"][0] += 0.008  # a few mm of perception noise, and a small turn
        objs["roof1"]["orientation"] = list(quat_from_euler(0.0, 0.0, math.radians(8)))

    program, before, after = demonstrate(w, noise)
    r = review(before, after, program.steps)
    assert r.ok and r.carried == ("base1",) and r.words() == ""


def test_a_knocked_object_is_named_and_accepting_anyway_learns_only_the_carried_move() -> None:
    w = scene()
    program, before, after = demonstrate(w, lambda objs: objs["roof1"]["position"].__setitem__(0, 0.69))
    r = review(before, after, program.steps)
    assert not r.ok and [d.name for d in r.disturbed] == ["roof1"]
    assert r.words() == "roof1 (ROOF) moved 3.4 cm but was not carried."
    types = TypeHierarchy()
    raw = infer_action("move-base", before.state, after.state, types, program)
    fixed = infer_action("move-base", before.state, ignoring(before, after, ["roof1"], r.carried).state, types, program)
    assert action_sentence(fixed.schema) == "move-base: take a BASE from one position and put it on another position"
    assert [p.name for p in fixed.schema.parameters] == ["obj", "from", "to"]
    assert len(raw.schema.parameters) >= len(fixed.schema.parameters)


def test_knocked_over_is_gone_plus_a_new_unknown_and_a_drop_off_target_is_on_nothing() -> None:
    w = scene()
    before = w.detect()
    truth = copy.deepcopy(w.truth())
    del truth["objects"]["roof1"]
    truth["objects"]["obj3"] = {
        "type": "UNKNOWN",
        "position": [0.7, 0.27, -0.2],
        "orientation": [0, 0, 0, 1],
        "dims": [0.067, 0.05, 0.04],
    }
    truth["objects"]["base1"]["position"] = [0.70, -0.11, -0.2]  # between posM and posB: on nothing
    after = perceived_from_truth(truth)
    steps = Program("right").append(PoseKeyframe("base1", ((0, 0, 0), top_down()), ref_height=0.04))
    steps = steps.append(GripperStep(True))
    r = review(before, after, steps.steps)
    texts = [d.text for d in r.disturbed]
    assert texts[0].startswith("roof1 (ROOF) is gone from where it was (perception now sees obj3")
    assert texts[1] == "obj3 (UNKNOWN) appeared (was something knocked over?)."
    assert r.unsupported and r.unsupported[0].startswith("base1 is on nothing now: it landed")
    fixed = ignoring(before, after, ["roof1", "obj3"], r.carried)
    assert "obj3" not in fixed.state.objects and Atom("on", ("roof1", "posC")) in fixed.state.atoms
    assert Atom("clear", ("posC",)) not in fixed.state.atoms


def test_steps_in_words_match_what_is_stored() -> None:
    w = scene()
    program, before, _ = demonstrate(w)
    words = step_words(program.steps, before.landmarks)
    assert words[0] == "relative to base1 (BASE): gripper 0.0 cm above its top, 0.0 cm off its centre"
    assert words[1] == "close the gripper: pick up base1"
    place = program.steps[2]
    assert isinstance(place, PoseKeyframe)
    # the gripper was 5 cm over posM's mark: stored without base1's 4 cm, and the text says both
    assert round(place.pose[0][2], 4) == 0.01
    assert words[2].startswith(
        "relative to posM (position): gripper 5.0 cm above it holding base1, so base1's bottom is 1.0 cm above"
    )
    assert "stored as 1.0 cm without base1's 4.0 cm height" in words[2]
    assert words[3] == "open the gripper: let go of base1"


def test_sentences_for_other_actions_name_every_extra_parameter() -> None:
    from iropro_baxter.core.actions.schema import ActionSchema, Parameter

    s = ActionSchema(
        "stack",
        (Parameter("obj", "cube"), Parameter("from", "position"), Parameter("to", "base"), Parameter("roof1", "roof")),
        add_effects=frozenset({Atom("on", ("?obj", "?to"))}),
        del_effects=frozenset({Atom("on", ("?obj", "?from"))}),
    )
    assert action_sentence(s) == (
        "stack: take a CUBE from a position and put it on a BASE; it also involves roof1 (ROOF)"
    )
    flat = ActionSchema("mark", (Parameter("obj", "cube"),), add_effects=frozenset({Atom("clear", ("?obj",))}))
    assert action_sentence(flat) == "mark: afterwards obj is clear"
