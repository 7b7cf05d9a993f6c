"""Known open bug (issue 7): a BASE carrying a ROOF placed 7 mm off-centre measures ~4.4 cm high,
inside both BASE's and CUBE's height tolerance, and with Kinect noise (seed 6) it is typed
'unknown'. Seen in Table I task 5 once the claw's grasp margin was tightened. Next step: rule
out flat types whose footprint is smaller than the carrier's visible extent (11.6 cm here)."""

from __future__ import annotations

import pytest

from baxter_sim.camera import KinectCamera, NoiseModel, optical_pose
from baxter_sim.kinect_scenes import make_world
from iropro_baxter.core.geometry import quat_from_euler
from iropro_baxter.core.perception import Perceiver, make_cloud

OPTICAL = "camera_rgb_optical_frame"


@pytest.mark.xfail(strict=True, reason="carrier height fits BASE and CUBE: typed unknown (issue 7, open)")
def test_base_under_an_offcentre_roof_is_a_base() -> None:
    w = make_world({"objects": [{"name": "b1", "type": "BASE", "xy": [0.76, -0.009]},
                                {"name": "r1", "type": "ROOF", "on": "b1"}]})
    try:
        z = w.pb.getBasePositionAndOrientation(w.bodies["r1"])[0][2]
        w.pb.resetBasePositionAndOrientation(w.bodies["r1"], [0.753, -0.006, z], quat_from_euler(0, 0, 0))
        for _ in range(60):
            w.step()
        frame = KinectCamera(noise=NoiseModel(enabled=True, seed=6)).render(w)
        p = Perceiver().detect(make_cloud(frame.xyz, frame.rgb, OPTICAL), {OPTICAL: optical_pose()})
    finally:
        w.pb.disconnect()
    assert sorted(lm.type for lm in p.landmarks.values() if lm.type != "position") == ["base", "roof"]
