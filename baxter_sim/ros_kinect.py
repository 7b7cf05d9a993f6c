"""The emulated Kinect on the openni/freenect topics, rendered on the simulator's main thread.

Why the main thread: pybullet belongs to it (see node.py). The render service only queues a
request; :meth:`KinectBridge.tick` (called once per sim tick) renders when a request is
pending, or when the periodic rate is due *and* someone subscribes, so a sim nobody looks at
pays nothing. A render (~35 ms at 640×480 once the ground plane is hidden, see camera.py) is
never done on every tick.

Topics: ``/camera/depth_registered/points`` (PointCloud2 x, y, z, rgb float32, organised,
``camera_rgb_optical_frame``), ``/camera/rgb/image_rect_color`` (rgb8),
``/camera/depth_registered/image_raw`` (16UC1 mm, 0 = no return), ``/camera/rgb/camera_info``,
``/camera/depth_registered/camera_info``; static TF ``base → camera_link → camera_rgb_frame →
camera_rgb_optical_frame``. Service ``/camera/render`` (std_srvs/Trigger): render now, answer
once published (its stamp is in the message).

Stamps: a render asked for on ``/camera/render`` is stamped at or after the moment the request
arrived (:func:`render_stamp`). The tick's own stamp is taken before the tick's publishing, so a
request arriving in between (more likely while an arm moves: a tick publishes more) used to get
a cloud stamped *before* it, which a client waiting for "a cloud newer than my request" never
accepts (issue 17: 2 of 60 wall-clock detects waited their full 30 s). Under sim time the
simulator's own clock is its last ``/clock``, never ahead of the tick's stamp, so nothing changes.
"""

from __future__ import annotations

import dataclasses
import queue
from concurrent.futures import Future
from typing import Any, Callable

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import CameraInfo, Image, PointCloud2, PointField
from std_srvs.srv import Trigger, TriggerResponse

from iropro_baxter.core.geometry import Pose
from iropro_baxter.core.perception.cloud import pack_xyzrgb

from .camera import CAMERA_LINK_TO_RGB, RGB_TO_OPTICAL, Frame, Intrinsics, KinectCamera, NoiseModel, mount_pose

CLOUD_TOPIC = "/camera/depth_registered/points"
RGB_TOPIC = "/camera/rgb/image_rect_color"
DEPTH_TOPIC = "/camera/depth_registered/image_raw"
RGB_INFO_TOPIC = "/camera/rgb/camera_info"
DEPTH_INFO_TOPIC = "/camera/depth_registered/camera_info"
RENDER_SERVICE = "/camera/render"
OPTICAL_FRAME = "camera_rgb_optical_frame"


def render_stamp(tick_stamp: rospy.Time, arrivals: list[rospy.Time]) -> rospy.Time:
    """The stamp of a render: the tick's, or the latest arrival of a request it answers if later."""
    return max([tick_stamp, *arrivals])


def _tf(parent: str, child: str, pose: Pose, stamp: rospy.Time) -> TransformStamped:
    t = TransformStamped()
    t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
    (t.transform.translation.x, t.transform.translation.y, t.transform.translation.z) = pose[0]
    r = t.transform.rotation
    r.x, r.y, r.z, r.w = pose[1]
    return t


class KinectBridge:
    """Publishes the emulated Kinect of a SimWorld (``world()`` gives the current one)."""

    def __init__(
        self,
        world: Callable[[], Any],
        rate: float,
        width: int,
        height: int,
        mount: tuple[float, float, float, float, float, float],
        noise: bool,
        seed: int,
    ) -> None:
        self._world = world
        self.camera = KinectCamera(mount, Intrinsics.kinect(width, height), NoiseModel(enabled=noise, seed=seed))
        self._period = 1.0 / rate if rate > 0 else 0.0
        self._next = 0.0
        self._jobs: queue.Queue[tuple[rospy.Time, Future]] = queue.Queue()
        P = rospy.Publisher
        self.pub_cloud = P(CLOUD_TOPIC, PointCloud2, queue_size=1)
        self.pub_rgb = P(RGB_TOPIC, Image, queue_size=1)
        self.pub_depth = P(DEPTH_TOPIC, Image, queue_size=1)
        self.pub_rgb_info = P(RGB_INFO_TOPIC, CameraInfo, queue_size=1, latch=True)
        self.pub_depth_info = P(DEPTH_INFO_TOPIC, CameraInfo, queue_size=1, latch=True)
        self._static = tf2_ros.StaticTransformBroadcaster()
        now = rospy.Time.now()
        self._static.sendTransform(
            [
                _tf("base", "camera_link", mount_pose(mount), now),
                _tf("camera_link", "camera_rgb_frame", CAMERA_LINK_TO_RGB, now),
                _tf("camera_rgb_frame", OPTICAL_FRAME, RGB_TO_OPTICAL, now),
            ]
        )
        self._srv = rospy.Service(RENDER_SERVICE, Trigger, self._on_render)

    def reseed(self, noise: bool, seed: int) -> None:
        """The noise model of a fresh scene (reset): the same seed gives the same depth noise
        whatever ran before (main thread, between ticks)."""
        self.camera = dataclasses.replace(self.camera, noise=NoiseModel(enabled=noise, seed=seed))

    def _on_render(self, _req: Any) -> TriggerResponse:
        fut: Future = Future()
        self._jobs.put((rospy.Time.now(), fut))  # arrival time: the render's stamp is not earlier
        try:
            stamp = fut.result(timeout=10.0)
        except Exception as e:
            return TriggerResponse(success=False, message=f"render failed: {e}")
        return TriggerResponse(success=True, message=f"published stamp {stamp.to_sec():.6f}")

    def _wanted(self) -> bool:
        return any(p.get_num_connections() > 0 for p in (self.pub_cloud, self.pub_rgb, self.pub_depth))

    def tick(self, sim_time: float, stamp: rospy.Time) -> None:
        """Main thread: render if requested, or if the periodic rate is due and anyone listens."""
        pending = self._pending()
        due = self._period > 0 and sim_time >= self._next and self._wanted()
        if not pending and not due:
            return
        if self._period > 0:
            self._next = sim_time + self._period
        self._render(pending, stamp)

    def serve_requests(self, stamp: rospy.Time) -> None:
        """Main thread, while the clock is held (``SimNode.wait_for_leases``): answer render
        requests at once, from the world as it stands at ``stamp``. Why: a client that holds the
        clock while it detects (``robot/sim_lease.py``) needs a cloud stamped at or after its
        request, and the world does not change while no tick runs; waiting for the next tick would
        wait for the hold to end."""
        pending = self._pending()
        if pending:
            self._render(pending, stamp)

    def _pending(self) -> list[tuple[rospy.Time, Future]]:
        pending: list[tuple[rospy.Time, Future]] = []
        while True:
            try:
                pending.append(self._jobs.get_nowait())
            except queue.Empty:
                return pending

    def _render(self, pending: list[tuple[rospy.Time, Future]], stamp: rospy.Time) -> None:
        stamp = render_stamp(stamp, [arrived for arrived, _ in pending])
        try:
            frame = self.camera.render(self._world())
            self.publish(frame, stamp)
        except Exception as e:
            rospy.logerr_throttle(5.0, f"baxter_sim kinect: render failed: {e}")
            for _, f in pending:
                f.set_exception(e)
            return
        for _, f in pending:
            f.set_result(stamp)

    def publish(self, frame: Frame, stamp: rospy.Time) -> None:
        k = self.camera.intrinsics
        data, fields, step = pack_xyzrgb(frame.xyz, frame.rgb)
        cloud = PointCloud2()
        cloud.header.stamp, cloud.header.frame_id = stamp, OPTICAL_FRAME
        cloud.height, cloud.width = k.height, k.width
        cloud.fields = [PointField(f.name, f.offset, f.datatype, f.count) for f in fields]
        cloud.is_bigendian, cloud.point_step, cloud.row_step = False, step, step * k.width
        cloud.data, cloud.is_dense = data, False
        self.pub_cloud.publish(cloud)
        img = Image(
            height=k.height, width=k.width, encoding="rgb8", is_bigendian=0, step=3 * k.width, data=frame.rgb.tobytes()
        )
        img.header = cloud.header
        self.pub_rgb.publish(img)
        mm = np.nan_to_num(frame.depth * 1000.0, nan=0.0).clip(0, 65535).astype("<u2")
        depth = Image(
            height=k.height, width=k.width, encoding="16UC1", is_bigendian=0, step=2 * k.width, data=mm.tobytes()
        )
        depth.header = cloud.header
        self.pub_depth.publish(depth)
        info = CameraInfo(
            height=k.height,
            width=k.width,
            distortion_model="plumb_bob",
            D=[0.0] * 5,
            K=k.K(),
            R=[1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0],
            P=k.P(),
        )
        info.header = cloud.header
        self.pub_rgb_info.publish(info)
        self.pub_depth_info.publish(info)
