"""Perception on seeded simulated scenes (no ROS): predicates equal ground truth; clear errors."""

from __future__ import annotations

import numpy as np
import pytest
from perception_helpers import OPTICAL, perceive

from baxter_sim.kinect_scenes import random_scene
from iropro_baxter.core.geometry import quat_from_euler
from iropro_baxter.core.perception import (
    CloudData,
    Field,
    Perceiver,
    PerceptionConfig,
    PerceptionError,
    make_cloud,
    unpack_xyzrgb,
)
from iropro_baxter.core.world import Atom

IDENTITY = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))


@pytest.mark.parametrize("seed,noise", [(0, False), (1, False), (5, False), (12, True), (19, True)])
def test_random_scene_predicates_equal_truth(seed: int, noise: bool) -> None:
    p, truth, _ = perceive(random_scene(seed), noise=noise, seed=seed)
    assert dict(p.state.objects) == dict(truth.objects)
    assert p.state.atoms == truth.atoms, (
        sorted(map(str, truth.atoms - p.state.atoms)),
        sorted(map(str, p.state.atoms - truth.atoms)),
    )


def test_stack_is_perceived_as_separate_objects() -> None:
    scene = {
        "objects": [
            {"name": "a", "type": "CUBE", "at": "posM"},
            {"name": "b", "type": "CUBE", "on": "a"},
            {"name": "c", "type": "ROOF", "on": "b"},
        ]
    }
    p, _, m = perceive(scene)
    inv = {t: n for n, t in m.items()}
    assert {p.state.objects[inv[k]] for k in "abc"} == {"cube", "roof"}
    assert Atom("on", (inv["b"], inv["a"])) in p.state.atoms and Atom("on", (inv["c"], inv["b"])) in p.state.atoms
    assert Atom("on", (inv["a"], "posM")) in p.state.atoms and Atom("clear", ("posM",)) not in p.state.atoms


def test_unknown_object_is_unknown() -> None:
    scene = {
        "object_types": {"BIG": {"dims": [0.1, 0.1, 0.03], "color": [0.9, 0.9, 0.1]}},
        "objects": [{"name": "x", "type": "BIG", "at": "posM"}, {"name": "y", "type": "BASE", "at": "posA"}],
    }
    p, _, m = perceive(scene)
    inv = {t: n for n, t in m.items()}
    assert p.state.objects[inv["x"]] == "unknown" and p.state.objects[inv["y"]] == "base"
    assert Atom("on", (inv["x"], "posM")) in p.state.atoms and Atom("flat", (inv["x"],)) not in p.state.atoms


def test_names_stable_when_objects_did_not_move() -> None:
    per = Perceiver()
    scene = random_scene(3)
    a, _, _ = perceive(scene, perceiver=per)
    b, _, _ = perceive(scene, perceiver=per)
    assert a.state == b.state


def test_cloud_roundtrip_and_layouts() -> None:
    xyz = np.random.default_rng(0).normal(size=(4, 5, 3)).astype(np.float32)
    rgb = np.arange(60, dtype=np.uint8).reshape(4, 5, 3)
    c = make_cloud(xyz, rgb, "f")
    x2, c2 = unpack_xyzrgb(c)
    assert np.array_equal(x2, xyz.reshape(-1, 3)) and np.array_equal(c2, rgb.reshape(-1, 3))
    # openni-like 32-byte points with row padding and no colour
    raw = np.zeros((2, 3 * 32 + 8), dtype=np.uint8)
    pts = np.zeros((2, 3, 8), dtype="<f4")
    pts[..., :3] = xyz[:2, :3]
    raw[:, :96] = pts.view(np.uint8).reshape(2, 96)
    fields = [Field("x", 0, 7), Field("y", 4, 7), Field("z", 8, 7)]
    x3, c3 = unpack_xyzrgb(CloudData(raw.tobytes(), 3, 2, 32, 104, fields))
    assert np.array_equal(x3, xyz[:2, :3].reshape(-1, 3)) and (c3 == 128).all()


def test_empty_cloud_is_a_clear_error() -> None:
    with pytest.raises(PerceptionError, match="empty point cloud"):
        Perceiver().detect(CloudData(b"", 0, 0, 16, 0, [], frame_id="base"), {})


def test_all_nan_cloud_is_a_clear_error() -> None:
    xyz = np.full((10, 10, 3), np.nan, dtype=np.float32)
    with pytest.raises(PerceptionError, match="all are NaN"):
        Perceiver().detect(make_cloud(xyz, np.zeros_like(xyz, dtype=np.uint8), OPTICAL), {OPTICAL: IDENTITY})


def test_no_table_is_a_clear_error() -> None:
    wall = np.random.default_rng(1).uniform(0.0, 0.5, size=(20000, 3)).astype(np.float32)
    wall[:, 0] = 0.5  # a vertical wall in front of the robot, no horizontal surface
    with pytest.raises(PerceptionError, match="no table found"):
        Perceiver().detect(make_cloud(wall, np.zeros_like(wall, dtype=np.uint8), "base"), {})


def test_unknown_frame_is_a_clear_error() -> None:
    xyz = np.zeros((1, 10, 3), dtype=np.float32)
    with pytest.raises(PerceptionError, match="unknown frame 'kinect2_rgb_optical_frame'"):
        Perceiver().detect(make_cloud(xyz, xyz.astype(np.uint8), "kinect2_rgb_optical_frame"), {OPTICAL: IDENTITY})


def test_config_from_dict_validates() -> None:
    cfg = PerceptionConfig.from_dict({"on_distance": 0.05, "type_table": {"cup": {"dims": [0.08, 0.08, 0.1]}}})
    assert cfg.on_distance == 0.05 and "cup" in cfg.type_table and cfg.hierarchy.is_a("cup", "object")
    with pytest.raises(PerceptionError, match="unknown perception parameter"):
        PerceptionConfig.from_dict({"on_dist": 0.05})
    assert quat_from_euler(0, 0, 0) == (0.0, 0.0, 0.0, 1.0)
