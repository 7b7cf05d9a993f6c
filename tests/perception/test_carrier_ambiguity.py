"""A BASE carrying a ROOF placed 7 mm off-centre measures ~4.4 cm high, inside both BASE's and
CUBE's height tolerance; with Kinect noise (seed 6) it used to be typed 'unknown' (seen in Table I
task 5). Its visible walls (11.6 cm long) rule the CUBE out; a CUBE's (6.6 cm wide) rule the BASE out."""

from __future__ import annotations

import pytest

from baxter_sim.camera import KinectCamera, NoiseModel, optical_pose
from baxter_sim.kinect_scenes import make_world
from iropro_baxter.core.geometry import quat_from_euler
from iropro_baxter.core.perception import Perceiver, make_cloud

OPTICAL = "camera_rgb_optical_frame"


@pytest.mark.parametrize("carrier", ["BASE", "CUBE"])
@pytest.mark.parametrize("seed", [6, 7])
def test_carrier_under_an_offcentre_roof_keeps_its_type(carrier: str, seed: int) -> None:
    w = make_world(
        {"objects": [{"name": "b1", "type": carrier, "xy": [0.76, -0.009]}, {"name": "r1", "type": "ROOF", "on": "b1"}]}
    )
    try:
        z = w.pb.getBasePositionAndOrientation(w.bodies["r1"])[0][2]
        w.pb.resetBasePositionAndOrientation(w.bodies["r1"], [0.753, -0.006, z], quat_from_euler(0, 0, 0))
        for _ in range(60):
            w.step()
        frame = KinectCamera(noise=NoiseModel(enabled=True, seed=seed)).render(w)
        p = Perceiver().detect(make_cloud(frame.xyz, frame.rgb, OPTICAL), {OPTICAL: optical_pose()})
    finally:
        w.pb.disconnect()
    assert sorted(lm.type for lm in p.landmarks.values() if lm.type != "position") == sorted([carrier.lower(), "roof"])


@pytest.mark.parametrize("top", ["CUBE", "ROOF"])
@pytest.mark.parametrize("dx,dy", [(0.01, 0.0), (-0.01, 0.0), (0.0, -0.01), (0.015, 0.0), (0.0, 0.015)])
def test_base_under_an_object_placed_a_centimetre_off_centre_is_a_base(top: str, dx: float, dy: float) -> None:
    """Before the visible-walls rule, 9 of these 10 BASEs measured between BASE's and CUBE's
    height and were typed unknown (all but the ROOF at dy = -1 cm)."""
    w = make_world(
        {"objects": [{"name": "b1", "type": "BASE", "xy": [0.76, -0.01]}, {"name": "t1", "type": top, "on": "b1"}]}
    )
    try:
        z = w.pb.getBasePositionAndOrientation(w.bodies["t1"])[0][2]
        w.pb.resetBasePositionAndOrientation(w.bodies["t1"], [0.76 + dx, -0.01 + dy, z], quat_from_euler(0, 0, 0))
        for _ in range(60):
            w.step()
        frame = KinectCamera(noise=NoiseModel(enabled=True, seed=2)).render(w)
        p = Perceiver().detect(make_cloud(frame.xyz, frame.rgb, OPTICAL), {OPTICAL: optical_pose()})
    finally:
        w.pb.disconnect()
    assert sorted(lm.type for lm in p.landmarks.values() if lm.type != "position") == sorted(["base", top.lower()])
