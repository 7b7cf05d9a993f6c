"""``segment.wall_yaw``: the yaw of a box from the one or two walls of it that are seen."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iropro_baxter.core.perception.segment import wall_yaw


def _walls(rng: np.random.Generator, yaw: float, w: float, l: float, n: int, walls: int) -> np.ndarray:
    """``n`` noisy points on ``walls`` (2: an L, 4: the whole outline) of a w x l box turned by ``yaw``."""
    t = rng.uniform(0, 1, n)
    side = rng.integers(0, walls, n)
    pts = np.where(side[:, None] == 0, np.c_[t * w, np.zeros(n)], np.c_[np.zeros(n), t * l])
    pts = np.where(side[:, None] == 2, np.c_[t * w, np.full(n, l)], pts)
    pts = np.where(side[:, None] == 3, np.c_[np.full(n, w), t * l], pts)
    pts += rng.normal(0, 0.002, pts.shape)
    rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    return (pts @ rot.T + rng.uniform(-0.5, 0.5, 2)).astype(np.float32)


@pytest.mark.parametrize("walls", [2, 4])
def test_the_yaw_of_an_l_or_an_outline_is_found_within_two_degrees(walls: int) -> None:
    rng = np.random.default_rng(walls)
    for _ in range(40):
        yaw = float(rng.uniform(0, math.pi / 2))
        w, l = rng.uniform(0.04, 0.2, 2)
        got = wall_yaw(_walls(rng, yaw, float(w), float(l), int(rng.integers(200, 4000)), walls))
        err = abs((got - yaw + math.pi / 4) % (math.pi / 2) - math.pi / 4)  # a box's yaw is modulo 90°
        assert 0.0 <= got < math.pi / 2
        assert err < math.radians(2.0), (math.degrees(yaw), math.degrees(got))
