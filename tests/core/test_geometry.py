"""Quaternion and pose maths against pybullet's independent implementation."""

from __future__ import annotations

import math
import random

import pybullet
import pytest

from iropro_baxter.core import geometry as g


def _close(a, b, tol=1e-9) -> bool:  # type: ignore[no-untyped-def]
    return all(abs(x - y) < tol for x, y in zip(a, b))


@pytest.mark.parametrize("seed", range(5))
def test_euler_and_multiply_match_pybullet(seed: int) -> None:
    rnd = random.Random(seed)
    e1 = [rnd.uniform(-math.pi, math.pi) for _ in range(3)]
    e2 = [rnd.uniform(-math.pi, math.pi) for _ in range(3)]
    q1, q2 = g.quat_from_euler(*e1), g.quat_from_euler(*e2)
    assert _close(q1, pybullet.getQuaternionFromEuler(e1))
    p1, p2 = (rnd.random(), rnd.random(), rnd.random()), (rnd.random(), rnd.random(), rnd.random())
    pb_pos, pb_q = pybullet.multiplyTransforms(p1, q1, p2, q2)
    pos, q = g.compose((p1, q1), (p2, q2))
    assert _close(pos, pb_pos, 1e-6)
    assert g.angle_between(q, pb_q) < 1e-6


def test_inverse_round_trip() -> None:
    a = ((0.3, -0.2, 0.5), g.quat_from_euler(0.1, 0.7, -1.2))
    p, q = g.compose(a, g.inverse(a))
    assert _close(p, (0, 0, 0), 1e-9) and g.angle_between(q, (0, 0, 0, 1)) < 1e-6


def test_wxyz_conversions_are_inverse_and_ordered() -> None:
    q = (0.1, 0.2, 0.3, 0.9)
    assert g.xyzw_to_wxyz(q) == (0.9, 0.1, 0.2, 0.3)
    assert g.wxyz_to_xyzw(g.xyzw_to_wxyz(q)) == q


def test_top_down_points_z_at_the_table() -> None:
    z_axis = g.rotate(g.top_down(0.7), (0, 0, 1))
    assert _close(z_axis, (0, 0, -1), 1e-9)


def test_zero_quaternion_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match="unit quaternion"):
        g.normalize((0, 0, 0, 0))
