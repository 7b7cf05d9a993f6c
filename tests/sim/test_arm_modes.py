"""JointCommand modes on the physical world: tracking, speed ratio, timeouts, disable."""

from __future__ import annotations

from typing import Callable

import numpy as np
import pytest
from simkit import arm_q

from baxter_sim.arm_control import ArmController, Mode
from baxter_sim.world import SimWorld
from iropro_baxter.core import baxter as rm

TOL = 0.008726646  # move_to_joint_positions threshold


def test_starts_at_neutral_and_endpoint_fk(world_factory: Callable[..., SimWorld]) -> None:
    w = world_factory()
    for _ in range(50):
        w.step()
    for s in rm.SIDES:
        assert np.max(np.abs(arm_q(w, s) - np.array(rm.NEUTRAL))) < 0.002
    ep = w.endpoint_state("left").position
    assert np.allclose(ep, (0.646, 0.841, 0.063), atol=0.002)  # contract §5.1 FK with the electric gripper
    names, pos, vel, eff = w.joint_state()
    assert names[:17] == list(rm.ROBOT_JOINT_NAMES) and names[17:] == rm.finger_joint_names("left")
    assert len(pos) == len(vel) == len(eff) == 19


def test_position_reaches_and_holds(world_factory: Callable[..., SimWorld]) -> None:
    w = world_factory()
    target = {
        "left_s0": 0.4,
        "left_s1": -0.3,
        "left_e0": 0.2,
        "left_e1": 1.2,
        "left_w0": -0.3,
        "left_w1": 0.8,
        "left_w2": 0.5,
    }
    goal = np.array([target[n] for n in rm.arm_joint_names("left")])
    w.arm("left").set_speed_ratio(1.0)
    w.arm("left").set_positions(target)
    for _ in range(200):
        w.step()
    errs = []
    for _ in range(300):  # hold 3 s
        w.step()
        errs.append(np.max(np.abs(arm_q(w, "left") - goal)))
    print(f"max steady-state tracking error over 3 s: {max(errs):.2e} rad")
    assert max(errs) < 0.002 < TOL


def _move_time(w: SimWorld, ratio: float) -> float:
    w.arm("right").set_speed_ratio(ratio)
    start = w.time
    w.arm("right").set_positions({"right_s0": -0.6})
    while abs(arm_q(w, "right")[0] + 0.6) > TOL and w.time - start < 10:
        w.step()
    return w.time - start


def test_speed_ratio_scales_time(world_factory: Callable[..., SimWorld]) -> None:
    t3 = _move_time(world_factory(), 0.3)
    t6 = _move_time(world_factory(), 0.6)
    assert t3 == pytest.approx(0.6 / (0.3 * 1.5), abs=0.1)
    assert t3 / t6 == pytest.approx(2.0, rel=0.1)


def test_velocity_timeout_then_hold(world_factory: Callable[..., SimWorld]) -> None:
    w = world_factory()
    arm = w.arm("left")
    for _ in range(50):  # 0.5 s streamed at 100 Hz
        arm.set_velocities({"left_s0": 0.5})
        w.step()
    assert arm.mode == Mode.VELOCITY
    q_last_cmd = arm_q(w, "left")[0]
    assert q_last_cmd > 0.2
    for _ in range(30):
        w.step()
    assert arm.mode == Mode.POSITION and arm.timeouts == 1
    q_stop = arm_q(w, "left")[0]
    assert q_stop - q_last_cmd < 0.5 * 0.21 + 0.01  # stopped within the 0.2 s timeout
    for _ in range(100):
        w.step()
    assert abs(arm_q(w, "left")[0] - q_stop) < 0.005


def test_torque_timeout(world_factory: Callable[..., SimWorld]) -> None:
    w = world_factory()
    arm = w.arm("right")
    arm.set_command_timeout(0.1)
    for _ in range(10):
        arm.set_torques({"right_w2": 0.2})
        w.step()
    assert arm.mode == Mode.TORQUE
    moved = abs(arm_q(w, "right")[6])
    assert moved > 0.01  # the torque (on top of gravity comp) turned the wrist
    for _ in range(15):
        w.step()
    assert arm.mode == Mode.POSITION and arm.timeouts == 1
    for _ in range(60):  # let the momentum die out
        w.step()
    q = arm_q(w, "right")
    for _ in range(100):
        w.step()
    assert np.max(np.abs(arm_q(w, "right") - q)) < 0.005


def test_gravity_comp_floats_in_torque_mode(world_factory: Callable[..., SimWorld]) -> None:
    w = world_factory()
    q0 = arm_q(w, "left")
    for _ in range(20):
        w.arm("left").set_torques({})
        w.step()
    assert np.max(np.abs(arm_q(w, "left") - q0)) < 0.05  # no sag with zero extra torque


def test_disabled_holds(world_factory: Callable[..., SimWorld]) -> None:
    w = world_factory()
    w.set_enabled(False)
    q0 = arm_q(w, "left")
    for _ in range(100):
        assert not w.arm("left").set_positions({"left_s0": 1.0})
        assert not w.arm("left").set_velocities({"left_s1": 1.0})
        w.step()
    assert np.max(np.abs(arm_q(w, "left") - q0)) < 0.002
    w.set_enabled(True)
    assert w.arm("left").set_positions({"left_s0": 0.1})


def test_subset_clip_raw_and_unknown() -> None:
    t = [0.0]
    c = ArmController("left", lambda: t[0])
    c.set_positions({"left_e1": 5.0, "left_s0": -0.2})
    assert c.target[3] == pytest.approx(2.618) and c.target[0] == -0.2
    c.set_positions({"left_w0": 0.3})
    assert c.target[0] == -0.2 and c.target[4] == 0.3  # unnamed joints keep their targets
    out = c.update(np.array(rm.NEUTRAL), 0.01)
    assert out.positions[0] == pytest.approx(-0.3 * 1.5 * 0.01)  # speed-ratio limited
    c.set_command(4, ["left_s0"], [-0.2])
    assert c.mode == Mode.RAW_POSITION
    out = c.update(np.array(rm.NEUTRAL), 0.01)
    assert out.positions[0] == pytest.approx(-0.3 * 1.5 * 0.01 - 1.5 * 0.01)  # URDF velocity only
    c.set_speed_ratio(7)
    assert c.speed_ratio == 1.0
    with pytest.raises(KeyError):
        c.set_positions({"right_s0": 0.0})
    with pytest.raises(ValueError):
        c.set_command(9, [], [])


def test_merged_link_frames_match_unmerged_model(world_factory: Callable[..., SimWorld]) -> None:
    """Fixed links are merged for speed; their frames must equal FK of the unmerged URDF (1e-6)."""
    import random
    import re
    import tempfile
    from pathlib import Path

    import pybullet
    from pybullet_utils.bullet_client import BulletClient

    w = world_factory()
    text = re.sub(r"<visual>.*?</visual>", "", rm.build_urdf(w.config), flags=re.S)
    path = Path(tempfile.mkdtemp()) / "unmerged.urdf"
    path.write_text(text)
    ref = BulletClient(pybullet.DIRECT)
    body = ref.loadURDF(str(path), useFixedBase=True, flags=pybullet.URDF_USE_INERTIA_FROM_FILE)
    links = {ref.getJointInfo(body, i)[12].decode(): i for i in range(ref.getNumJoints(body))}
    joints = {ref.getJointInfo(body, i)[1].decode(): i for i in range(ref.getNumJoints(body))}
    rng = random.Random(4)
    for name, j in w.joint_index.items():
        q, v = (
            (rng.uniform(0.0, 0.02) * (1 if "_l_" in name else -1), 0.0)
            if "finger" in name
            else (rng.uniform(-1, 1), rng.uniform(-1, 1))
        )
        w.pb.resetJointState(w.robot, j, q, v)
        ref.resetJointState(body, joints[name], q, v)
    assert len(links) > 3 * ref.getNumJoints(body) // 4 and ref.getNumJoints(body) > w.pb.getNumJoints(w.robot)
    for name, i in links.items():
        ls = ref.getLinkState(body, i, computeLinkVelocity=1, computeForwardKinematics=1)
        p, o = w.link_pose(name)
        sign = 1.0 if np.dot(o, ls[5]) >= 0 else -1.0
        assert np.allclose(p, ls[4], atol=1e-6) and np.allclose(sign * np.array(o), ls[5], atol=1e-6), name
        if name.endswith("_gripper") and name[:-8] in rm.SIDES:
            ep = w.endpoint_state(name[:-8])
            assert np.allclose(ep.position, ls[4], atol=1e-6)
            assert np.allclose(ep.linear_velocity, ls[6], atol=1e-6) and np.allclose(
                ep.angular_velocity, ls[7], atol=1e-6
            )
    ref.disconnect()
