"""Property: the perception pipeline gives a world or its own error, for any cloud (issue 17).

Random degenerate clouds (empty, one point, NaN/inf, huge coordinates, a bare or cluttered
table, two million copies of a few points) and random PointCloud2 headers (field offsets and
datatypes, widths, steps, byte counts) must end in a valid :class:`Perceived` or a
:class:`PerceptionError` whose message is words, never an OpenCV or numpy exception. Bounded in
``make test`` (profile ``ci``); ``make fuzz`` runs the ``deep`` profile.
"""

from __future__ import annotations

import time

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from iropro_baxter.core.perception import CloudData, Field, Perceiver, PerceptionError, make_cloud
from iropro_baxter.core.world import Perceived

SPECIAL = [0.0, -0.2, 0.6, np.nan, np.inf, -np.inf, 1e30, -1e30, 3.4e38, 1e-38]
coords = st.one_of(st.floats(-2.0, 2.0, width=32), st.sampled_from(SPECIAL))


@st.composite
def point_sets(draw: st.DrawFn) -> np.ndarray:
    kind = draw(st.sampled_from(["random", "table", "table+clutter", "huge-repeat", "one", "empty"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    if kind == "empty":
        return np.zeros((0, 3), np.float32)
    if kind == "one":
        return np.array([[draw(coords), draw(coords), draw(coords)]], np.float32)
    if kind == "random":
        return np.array(draw(st.lists(st.tuples(coords, coords, coords), min_size=1, max_size=300)), np.float32)
    table = np.c_[rng.uniform([0.4, -0.5], [0.95, 0.5], (20000, 2)), np.full(20000, -0.2)]
    if kind == "huge-repeat":  # 2 million points, a few distinct ones: the stride must keep it cheap
        few = np.array(draw(st.lists(st.tuples(coords, coords, coords), min_size=1, max_size=5)))
        return np.tile(np.vstack([table[:2000], few]), (2_000_000 // (2000 + len(few)) + 1, 1))[:2_000_000].astype(
            np.float32
        )
    if kind == "table":
        return table.astype(np.float32)
    n = draw(st.integers(1, 3000))
    clutter = np.c_[rng.uniform(0.4, 0.95, n), rng.uniform(-0.5, 0.5, n), rng.uniform(-0.25, 0.3, n)]
    bad = draw(st.lists(st.tuples(coords, coords, coords), max_size=20))
    return np.vstack([table, clutter] + ([np.array(bad)] if bad else [])).astype(np.float32)


def _judge(run: object) -> str:
    """'' when ``run`` gives a world whose positions are positions or refuses with a perception
    error in words; otherwise what went wrong."""
    try:
        out = run()  # type: ignore[operator]
    except PerceptionError as e:
        return "" if str(e) and "cv2" not in str(e) and "OpenCV" not in str(e) else f"not in words: {e}"
    if not isinstance(out, Perceived):
        return f"not a world: {out!r}"
    bad = [n for n, t in out.state.objects.items() if n.startswith("pos") and t != "position"]
    return f"positions typed otherwise: {bad}" if bad else ""


@given(point_sets(), st.integers(0, 255), st.booleans())
def test_any_point_set_gives_a_world_or_a_perception_error(pts: np.ndarray, grey: int, organised: bool) -> None:
    col = np.full((len(pts), 3), grey, dtype=np.uint8)
    if organised and len(pts) and len(pts) % 2 == 0:
        pts, col = pts.reshape(2, -1, 3), col.reshape(2, -1, 3)
    cloud = make_cloud(pts, col, "base")
    t = time.perf_counter()
    assert not _judge(lambda: Perceiver().detect(cloud, {}, deadline=time.monotonic() + 30.0))
    assert time.perf_counter() - t < 30.0


FIELD_NAMES = st.sampled_from(["x", "y", "z", "rgb", "rgba", "intensity", ""])
fields = st.lists(st.builds(Field, FIELD_NAMES, st.integers(-8, 40), st.integers(0, 10), st.integers(0, 3)), max_size=6)


@given(
    fields,
    st.integers(-2, 40),
    st.integers(-2, 40),
    st.integers(-4, 48),
    st.integers(-4, 400),
    st.binary(max_size=2000),
    st.booleans(),
    st.sampled_from(["base", "/base", "camera", ""]),
)
def test_any_pointcloud2_header_gives_a_world_or_a_perception_error(
    fs: list[Field], width: int, height: int, step: int, row_step: int, data: bytes, big: bool, frame: str
) -> None:
    cloud = CloudData(data, width, height, step, row_step, fs, big, frame)
    assert not _judge(lambda: Perceiver().detect(cloud, {"camera": ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))}))
