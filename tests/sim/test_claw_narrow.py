"""The claw holds an object barely wider than its closed gap: the fingers stall a millimetre or
two from closed and squeeze a little into it, and that must still count as a grasp (a ROOF's
4 cm side against the 3.6 cm closed claw was once held by friction but reported as missed)."""

from __future__ import annotations

import pytest
from simkit import make_world, move_to


@pytest.mark.parametrize("width", [0.037, 0.04])
def test_claw_welds_an_object_just_wider_than_closed(width: float) -> None:
    w = make_world(
        {
            "object_types": {"CUBE": {"dims": [width, 0.066, 0.05]}},
            "objects": [{"name": "c1", "type": "CUBE", "xy": [0.654, -0.02]}],
        }
    )
    try:
        w.set_enabled(True)
        w.set_fingers("left", 100.0, 40.0)
        for _ in range(30):
            w.step()
        x, y, z = w.pb.getBasePositionAndOrientation(w.bodies["c1"])[0]
        top = z + 0.025
        move_to(w, "left", (x, y, top + 0.1), yaw=-1.5708)  # fingers close along x, across `width`
        move_to(w, "left", (x, y, top - 0.03), yaw=-1.5708)
        w.set_fingers("left", 0.0, 30.0)
        for _ in range(300):
            w.step()
            if w.grasped("left"):
                break
        assert w.grasped("left") == "c1"
        assert w.finger_feedback("left").gripping
    finally:
        w.pb.disconnect()
