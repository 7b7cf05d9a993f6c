"""Kinect client: the latest cloud, colour image and depth image as numpy arrays.

Like Limb and Gripper it subscribes on construction and never calls ``init_node``. Works with
the emulator or a real openni/freenect Kinect (same topics).
"""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np
import rospy
from sensor_msgs.msg import Image, PointCloud2

from ..core.perception.cloud import unpack_xyzrgb

CLOUD_TOPIC = "/camera/depth_registered/points"
RGB_TOPIC = "/camera/rgb/image_rect_color"
DEPTH_TOPIC = "/camera/depth_registered/image_raw"


class Kinect:
    """Keeps the last message of each topic; conversions happen when asked (clouds are large)."""

    def __init__(
        self, cloud_topic: str = CLOUD_TOPIC, rgb_topic: str = RGB_TOPIC, depth_topic: str = DEPTH_TOPIC
    ) -> None:
        self._lock = threading.Lock()
        self._last: dict[str, Any] = {}
        self._subs = [
            rospy.Subscriber(t, typ, self._store, callback_args=k, queue_size=1, buff_size=2**25)
            for k, t, typ in (
                ("cloud", cloud_topic, PointCloud2),
                ("rgb", rgb_topic, Image),
                ("depth", depth_topic, Image),
            )
        ]

    def _store(self, msg: Any, key: str) -> None:
        with self._lock:
            self._last[key] = msg

    def _wait(self, key: str, timeout: float, after: rospy.Time | None = None) -> Any:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not rospy.is_shutdown():
            with self._lock:
                m = self._last.get(key)
            if m is not None and (after is None or m.header.stamp >= after):
                return m
            time.sleep(0.005)
        raise TimeoutError(f"no {key} message from the Kinect within {timeout:.1f} s; is the camera publishing?")

    def cloud_msg(self, timeout: float = 5.0, after: rospy.Time | None = None) -> Any:
        return self._wait("cloud", timeout, after)

    def cloud(self, timeout: float = 5.0) -> tuple[np.ndarray, np.ndarray, str]:
        """``(xyz (H, W, 3) float32 with NaNs, rgb (H, W, 3) uint8, frame_id)``."""
        m = self.cloud_msg(timeout)
        xyz, rgb = unpack_xyzrgb(m)
        return xyz.reshape(m.height, m.width, 3), rgb.reshape(m.height, m.width, 3), m.header.frame_id

    def image(self, timeout: float = 5.0) -> np.ndarray:
        """The colour image, (H, W, 3) uint8 RGB."""
        m = self._wait("rgb", timeout)
        a = np.frombuffer(m.data, dtype=np.uint8).reshape(m.height, m.step)[:, : 3 * m.width]
        img = a.reshape(m.height, m.width, 3)
        return img[:, :, ::-1].copy() if m.encoding == "bgr8" else img.copy()

    def depth(self, timeout: float = 5.0) -> np.ndarray:
        """Depth in metres, (H, W) float32, NaN where the sensor saw nothing."""
        m = self._wait("depth", timeout)
        if m.encoding == "32FC1":
            return np.frombuffer(m.data, dtype="<f4").reshape(m.height, m.width).copy()
        mm = np.frombuffer(m.data, dtype="<u2").reshape(m.height, m.width).astype(np.float32)
        mm[mm == 0] = np.nan
        return mm / 1000.0
