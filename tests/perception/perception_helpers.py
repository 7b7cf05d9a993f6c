"""Shared helpers of the perception tests (imported by name, not as a conftest)."""

from __future__ import annotations

from typing import Any

from baxter_sim.camera import KinectCamera, NoiseModel, optical_pose
from baxter_sim.kinect_scenes import ground_truth, make_world, match_names, rename_state
from iropro_baxter.core.perception import Perceiver, make_cloud
from iropro_baxter.core.world import Perceived, State

OPTICAL = "camera_rgb_optical_frame"


def perceive(
    scene: dict[str, Any], noise: bool = False, seed: int = 0, perceiver: Perceiver | None = None
) -> tuple[Perceived, State, Any]:
    """Render ``scene`` in-process and perceive it; returns (perceived, truth renamed to perceived names, world)."""
    w = make_world(scene)
    frame = KinectCamera(noise=NoiseModel(enabled=noise, seed=seed)).render(w)
    p = (perceiver or Perceiver()).detect(make_cloud(frame.xyz, frame.rgb, OPTICAL), {OPTICAL: optical_pose()})
    truth = ground_truth(w)
    objs = {n: lm.position for n, lm in p.landmarks.items() if lm.type != "position"}
    mapping = match_names(objs, truth.centers)
    w.pb.disconnect()
    return p, rename_state(truth.state, {t: n for n, t in mapping.items()}), mapping
