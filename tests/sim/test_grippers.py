"""Claw and suction physics with ground-truth checks; determinism of the whole world."""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
import pytest
from simkit import arm_q, linear_move, make_world, move_to

from baxter_sim.world import SimWorld

SCENE = {
    "objects": [
        {"name": "cube_l", "type": "CUBE", "at": "posC"},
        {"name": "roof_l", "type": "ROOF", "xy": [0.6, 0.45]},
        {"name": "cube_r", "type": "CUBE", "at": "posA"},
        {"name": "base_r", "type": "BASE", "at": "posM"},
        {"name": "roof_r", "type": "ROOF", "xy": [0.6, -0.15]},
    ]
}


def claw_pick(w: SimWorld, obj: str, yaw: float) -> float:
    """Open, descend around ``obj``, close, lift 10 cm; returns the object's z gain."""
    x, y, z = w.objects()[obj].position
    w.set_fingers("left", 100, 50)
    move_to(w, "left", (x, y, z + 0.12), yaw)
    linear_move(w, "left", (x, y, z + 0.12), (x, y, z), yaw)
    w.set_fingers("left", 0, 50)
    for _ in range(100):
        w.step()
        if w.finger_feedback("left").gripping:
            break
    fb = w.finger_feedback("left")
    assert fb.gripping and fb.contact_object == obj and not fb.moving and w.grasped("left") == obj
    touches = {(o, link) for o, link, _, force in w.robot_touches() if force > 0}  # both fingers squeeze it
    assert {link for o, link in touches if o == obj} >= {"l_gripper_l_finger", "l_gripper_r_finger"}, touches
    linear_move(w, "left", (x, y, z), (x, y, z + 0.10), yaw)
    return w.objects()[obj].position[2] - z


@pytest.mark.parametrize("obj,yaw,pct", [("cube_l", 0.0, 71.0), ("roof_l", -math.pi / 2, 10.0)])
def test_claw_grasp_lift_fast_move_release(
    world_factory: Callable[..., SimWorld], obj: str, yaw: float, pct: float
) -> None:
    w = world_factory(SCENE)
    assert claw_pick(w, obj, yaw) == pytest.approx(0.10, abs=0.01)
    assert w.finger_feedback("left").position_pct == pytest.approx(pct, abs=8)
    w.arm("left").set_positions({"left_s0": arm_q(w, "left")[0] - 0.6}, raw=True)  # full URDF speed
    for _ in range(60):
        w.step()
    ep = np.array(w.endpoint_state("left").position)
    assert w.grasped("left") == obj
    assert np.linalg.norm(np.array(w.objects()[obj].position) - ep) < 0.01
    w.set_fingers("left", 100, 50)
    for _ in range(100):
        w.step()
    assert w.grasped("left") is None
    assert w.objects()[obj].position[2] < w.scene.table.top_z + 0.06  # fell onto the table


def test_claw_closing_on_nothing_is_not_gripping(world_factory: Callable[..., SimWorld]) -> None:
    w = world_factory(SCENE)
    w.set_fingers("left", 0, 100)
    for _ in range(80):
        w.step()
    fb = w.finger_feedback("left")
    assert fb.position_pct < 2 and not fb.gripping and fb.contact_object is None and w.grasped("left") is None


def suction_pick(w: SimWorld, obj: str) -> tuple[int, float]:
    x, y, z = w.objects()[obj].position
    top = z + w.objects()[obj].dims[2] / 2
    move_to(w, "right", (x, y, top + 0.06))
    linear_move(w, "right", (x, y, top + 0.06), (x, y, top - 0.002), steps=6)
    w.set_suction("right", True)
    for _ in range(10):
        w.step()
    vac = w.suction_feedback("right").vacuum_sensor
    linear_move(w, "right", (x, y, top), (x, y, top + 0.10), steps=5)
    return vac, w.objects()[obj].position[2] - z


@pytest.mark.parametrize("obj", ["cube_r", "base_r"])
def test_suction_lifts_flat_tops_and_release_drops(world_factory: Callable[..., SimWorld], obj: str) -> None:
    w = world_factory(SCENE)
    vac, dz = suction_pick(w, obj)
    assert vac > 18 and w.suction_feedback("right").attached_object == obj
    assert dz == pytest.approx(0.10, abs=0.01)
    w.set_suction("right", False)
    for _ in range(100):
        w.step()
    assert (w.suction_feedback("right").vacuum_sensor, w.grasped("right")) == (0, None)
    assert w.objects()[obj].position[2] - w.objects()[obj].dims[2] / 2 == pytest.approx(w.scene.table.top_z, abs=0.005)


def test_a_suction_reading_above_the_threshold_means_held(world_factory: Callable[..., SimWorld]) -> None:
    """From the first tick a seal reads above the SDK's default threshold (18 % of 255), the
    object is attached: a client never reads "vacuum" while nothing is held."""
    w = world_factory(SCENE)
    x, y, z = w.objects()["cube_r"].position
    top = z + w.objects()["cube_r"].dims[2] / 2
    move_to(w, "right", (x, y, top + 0.06))
    linear_move(w, "right", (x, y, top + 0.06), (x, y, top - 0.002), steps=6)
    w.set_suction("right", True)
    readings = []
    for _ in range(6):
        w.step()
        fb = w.suction_feedback("right")
        readings.append(fb.vacuum_sensor)
        assert fb.vacuum_sensor * 100 / 255 <= 18 or fb.attached_object == "cube_r", readings
    assert readings[0] * 100 / 255 > 18 and readings[-1] > readings[0]  # sealed at once, then rising


def test_suction_does_not_hold_roof(world_factory: Callable[..., SimWorld]) -> None:
    w = world_factory(SCENE)
    vac, dz = suction_pick(w, "roof_r")
    assert vac < 18 and w.grasped("right") is None and abs(dz) < 0.005


def test_suction_in_air_reads_low_vacuum(world_factory: Callable[..., SimWorld]) -> None:
    w = world_factory(SCENE)
    w.set_suction("right", True)
    w.step()
    assert 0 < w.suction_feedback("right").vacuum_sensor < 18


def test_head_pan(world_factory: Callable[..., SimWorld]) -> None:
    w = world_factory()
    w.set_head_pan(1.0, 0.5)
    w.step()
    assert w.head_state()[1]
    for _ in range(150):
        w.step()
    pan, turning = w.head_state()
    assert pan == pytest.approx(1.0, abs=0.01) and not turning


def _scripted(w: SimWorld) -> None:
    for i in range(150):
        w.arm("left").set_positions({"left_s0": 0.3 * math.sin(i * 0.05), "left_e1": 1.0})
        w.arm("right").set_velocities({"right_s0": -0.4})
        if i == 50:
            w.set_fingers("left", 0, 40)
        w.step()


def test_determinism() -> None:
    scene = {
        "objects": SCENE["objects"] + [{"name": "stack", "type": "ROOF", "on": "cube_l"}],
        "seed": 3,
        "jitter": 0.01,
    }
    a, b = make_world(scene), make_world(scene)
    _scripted(a)
    _scripted(b)
    assert a.joint_state() == b.joint_state()
    assert a.objects() == b.objects()
    a.pb.disconnect()
    b.pb.disconnect()


def test_resting_objects_wake_when_pushed(world_factory: Callable[..., SimWorld]) -> None:
    """Objects at rest fall asleep (world.OBJECT_SLEEPING); a sweeping arm must still push them."""
    w = world_factory(SCENE)
    for _ in range(300):  # 3 s: everything on the table is asleep by now
        w.step()
    x, y, z = w.objects()["cube_l"].position
    w.set_fingers("left", 0, 50)
    move_to(w, "left", (x, y + 0.12, z + 0.01))
    linear_move(w, "left", (x, y + 0.12, z + 0.01), (x, y - 0.04, z + 0.01), steps=8)
    assert w.objects()["cube_l"].position[1] < y - 0.03  # shoved along -y by the closed claw


@pytest.mark.parametrize("side,obj", [("left", "cube_l"), ("right", "cube_r")])
def test_grasp_survives_long_still_hold(world_factory: Callable[..., SimWorld], side: str, obj: str) -> None:
    """A welded object held motionless for 5 s (long enough to fall asleep) still follows the arm."""
    w = world_factory(SCENE)
    if side == "left":
        claw_pick(w, obj, 0.0)
    else:
        suction_pick(w, obj)
    assert w.grasped(side) == obj
    for _ in range(500):
        w.step()
    w.arm(side).set_positions({f"{side}_s0": arm_q(w, side)[0] + (-0.6 if side == "left" else 0.6)}, raw=True)
    for _ in range(60):
        w.step()
    ep = np.array(w.endpoint_state(side).position)
    offset = 0.0 if side == "left" else w.objects()[obj].dims[2] / 2
    assert w.grasped(side) == obj
    assert abs(np.linalg.norm(np.array(w.objects()[obj].position) - ep) - offset) < 0.01
