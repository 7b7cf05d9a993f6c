"""The rule that decides when an arm must be parked before a detection, and the clear-view world."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from arm_poses import ABOVE_POSC, ACROSS_TO_POSB, ROUND_POSC_BASE

from iropro_baxter.core import baxter as rm
from iropro_baxter.core.perception.occlusion import ArmView, occlusions, visible_samples
from iropro_baxter.core.perception.robot_body import RobotBody, Shape
from iropro_baxter.core.world import Landmark, Perceived, State
from iropro_baxter.robot import clear_view as cv

EYE = (0.19, 0.0, 0.78)
CUBE = Landmark("cube1", "cube", (0.66, -0.02, -0.195), (0.0, 0.0, 0.0, 1.0), (0.05, 0.05, 0.05))
BASE_ON_POSC = Landmark("base1", "base", (0.656, 0.25, -0.2), (0.0, 0.0, 0.0, 1.0), (0.11, 0.11, 0.04))
POSC = Landmark("posC", "position", (0.656, 0.25, -0.22), (0.0, 0.0, 0.0, 1.0), (0.05, 0.05, 0.005))


def _cyl(pos: tuple[float, float, float], r: float = 0.03, half: float = 0.1) -> Shape:
    return Shape("l", "left", "cylinder", (r, r, half), np.eye(3), np.asarray(pos, dtype=float))


def test_visible_samples_are_the_top_and_the_walls_facing_the_camera() -> None:
    pts = visible_samples(CUBE, EYE)
    top = CUBE.position[2] + 0.025
    assert np.isclose(pts[:, 2].max(), top) and pts[:, 2].min() >= CUBE.position[2] - 0.025 - 1e-9
    # the camera is at smaller x: the wall at x = 0.685 (facing away) is not sampled
    assert pts[:, 0].max() <= 0.685 + 1e-9 and not np.any(np.isclose(pts[:, 0], 0.685) & (pts[:, 2] < top - 1e-6))
    assert np.any(np.isclose(pts[:, 0], 0.635) & (pts[:, 2] < top - 1e-6))


def test_an_arm_between_camera_and_object_hides_it() -> None:
    mid = tuple((np.asarray(EYE) + np.asarray(CUBE.position)) / 2)
    (o,) = occlusions(EYE, [_cyl(mid, r=0.06)], [CUBE])  # type: ignore[arg-type]
    assert (o.arm, o.landmark) == ("left", "cube1") and o.reason == "hides 100% of"
    assert str(o) == "the left arm hides 100% of cube1"


def test_an_arm_aside_occludes_nothing() -> None:
    assert occlusions(EYE, [_cyl((0.6, 0.5, 0.1))], [CUBE]) == []


def test_an_arm_against_the_object_is_in_the_way_even_unseen() -> None:
    # beside the far wall (the camera cannot see through it to there), 1.5 cm off it
    beside = _cyl((0.66 + 0.025 + 0.015 + 0.01, -0.02, -0.19), r=0.01, half=0.02)
    (o,) = occlusions(EYE, [beside], [CUBE])
    assert o.reason == "is within 2 cm of"
    assert occlusions(EYE, [beside], [CUBE], padding=0.0) == []  # no padding: only the grid spacing


def test_partly_hidden_counts_against_max_hidden() -> None:
    # a thin rod 10 cm above the cube's top, crossing the sight lines to part of it
    rod = Shape("l", "left", "box", (0.3, 0.004, 0.004), np.eye(3), np.array([0.62, -0.02, -0.07]))
    (o,) = occlusions(EYE, [rod], [CUBE])
    frac = float(o.reason.split()[1].rstrip("%")) / 100
    assert 0.0 < frac < 1.0
    assert occlusions(EYE, [rod], [CUBE], max_hidden=frac) == []
    assert len(occlusions(EYE, [rod], [CUBE], max_hidden=frac - 0.01)) == 1
    with pytest.raises(ValueError, match="max_hidden"):
        occlusions(EYE, [rod], [CUBE], max_hidden=1.0)


def test_landmarks_asked_together_get_the_answers_they_get_one_by_one() -> None:
    """The rule tests every landmark's samples in one batch per arm: each answer must be the
    one that landmark gets alone (hidden, touched, clear), whatever else is in the batch."""
    mid = tuple((np.asarray(EYE) + np.asarray(CUBE.position)) / 2)
    arms = [_cyl(mid, r=0.06), _cyl((0.656, 0.25, -0.15), r=0.03, half=0.03)]
    arms.append(Shape("r", "right", "box", (0.3, 0.004, 0.004), np.eye(3), np.array([0.62, -0.02, -0.07])))
    lms = [POSC, CUBE, BASE_ON_POSC]
    alone = sorted((o for lm in lms for o in occlusions(EYE, arms, [lm])), key=lambda o: (o.arm, o.landmark))
    together = occlusions(EYE, arms, lms)
    assert together == alone
    assert {o.reason.split()[0] for o in together} == {"hides", "is"}  # both kinds are in the batch


@pytest.fixture(scope="module")
def view() -> ArmView:
    from baxter_sim.camera import optical_pose

    return ArmView(RobotBody.from_urdf(rm.build_urdf()), optical_pose()[0])


def test_the_real_arm(view: ArmView) -> None:
    neutral = dict(zip(rm.arm_joint_names("left"), rm.NEUTRAL))
    assert view.occlusions(neutral, [BASE_ON_POSC, POSC, CUBE]) == []
    # the claw 10 cm above the BASE it placed hides a little of it: below MAX_HIDDEN, it may stay
    assert view.occlusions(ABOVE_POSC, [BASE_ON_POSC, POSC, CUBE]) == []
    strict = ArmView(view.body, view.eye, max_hidden=0.0)
    assert [str(o) for o in strict.occlusions(ABOVE_POSC, [BASE_ON_POSC, POSC, CUBE])] == [
        "the left arm hides 18% of base1"
    ]
    touching = view.occlusions(ROUND_POSC_BASE, [BASE_ON_POSC, CUBE])
    assert [(o.landmark, o.reason) for o in touching] == [("base1", "is within 2 cm of")]
    across = {o.landmark for o in view.occlusions(ACROSS_TO_POSB, [BASE_ON_POSC, POSC, CUBE])}
    assert {"base1", "posC"} <= across
    assert view.occlusions(ACROSS_TO_POSB, [BASE_ON_POSC], arms=("right",)) == []


# ----------------------------------------------------------------- the clear-view world


class FakeIO:
    """Joint angles per arm; the endpoint of an arm not at neutral counts as over the table."""

    def __init__(self, left: dict[str, float]) -> None:
        self.joints = {
            "left": dict(left),
            "right": dict(zip(rm.arm_joint_names("right"), rm.for_side("right", rm.NEUTRAL))),
        }

    def joint_angles(self, arm: str) -> dict[str, float]:
        return dict(self.joints[arm])

    def endpoint_pose(self, arm: str) -> Any:
        neutral = dict(zip(rm.arm_joint_names(arm), rm.for_side(arm, rm.NEUTRAL)))
        over = self.joints[arm] != neutral
        return ((0.65, 0.2, -0.1) if over else (0.6, 0.8, 0.2)), (1.0, 0.0, 0.0, 0.0)


def _perceived(*objects: Landmark) -> Perceived:
    lms = {POSC.name: POSC, **{o.name: o for o in objects}}
    return Perceived(State({n: lm.type for n, lm in lms.items()}, frozenset()), lms, 0.0)


@pytest.fixture
def parks(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    moved: list[str] = []

    def park(io: FakeIO, arm: str, motion: Any = None) -> None:
        moved.append(arm)
        io.joints[arm] = dict(zip(rm.arm_joint_names(arm), rm.for_side(arm, rm.NEUTRAL)))

    monkeypatch.setattr(cv, "park", park)
    return moved


def _world(io: FakeIO, view: Any, answers: list[Perceived], motion: Any = None) -> tuple[cv.ClearViewWorld, list[int]]:
    calls: list[int] = []

    def detect() -> Perceived:
        calls.append(1)
        return answers[min(len(calls), len(answers)) - 1]

    return cv.ClearViewWorld(io, detect, motion, (lambda: view) if view is not None else None), calls


def test_an_arm_in_nobodys_way_stays(view: ArmView, parks: list[str]) -> None:
    world, calls = _world(FakeIO(ABOVE_POSC), view, [_perceived(BASE_ON_POSC, CUBE)])  # 10 cm above the BASE
    world.detect()
    world.detect()
    assert parks == [] and world.parked == [] and len(calls) == 2  # one perception call per detection


def test_a_claw_round_an_object_is_parked_and_the_detection_repeated(view: ArmView, parks: list[str]) -> None:
    world, calls = _world(FakeIO(ROUND_POSC_BASE), view, [_perceived(BASE_ON_POSC)])
    world.detect()
    assert parks == ["left"] and len(calls) == 2
    assert "within 2 cm of base1" in str(world.parked[0])


def test_a_previous_landmark_hidden_parks_before_the_first_detection(view: ArmView, parks: list[str]) -> None:
    io = FakeIO(dict(zip(rm.arm_joint_names("left"), rm.NEUTRAL)))
    world, calls = _world(io, view, [_perceived(BASE_ON_POSC)])
    world.detect()
    assert parks == [] and len(calls) == 1
    io.joints["left"] = dict(ACROSS_TO_POSB)  # the arm moved across posC since
    world.detect()
    assert parks == ["left"] and len(calls) == 2  # parked first: one perception call, not two


def test_an_arm_holding_something_is_parked(view: ArmView, parks: list[str]) -> None:
    box = SimpleNamespace(name="cube1")
    scene = SimpleNamespace(held_by=lambda arm: [SimpleNamespace(box=box)] if arm == "left" else [])
    motion = SimpleNamespace(scene=lambda: scene)
    world, _ = _world(FakeIO(ABOVE_POSC), view, [_perceived()], motion)
    world.detect()
    assert parks == ["left"] and world.parked[0] == "the left arm holds cube1"


@pytest.mark.parametrize("how", ["none", "failing"])
def test_without_a_view_every_arm_over_the_table_is_parked(how: str, parks: list[str]) -> None:
    def failing() -> ArmView:
        raise RuntimeError("no camera TF")

    io = FakeIO(ABOVE_POSC)
    world = cv.ClearViewWorld(io, lambda: _perceived(), None, None if how == "none" else failing)
    world.detect()
    assert parks == ["left"]  # the right arm is at neutral, off the table
    world.detect()
    assert parks == ["left"]  # now at neutral


def test_once_both_arms_work_an_arm_over_the_table_is_parked(view: ArmView, parks: list[str]) -> None:
    """The arm left over the table may block the other arm's next motion (Table I task 5)."""
    io = FakeIO(ABOVE_POSC)
    world, _ = _world(io, view, [_perceived(BASE_ON_POSC, CUBE)])
    world.detect()
    assert parks == [] and world.used == set()  # the claw stays: only it works so far
    mirrored = rm.for_side("right", [ABOVE_POSC[n] for n in rm.arm_joint_names("left")])
    io.joints["right"] = dict(zip(rm.arm_joint_names("right"), mirrored))  # the suction arm worked
    world.detect()
    assert world.used == {"right"} and parks == ["left"]
    assert str(world.parked[0]) == "the left arm is over the table and the right arm works too (it may need the space)"


def test_an_arm_about_to_be_used_makes_the_other_give_way(view: ArmView, parks: list[str]) -> None:
    """h9: the suction arm left above posM after its demonstrations blocked the claw's
    demonstration onto posM. Told that the right arm is about to work, the world parks the left
    arm over the table at the next detection (and says so, so a kept detection is not reused)."""
    io = FakeIO(ABOVE_POSC)
    world, calls = _world(io, view, [_perceived(BASE_ON_POSC, CUBE)])
    world.detect()
    assert parks == [] and world.used == set()
    assert world.will_move("left") is False  # nothing of the other arm's over the table
    assert world.will_move("right") is True  # the claw over posC is in the suction arm's space
    world.detect()
    assert parks == ["left"] and len(calls) == 2  # parked before detecting: one perception call
    assert str(world.parked[0]) == "the left arm is over the table and the right arm works too (it may need the space)"
    assert world.will_move("right") is False  # parked now: nothing left in the way
