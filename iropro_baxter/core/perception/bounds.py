"""The bounds of one detection: request timeout, cloud freshness, points processed, time spent.

Why one module: every detect must answer within a bound its caller can read, whatever the
cloud (issue 17). The numbers are here, pure and documented, so the ROS node, the tests and
the README state the same limits:

* ``MAX_TIMEOUT_S`` (30 s): a request's ``timeout`` is capped there (a longer wait than the
  scenario runner's own 30 s helps nobody and holds the node); NaN and negative timeouts are
  refused with a message; 0 means the node's default.
* ``FUTURE_TOLERANCE_S`` (0.5 s): a cloud stamped further ahead of the node's clock is refused
  on arrival. Such a cloud would be "newer than" every later request and be served as fresh
  forever; 0.5 s leaves room for a publisher's clock a little ahead (another machine, or under
  sim time a cloud that overtakes its ``/clock`` tick).
* ``PerceptionConfig.max_points`` (307,200, one 640×480 Kinect v1 frame): a larger cloud is
  thinned by a regular stride to at most that many valid points before segmentation, so the
  work per cloud is that of one VGA frame (a 2-megapoint cloud costs what a Kinect frame costs).
* ``MAX_CLUSTERS`` (40): more separate things above the table than that is not a tabletop
  (sensor noise, a wrong table plane); it is refused instead of being typed one by one.
* a deadline (``time.monotonic()`` value) checked between stages and between clusters: the
  pipeline gives up with a :class:`PerceptionError` naming the budget instead of answering late.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .cloud import PerceptionError

MAX_TIMEOUT_S = 30.0
FUTURE_TOLERANCE_S = 0.5
MAX_CLUSTERS = 40


def request_timeout(value: Any, default: float, field: str = "timeout") -> float:
    """The seconds a detect may take: ``value`` (0 = ``default``) capped at :data:`MAX_TIMEOUT_S`.

    Raises :class:`PerceptionError` for NaN, a negative number or a non-number, naming ``field``.
    """
    try:
        t = float(value)
    except (TypeError, ValueError, OverflowError):
        raise PerceptionError(f"{field} must be a number of seconds (0 = default), got {value!r}") from None
    if math.isnan(t) or t < 0:
        raise PerceptionError(
            f"{field} must be 0 (the default, {default:.1f} s) or a positive number of seconds "
            f"up to {MAX_TIMEOUT_S:.0f}, got {t}"
        )
    if t == 0:
        t = default
    return min(t, MAX_TIMEOUT_S)


def future_reason(stamp: float, now: float, tolerance: float = FUTURE_TOLERANCE_S) -> str | None:
    """Why a cloud stamped ``stamp`` must be refused at clock time ``now``, or None if it may be used."""
    if not math.isfinite(stamp):
        return f"its stamp {stamp} is not a time"
    ahead = stamp - now
    if ahead > tolerance:
        return (
            f"it is stamped {stamp:.3f}, {ahead:.3f} s ahead of this node's clock ({now:.3f}; at most "
            f"{tolerance:.1f} s allowed): the publisher's clock is wrong, or it runs under another clock "
            "(check /use_sim_time)"
        )
    return None


def thin(xyz: np.ndarray, rgb: np.ndarray, max_points: int) -> tuple[np.ndarray, np.ndarray]:
    """At most ``max_points`` of the (N, 3) points, taken at a regular stride (order kept).

    Why a stride and not a voxel grid: it costs O(1) per kept point, keeps the sensor's uniform
    sampling (an organised cloud's rows and columns thin out evenly), and is deterministic.
    """
    n = len(xyz)
    if max_points <= 0 or n <= max_points:
        return xyz, rgb
    k = -(-n // max_points)  # ceil
    return xyz[::k], rgb[::k]


def check_deadline(deadline: float | None, stage: str) -> None:
    """Raise :class:`PerceptionError` if the monotonic clock has passed ``deadline`` (None = no limit)."""
    if deadline is not None and time.monotonic() > deadline:
        raise PerceptionError(
            f"perception ran out of time {stage}: the request's timeout ended before the cloud "
            "was processed; give a longer timeout, or a smaller cloud / crop box"
        )
