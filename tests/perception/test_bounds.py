"""Perception bounds (issue 17 item 2), on synthetic and rendered clouds, no ROS.

An empty table is a normal world; degenerate clouds give the pipeline's own error in words; a
2-megapoint cloud is thinned and costs what a Kinect frame costs; a request's timeout is
checked and capped; a cloud from the future is refused; a deadline stops the work.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from perception_helpers import OPTICAL, perceive

from baxter_sim.camera import Intrinsics, KinectCamera, optical_pose
from baxter_sim.kinect_scenes import ground_truth, make_world, match_names, random_scene, rename_state
from iropro_baxter.core.perception import (
    MAX_CLUSTERS,
    MAX_TIMEOUT_S,
    Perceiver,
    PerceptionConfig,
    PerceptionError,
    future_reason,
    make_cloud,
    request_timeout,
)
from iropro_baxter.core.perception.bounds import thin
from iropro_baxter.core.world import Atom

IDENTITY = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
POSITIONS = ("posA", "posB", "posC", "posM")


def _table(n: int, rng: np.random.Generator) -> np.ndarray:
    xy = rng.uniform([0.4, -0.5], [0.95, 0.5], (n, 2))
    return np.c_[xy, np.full(n, -0.2)].astype(np.float32)


def _detect(pts: np.ndarray, **kw: object) -> object:
    col = np.full((len(pts), 3), 128, dtype=np.uint8)
    return Perceiver().detect(make_cloud(pts.astype(np.float32), col, "base"), {}, **kw)  # type: ignore[arg-type]


def test_an_empty_table_is_a_world_with_every_position_clear() -> None:
    """Before: 'OpenCV ... !_src.empty() in function cvtColor' (no point above the table)."""
    p, truth, _ = perceive({"objects": []})
    assert dict(p.state.objects) == {n: "position" for n in POSITIONS}
    assert {Atom("clear", (n,)) for n in POSITIONS} <= p.state.atoms
    assert not any(a.predicate == "on" for a in p.state.atoms)
    assert p.state.atoms == truth.atoms


def test_a_synthetic_bare_table_too() -> None:
    p = _detect(_table(30000, np.random.default_rng(0)))
    assert sorted(p.state.objects.values()) == ["position"] * 4  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    "pts,words",
    [
        pytest.param(np.zeros((0, 3)), "empty point cloud", id="zero-points"),
        pytest.param(np.full((50, 3), np.nan), "all are NaN", id="all-nan"),
        pytest.param(np.array([[0.6, 0.0, -0.2]]), "no table found", id="one-point"),
        pytest.param(
            np.c_[
                np.random.default_rng(1).uniform(0.4, 0.9, (20000, 2)),
                np.random.default_rng(2).uniform(-0.1, 0.3, 20000),
            ],
            "no table found",
            id="no-table-points",
        ),
        pytest.param(np.full((20000, 3), [5.0, 5.0, 5.0]), "no table found", id="all-outside-crop"),
    ],
)
def test_degenerate_clouds_are_errors_in_words(pts: np.ndarray, words: str) -> None:
    with pytest.raises(PerceptionError, match=words) as e:
        _detect(pts)
    assert "cv2" not in str(e.value) and "OpenCV" not in str(e.value)


def test_zero_points_given_directly_is_an_error_in_words() -> None:
    with pytest.raises(PerceptionError, match="empty point cloud"):
        Perceiver().detect_points(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint8), IDENTITY)


def test_a_camera_transform_with_nan_is_an_error_in_words() -> None:
    with pytest.raises(PerceptionError, match="camera transform .* not finite"):
        Perceiver().detect_points(
            _table(100, np.random.default_rng(0)),
            np.zeros((100, 3), np.uint8),
            ((0.0, math.nan, 0.0), (0.0, 0.0, 0.0, 1.0)),
        )


def test_thin_keeps_at_most_max_points_at_a_regular_stride() -> None:
    xyz = np.arange(30, dtype=np.float32).reshape(10, 3)
    rgb = np.zeros((10, 3), np.uint8)
    assert thin(xyz, rgb, 10)[0] is xyz
    out, col = thin(xyz, rgb, 4)
    assert len(out) == len(col) == 4 and np.array_equal(out, xyz[::3])
    assert len(thin(np.zeros((2_000_001, 3)), np.zeros((2_000_001, 3)), 307_200)[0]) <= 307_200


def test_a_two_megapoint_cloud_is_thinned_and_perceived_within_a_kinect_frames_time() -> None:
    """Before: 9.6 s against a 3 s timeout. Now thinned to PerceptionConfig.max_points (one VGA
    frame) and perceived like a Kinect frame, with the same predicates as the truth."""
    w = make_world(random_scene(0))
    try:
        big = KinectCamera(intrinsics=Intrinsics.kinect(1632, 1224)).render(w)
        vga = KinectCamera().render(w)
        assert big.xyz.shape[0] * big.xyz.shape[1] > 1_990_000
        truth = ground_truth(w)
    finally:
        w.pb.disconnect()
    per_vga = Perceiver()
    t = time.perf_counter()
    per_vga.detect(make_cloud(vga.xyz, vga.rgb, OPTICAL), {OPTICAL: optical_pose()})
    vga_s = time.perf_counter() - t
    per = Perceiver()
    t = time.perf_counter()
    p = per.detect(make_cloud(big.xyz, big.rgb, OPTICAL), {OPTICAL: optical_pose()}, deadline=time.monotonic() + 30)
    big_s = time.perf_counter() - t
    assert big_s < max(3.0, 3 * vga_s), (big_s, vga_s)
    objs = {n: lm.position for n, lm in p.landmarks.items() if lm.type != "position"}
    mapping = match_names(objs, truth.centers)
    want = rename_state(truth.state, {t: n for n, t in mapping.items()})
    assert dict(p.state.objects) == dict(want.objects) and p.state.atoms == want.atoms


def test_a_passed_deadline_stops_the_pipeline_with_a_message() -> None:
    with pytest.raises(PerceptionError, match="ran out of time .* give a longer timeout"):
        _detect(_table(30000, np.random.default_rng(0)), deadline=time.monotonic() - 1.0)


def test_too_many_separate_things_above_the_table_are_refused() -> None:
    rng = np.random.default_rng(3)
    g = MAX_CLUSTERS + 5
    side = math.ceil(math.sqrt(g))
    blobs = [
        np.c_[
            np.array([0.45 + 0.45 * (i % side) / side, -0.45 + 0.9 * (i // side) / side])
            + rng.uniform(-0.004, 0.004, (150, 2)),
            rng.uniform(-0.18, -0.15, 150),
        ]
        for i in range(g)
    ]
    with pytest.raises(PerceptionError, match=f"{g} separate things above the table, at most {MAX_CLUSTERS}"):
        _detect(np.vstack([_table(60000, rng), *blobs]))


def test_max_points_is_a_config_field() -> None:
    assert PerceptionConfig().max_points == 640 * 480
    assert PerceptionConfig.from_dict({"max_points": 1000}).max_points == 1000


@pytest.mark.parametrize(
    "value,expect",
    [
        pytest.param(0.0, 5.0, id="zero-is-default"),
        pytest.param(2.5, 2.5, id="as-given"),
        pytest.param(45.0, MAX_TIMEOUT_S, id="capped"),
        pytest.param(math.inf, MAX_TIMEOUT_S, id="inf-capped"),
        pytest.param(1e9, MAX_TIMEOUT_S, id="1e9-capped"),
    ],
)
def test_request_timeout_default_and_cap(value: float, expect: float) -> None:
    assert request_timeout(value, 5.0) == expect


@pytest.mark.parametrize(
    "value,words",
    [
        pytest.param(math.nan, "got nan", id="timeout-nan"),
        pytest.param(-1.0, "got -1.0", id="timeout-negative"),
        pytest.param("soon", "got 'soon'", id="timeout-text"),
        pytest.param(None, "got None", id="timeout-none"),
    ],
)
def test_request_timeout_refuses_nan_negative_and_non_numbers(value: object, words: str) -> None:
    with pytest.raises(PerceptionError, match="timeout must be") as e:
        request_timeout(value, 5.0)
    assert words in str(e.value)


def test_future_stamped_clouds_are_refused_beyond_the_tolerance() -> None:
    assert future_reason(100.0, 100.0) is None
    assert future_reason(100.4, 100.0) is None  # a publisher's clock a little ahead
    assert future_reason(50.0, 100.0) is None  # old clouds are the freshness check's business
    why = future_reason(3700.0, 100.0)
    assert why is not None and "3600.000 s ahead" in why and "at most 0.5 s" in why
    assert "not a time" in (future_reason(math.inf, 100.0) or "")
