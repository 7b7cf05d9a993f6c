"""Robot self-filter: the arms' solids from the URDF and joints, points inside them (padded) removed."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from arm_poses import ABOVE_POSC

from iropro_baxter.core import baxter as rm
from iropro_baxter.core.perception import PerceptionConfig, PerceptionError
from iropro_baxter.core.perception.robot_body import RobotBody, Shape
from iropro_baxter.core.perception.self_filter import SELF_FILTER_PADDING, inside, segments_hit


@pytest.fixture(scope="module")
def body() -> RobotBody:
    return RobotBody.from_urdf(rm.build_urdf())


def _shape(kind: str, half: tuple[float, float, float], pos=(0.0, 0.0, 0.0), rot=None) -> Shape:  # type: ignore[no-untyped-def]
    return Shape("l", "left", kind, half, np.eye(3) if rot is None else np.asarray(rot), np.asarray(pos, float))  # type: ignore[arg-type]


def test_forward_kinematics_matches_pybullet(body: RobotBody, tmp_path) -> None:  # type: ignore[no-untyped-def]
    pybullet = pytest.importorskip("pybullet")
    from pybullet_utils.bullet_client import BulletClient

    path = tmp_path / "baxter.urdf"  # without visuals: pybullet loads it in ms instead of seconds
    path.write_text(re.sub(r"<visual>.*?</visual>", "", rm.build_urdf(), flags=re.S))
    pb = BulletClient(pybullet.DIRECT)
    try:
        rid = pb.loadURDF(str(path), useFixedBase=True)
        info = [pb.getJointInfo(rid, i) for i in range(pb.getNumJoints(rid))]
        joint_index = {i[1].decode(): i[0] for i in info}
        link_index = {i[12].decode(): i[0] for i in info}
        rng = np.random.default_rng(3)
        q = {n: float(rng.uniform(-1.0, 1.0)) for s in rm.SIDES for n in rm.arm_joint_names(s)}
        q["l_gripper_l_finger_joint"] = 0.015
        for n, v in q.items():
            pb.resetJointState(rid, joint_index[n], v)
        pb.resetJointState(rid, joint_index["l_gripper_r_finger_joint"], -0.015)  # the mimic
        poses = body.link_poses(q)
        for link in ("left_gripper", "right_gripper", "left_lower_forearm", "l_gripper_r_finger_tip"):
            st = pb.getLinkState(rid, link_index[link], computeForwardKinematics=True)
            assert np.allclose(poses[link][:3, 3], st[4], atol=1e-6), link
            rot = np.asarray(pb.getMatrixFromQuaternion(st[5])).reshape(3, 3)
            assert np.allclose(poses[link][:3, :3], rot, atol=1e-6), link
    finally:
        pb.disconnect()


def test_only_arm_links_and_primitives(body: RobotBody) -> None:
    shapes = body.shapes({**ABOVE_POSC, "l_gripper_l_finger_joint": 0.0})
    links = {s.link for s in shapes}
    assert {"left_wrist", "left_hand", "l_gripper_l_finger_tip", "right_gripper_base"} <= links
    assert not links & {"torso", "pedestal", "head", "collision_head_link_1"}  # behind the table, meshes
    assert {s.arm for s in shapes if s.link.startswith("l")} == {"left"}
    assert body.shapes(ABOVE_POSC, arms=("right",)) and all(s.arm == "right" for s in body.shapes({}, arms=("right",)))


def test_unknown_fingers_count_at_both_ends_of_their_travel(body: RobotBody) -> None:
    known = body.shapes({**ABOVE_POSC, "l_gripper_l_finger_joint": 0.0}, arms=("left",))
    unknown = body.shapes(ABOVE_POSC, arms=("left",))
    assert body.unknown_fingers(ABOVE_POSC) == ["l_gripper_l_finger_joint"]
    assert body.unknown_fingers({"l_gripper_l_finger_joint": 0.01}) == []  # the r finger mimics it
    fingers = [s for s in unknown if "finger" in s.link]
    assert len(fingers) == 2 * len([s for s in known if "finger" in s.link])
    ys = sorted({round(float(s.pos[1]), 4) for s in fingers if s.link == "l_gripper_l_finger_tip"})
    assert len(ys) == 2 and math.isclose(abs(ys[1] - ys[0]), rm.FINGER_TRAVEL, abs_tol=2e-3)


@pytest.mark.parametrize(
    "kind,half,point,expected",
    [
        ("cylinder", (0.05, 0.05, 0.1), (0.0, 0.0, 0.0), True),
        ("cylinder", (0.05, 0.05, 0.1), (0.05 + SELF_FILTER_PADDING - 0.001, 0.0, 0.0), True),
        ("cylinder", (0.05, 0.05, 0.1), (0.05 + SELF_FILTER_PADDING + 0.001, 0.0, 0.0), False),
        ("cylinder", (0.05, 0.05, 0.1), (0.0, 0.0, 0.1 + SELF_FILTER_PADDING + 0.001), False),  # past the end cap
        ("cylinder", (0.05, 0.05, 0.1), (0.0, 0.0, -0.1 - SELF_FILTER_PADDING + 0.001), True),
        ("box", (0.01, 0.02, 0.05), (0.01 + SELF_FILTER_PADDING - 0.001, 0.02, 0.0), True),
        ("box", (0.01, 0.02, 0.05), (0.0, 0.02 + SELF_FILTER_PADDING + 0.001, 0.0), False),
        ("sphere", (0.1, 0.1, 0.1), (0.0, 0.07, 0.07), True),  # |p| 0.099
        ("sphere", (0.1, 0.1, 0.1), (0.0, 0.087, 0.087), False),  # |p| 0.123 > 0.12
    ],
)
def test_inside_a_padded_solid(kind: str, half, point, expected: bool) -> None:  # type: ignore[no-untyped-def]
    # posed away from the origin and turned, so the frame change is exercised too
    c, s = math.cos(0.7), math.sin(0.7)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    pos = np.array([0.6, -0.2, 0.1])
    shape = _shape(kind, half, pos, rot)
    world = pos + rot @ np.asarray(point)
    assert bool(inside(world[None, :], [shape])[0]) is expected
    assert not inside(world[None, :], [shape], padding=0.0)[0] or np.all(np.abs(point) <= np.asarray(half) + 1e-9)


def test_padding_must_be_a_distance() -> None:
    with pytest.raises(ValueError, match="padding"):
        inside(np.zeros((1, 3)), [], padding=-0.01)
    with pytest.raises(PerceptionError, match="self_filter_padding"):
        PerceptionConfig.from_dict({"self_filter_padding": 0.2})
    assert PerceptionConfig.from_dict({"self_filter_padding": 0.03}).self_filter_padding == 0.03


def test_segments_through_and_past_solids() -> None:
    eye = (0.0, 0.0, 1.0)
    cyl = _shape("cylinder", (0.05, 0.05, 0.2), (0.0, 0.0, 0.5), [[1, 0, 0], [0, 0, -1], [0, 1, 0]])  # axis along y
    box = _shape("box", (0.02, 0.02, 0.02), (0.5, 0.0, 0.5))
    ball = _shape("sphere", (0.05, 0.05, 0.05), (0.0, 0.5, 0.5))
    ends = np.array(
        [
            [0.0, 0.0, 0.0],  # straight down through the cylinder
            [0.0, 0.3, 0.0],  # slanted, past the cylinder's end (it reaches y = 0.2)... then
            [1.0, 0.0, 0.0],  # through the box at (0.5, 0, 0.5)
            [0.0, 1.0, 0.0],  # through the ball at (0, 0.5, 0.5)
            [0.0, 0.0, 0.6],  # stops short of the cylinder (its top is at z = 0.55)
            [0.3, -0.3, 0.0],  # misses everything
        ]
    )
    hits = segments_hit(eye, ends, [cyl, box, ball])
    assert hits.tolist() == [True, True, True, True, False, False]
    assert segments_hit(eye, ends[4:5], [cyl], margin=0.06).tolist() == [True]
    assert segments_hit(eye, ends[1:2], [cyl]).tolist() == [True]  # at y 0.15 when z is 0.5: inside
    assert segments_hit(eye, np.array([[0.0, 0.6, 0.0]]), [cyl]).tolist() == [False]  # y 0.3 > 0.2 at z 0.5


def test_the_arm_over_the_table_is_filtered_out_of_a_rendered_cloud(body: RobotBody) -> None:
    """The simulator's Kinect draws the arm (its collision solids); without the filter its claw and
    wrist over posC become objects, with it the world is what is on the table."""
    from baxter_sim.camera import KinectCamera, optical_pose
    from baxter_sim.kinect_scenes import make_world
    from iropro_baxter.core.geometry import quat_to_matrix
    from iropro_baxter.core.perception import Perceiver
    from iropro_baxter.core.perception import segment as sg

    w = make_world(
        {"objects": [{"name": "b1", "type": "BASE", "at": "posC"}, {"name": "c1", "type": "CUBE", "at": "posA"}]}
    )
    try:
        w.reset_arm_positions("left", ABOVE_POSC)
        frame = KinectCamera().render(w)
        fingers = {n: w.pb.getJointState(w.robot, i)[0] for n, i in w.joint_index.items() if "finger" in n}
    finally:
        w.pb.disconnect()
    eye = optical_pose()
    xyz = frame.xyz.reshape(-1, 3)
    ok = np.isfinite(xyz).all(axis=1)
    pts = sg.transform(xyz[ok], quat_to_matrix(eye[1]), np.asarray(eye[0]))
    rgb = frame.rgb.reshape(-1, 3)[ok]
    ident = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    raw = Perceiver().detect_points(pts, rgb, ident)
    assert sum(lm.type != "position" for lm in raw.landmarks.values()) > 2  # the arm taken for objects
    for joints in ({**ABOVE_POSC, **fingers}, ABOVE_POSC):  # fingers as published, and unknown
        p = Perceiver()
        got = p.detect_points(pts, rgb, ident, robot=body.shapes(joints))
        objs = sorted(lm.type for lm in got.landmarks.values() if lm.type != "position")
        assert objs == ["base", "cube"], joints
        assert p.timings.self_points > 1000
