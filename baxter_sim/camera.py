"""Emulated Kinect (v1, as on iRoPro's Baxter): pybullet renders → metric depth → XYZRGB cloud.

Pure (no ROS): the ROS side is :mod:`baxter_sim.ros_kinect`. Why its own module: tests and
benchmarks render simulated scenes in-process, without a master, with exactly the images the
simulator would publish.

Frames follow openni/freenect (rgbd_launch ``kinect_frames.launch``): ``base → camera_link``
is the mount (iRoPro's by default, tf order x y z yaw pitch roll), ``camera_link →
camera_rgb_frame`` is (0, -0.045, 0), and ``camera_rgb_frame → camera_rgb_optical_frame``
turns x-forward/z-up into the optical convention (z forward, x right, y down). The cloud is in
``camera_rgb_optical_frame`` and organised (height × width, NaN where nothing was seen).

Rendering uses ER_TINY_RENDERER (the only renderer in DIRECT mode). Depth comes from the
OpenGL depth buffer, linearised with the near/far planes. The optional noise imitates a
structured-light sensor: disparity quantised to 1/8 pixel (so the depth step grows with z²),
small per-pixel disparity jitter, and dropouts where depth jumps (object edges), all seeded.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pybullet

from iropro_baxter.core.geometry import Pose, compose, quat_from_euler, quat_to_matrix

#: iRoPro's launch/kinect2.launch mount: x y z yaw pitch roll of camera_link in base.
IROPRO_MOUNT: tuple[float, float, float, float, float, float] = (0.189, 0.04, 0.775, -0.014, 0.876, -0.014)
CAMERA_LINK_TO_RGB: Pose = ((0.0, -0.045, 0.0), (0.0, 0.0, 0.0, 1.0))
RGB_TO_OPTICAL: Pose = ((0.0, 0.0, 0.0), quat_from_euler(-math.pi / 2, 0.0, -math.pi / 2))
KINECT_FX_640 = 525.0  # focal length (px) of the Kinect v1 RGB camera at 640×480
KINECT_BASELINE = 0.075  # m, projector-to-IR-camera distance (sets the disparity quantisation)


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole camera; ``cx, cy`` in pixel-index coordinates (pixel centres are integers)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def kinect(cls, width: int = 640, height: int = 480) -> Intrinsics:
        """Kinect v1 focal length scaled to the image size (525 px at 640 wide)."""
        f = KINECT_FX_640 * width / 640.0
        return cls(width, height, f, f, (width - 1) / 2.0, (height - 1) / 2.0)

    @property
    def vertical_fov_deg(self) -> float:
        return math.degrees(2.0 * math.atan(self.height / (2.0 * self.fy)))

    def K(self) -> list[float]:
        return [self.fx, 0.0, self.cx, 0.0, self.fy, self.cy, 0.0, 0.0, 1.0]

    def P(self) -> list[float]:
        return [self.fx, 0.0, self.cx, 0.0, 0.0, self.fy, self.cy, 0.0, 0.0, 0.0, 1.0, 0.0]


@dataclass(frozen=True)
class NoiseModel:
    """Kinect-like depth noise; ``enabled=False`` gives exact depth."""

    enabled: bool = False
    seed: int = 0
    subpixel: float = 1.0 / 8.0  # disparity quantisation step (px)
    jitter_px: float = 0.04  # std of per-pixel disparity noise (px)
    edge_jump: float = 0.02  # m: a depth step larger than this between neighbours is an edge
    edge_dropout: float = 0.5  # probability that an edge pixel returns no depth
    random_dropout: float = 0.002  # probability that any pixel returns no depth


def mount_pose(mount: tuple[float, float, float, float, float, float] = IROPRO_MOUNT) -> Pose:
    """``base → camera_link`` from tf's ``x y z yaw pitch roll`` order."""
    x, y, z, yaw, pitch, roll = mount
    return ((x, y, z), quat_from_euler(roll, pitch, yaw))


def optical_pose(mount: tuple[float, float, float, float, float, float] = IROPRO_MOUNT) -> Pose:
    """``base → camera_rgb_optical_frame`` (the cloud's frame)."""
    return compose(compose(mount_pose(mount), CAMERA_LINK_TO_RGB), RGB_TO_OPTICAL)


@dataclass
class Frame:
    """One rendered frame: colour image, metric depth (m, NaN = no return), cloud in the optical frame."""

    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32 metres
    xyz: np.ndarray  # (H, W, 3) float32, NaN where depth is NaN


@dataclass
class KinectCamera:
    """Renders a :class:`baxter_sim.world.SimWorld`'s pybullet client from the Kinect's pose."""

    mount: tuple[float, float, float, float, float, float] = IROPRO_MOUNT
    intrinsics: Intrinsics = field(default_factory=Intrinsics.kinect)
    noise: NoiseModel = field(default_factory=NoiseModel)
    near: float = 0.3  # Kinect v1 minimum range is ~0.5 m; 0.3 keeps the depth buffer precise
    far: float = 4.0

    def __post_init__(self) -> None:
        self._rng = np.random.default_rng(self.noise.seed)
        self._view = self._view_matrix()
        self._proj = self._projection_matrix()
        k = self.intrinsics
        u = (np.arange(k.width, dtype=np.float32) - k.cx) / k.fx
        v = (np.arange(k.height, dtype=np.float32) - k.cy) / k.fy
        self._rays_x, self._rays_y = np.meshgrid(u, v)

    def _view_matrix(self) -> list[float]:
        """OpenGL view matrix (column-major): the inverse of the optical pose, with y and z flipped."""
        p, q = optical_pose(self.mount)
        r = quat_to_matrix(q)
        gl = r @ np.diag([1.0, -1.0, -1.0])  # OpenGL camera: x right, y up, looking along -z
        view = np.eye(4)
        view[:3, :3] = gl.T
        view[:3, 3] = -gl.T @ np.asarray(p)
        return view.T.reshape(-1).tolist()

    def _projection_matrix(self) -> list[float]:
        k = self.intrinsics
        return list(
            pybullet.computeProjectionMatrixFOV(
                fov=k.vertical_fov_deg, aspect=k.width / k.height, nearVal=self.near, farVal=self.far
            )
        )

    def attach(self, world: object) -> None:
        """Prepare ``world`` for rendering (idempotent per world; visual-only changes).

        * Hide the infinite ground plane in DIRECT mode: the tiny renderer draws it as one huge
          quad costing ~100 ms per 640×480 frame; the floor is far outside every crop.
        """
        if getattr(self, "_attached", None) is world:
            return
        pb = world.pb  # type: ignore[attr-defined]
        if pb.getConnectionInfo()["connectionMethod"] == pybullet.DIRECT:
            pb.changeVisualShape(world.ground, -1, rgbaColor=[1.0, 1.0, 1.0, 0.0])  # type: ignore[attr-defined]
        self._attached = world

    def render(self, world: object) -> Frame:
        """Render ``world`` (a SimWorld; call from the thread that owns its pybullet client)."""
        self.attach(world)
        client = world.pb  # type: ignore[attr-defined]
        k = self.intrinsics
        _, _, rgba, zbuf, _ = client.getCameraImage(  # type: ignore[attr-defined]
            k.width,
            k.height,
            viewMatrix=self._view,
            projectionMatrix=self._proj,
            renderer=pybullet.ER_TINY_RENDERER,
            flags=pybullet.ER_NO_SEGMENTATION_MASK,
            shadow=0,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(k.height, k.width, 4)[:, :, :3].copy()
        zb = np.asarray(zbuf, dtype=np.float32).reshape(k.height, k.width)
        depth = self.linear_depth(zb)
        if self.noise.enabled:
            depth = self.add_noise(depth)
        return Frame(rgb, depth, self.cloud(depth))

    def linear_depth(self, zbuf: np.ndarray) -> np.ndarray:
        """OpenGL depth buffer in [0, 1] → distance along the optical axis (m); background → NaN."""
        n, f = self.near, self.far
        z = (f * n / (f - (f - n) * zbuf)).astype(np.float32)
        z[zbuf >= 0.9999] = np.nan
        return z

    def add_noise(self, depth: np.ndarray) -> np.ndarray:
        """Quantised, jittered disparity and dropouts at depth edges (seeded, so runs repeat)."""
        nm, rng = self.noise, self._rng
        fb = self.intrinsics.fx * KINECT_BASELINE
        disp = fb / depth + rng.normal(0.0, nm.jitter_px, depth.shape).astype(np.float32)
        disp = np.round(disp / nm.subpixel) * nm.subpixel
        with np.errstate(divide="ignore", invalid="ignore"):
            out = (fb / disp).astype(np.float32)
        filled = np.nan_to_num(depth, nan=self.far)
        jump = np.zeros(depth.shape, dtype=bool)
        jump[:, 1:] |= np.abs(np.diff(filled, axis=1)) > nm.edge_jump
        jump[:, :-1] |= np.abs(np.diff(filled, axis=1)) > nm.edge_jump
        jump[1:, :] |= np.abs(np.diff(filled, axis=0)) > nm.edge_jump
        jump[:-1, :] |= np.abs(np.diff(filled, axis=0)) > nm.edge_jump
        drop = (jump & (rng.random(depth.shape) < nm.edge_dropout)) | (rng.random(depth.shape) < nm.random_dropout)
        out[drop] = np.nan
        return out

    def cloud(self, depth: np.ndarray) -> np.ndarray:
        """Back-project metric depth to (H, W, 3) points in ``camera_rgb_optical_frame``."""
        return np.stack([self._rays_x * depth, self._rays_y * depth, depth], axis=-1).astype(np.float32)
