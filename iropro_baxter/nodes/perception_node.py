"""Perception node: any PointCloud2 + /tf → typed landmarks, world state, rviz markers.

Why a fresh cloud per request: action conditions are the states just before and after a
demonstration, so a cloud taken before the request would describe the wrong moment. ``detect``
records the request time, asks the emulator to render now (``~trigger_service``, optional: a real
Kinect streams at 30 Hz anyway), waits for a cloud stamped after the request, looks up the
camera → base transform at the cloud's stamp and runs the pure core. Every failure is a
``success: false`` answer whose message says what is wrong, never a crash.

Bounds (issue 17, numbers in :mod:`iropro_baxter.core.perception.bounds`): the request time
and deadline are taken on arrival, before the request queues behind another one, and the reply
comes within the request's ``timeout`` (0 = ``~timeout``; capped at 30 s; NaN or negative is
refused). Concurrent requests are served one at a time; one that finds the cloud the previous
request already processed gets that answer without processing it again. A cloud stamped more
than ``~future_tolerance`` (0.5 s) ahead of this node's clock is refused on arrival and the
reason logged (it would be "newer" than every later request). The render request is repeated
every second until a fresh cloud comes, so one lost or early-stamped render costs a second.

Self-filter: the robot's own arms are removed from every cloud before segmentation
(:mod:`iropro_baxter.core.perception.self_filter`): the node follows ``/robot/joint_states``
(every name it has seen, so the real robot's separate claw messages count too) and poses the
arms' URDF solids (``/robot_description``, else the product URDF) at the joints of the sample
nearest the cloud's stamp. ``/tf`` of the arm links is not used: only robot_state_publisher
provides it and ``iropro run`` starts none. No joint states at all (a recorded cloud, no robot):
no self-filter, logged once. ``~self_filter`` (true) turns it off.

Params: ``~cloud_topic`` (/camera/depth_registered/points), ``~target_frame`` (base),
``~trigger_service`` (/camera/render, '' = none), ``~timeout`` (5 s), ``~future_tolerance`` (0.5 s),
``~config`` (YAML file of :class:`PerceptionConfig` fields, '' = defaults). Topics: ``/iropro/landmarks`` (Landmarks,
latched), ``/iropro/landmark_markers`` (MarkerArray). Services: ``/iropro/detect`` (DetectWorld),
``/iropro/perception/reload`` (std_srvs/Trigger: read ``~config`` again and start afresh, no object
names or cloud remembered; for a changed table set-up, and for ``iropro run``, which reuses one
perception node for a sequence of scenarios).
"""

from __future__ import annotations

import bisect
import collections
import sys
import threading
import time
from pathlib import Path
from typing import Any

import rospy
import tf2_ros
import yaml
from iropro_msgs.msg import Landmarks
from iropro_msgs.srv import DetectWorld, DetectWorldResponse
from sensor_msgs.msg import JointState, PointCloud2
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from ..core.baxter import build_urdf
from ..core.perception import (
    FUTURE_TOLERANCE_S,
    Perceiver,
    PerceptionConfig,
    PerceptionError,
    future_reason,
    request_timeout,
)
from ..core.perception.robot_body import RobotBody, Shape
from ..core.world import Perceived
from ..robot.perception import DETECT_SERVICE, landmark_to_msg, to_msg
from ..robot.sim_lease import clock_held, hold_sim_lease

#: Service that re-reads ``~config`` and forgets every name and cloud (PerceptionNode.reload).
RELOAD_SERVICE = "/iropro/perception/reload"
#: s between repeated render requests while no fresh cloud has come.
RERENDER_S = 1.0
#: s of joint-state history kept to pose the arms at a cloud's stamp.
JOINT_HISTORY_S = 2.0
JOINT_STATES = "/robot/joint_states"
COLOURS = {"position": (1.0, 1.0, 1.0, 0.6), "unknown": (0.6, 0.6, 0.6, 0.6)}


class PerceptionNode:
    def __init__(self) -> None:
        self.target = rospy.get_param("~target_frame", "base")
        self.timeout = request_timeout(rospy.get_param("~timeout", 5.0), 5.0, "~timeout")
        self.future_tolerance = float(rospy.get_param("~future_tolerance", FUTURE_TOLERANCE_S))
        self.trigger = rospy.get_param("~trigger_service", "/camera/render")
        self.perceiver = self._perceiver()
        self.body: RobotBody | None = None
        if rospy.get_param("~self_filter", True):
            self.body = RobotBody.from_urdf(rospy.get_param("/robot_description", "") or build_urdf())
            rospy.Subscriber(JOINT_STATES, JointState, self._on_joints, queue_size=50)
        self._jlock = threading.Lock()
        self._joints: dict[str, float] = {}  # every joint name seen, its latest position
        self._history: collections.deque[tuple[float, dict[str, float]]] = collections.deque()
        self._warned_joints = False
        self._waited, self._timing = 0.0, ""  # the last detection's wait and stage times (log)
        self.tf = tf2_ros.Buffer(cache_time=rospy.Duration(30.0))
        self._tfl = tf2_ros.TransformListener(self.tf)
        self._cond = threading.Condition()
        self._cloud: Any = None
        self._busy = threading.Lock()
        self._rejected = ""  # why the last refused cloud was refused (for the timeout message)
        self._last: tuple[Any, Perceived] | None = None  # the last cloud processed and its result
        rospy.Subscriber(
            rospy.get_param("~cloud_topic", "/camera/depth_registered/points"),
            PointCloud2,
            self._on_cloud,
            queue_size=1,
            buff_size=2**25,
        )
        self.pub_lm = rospy.Publisher("/iropro/landmarks", Landmarks, queue_size=1, latch=True)
        self.pub_markers = rospy.Publisher("/iropro/landmark_markers", MarkerArray, queue_size=1, latch=True)
        rospy.Service(DETECT_SERVICE, DetectWorld, self._on_detect)
        rospy.Service(RELOAD_SERVICE, Trigger, self._on_reload)
        rospy.loginfo(f"perception: serving {DETECT_SERVICE} (target frame {self.target})")

    def _perceiver(self) -> Perceiver:
        """A fresh :class:`Perceiver` from ``~config`` (ValueError/OSError name what is wrong)."""
        path = rospy.get_param("~config", "")
        cfg = PerceptionConfig.from_dict(yaml.safe_load(Path(path).read_text()) if path else None)
        return Perceiver(cfg, self.target)

    def _on_reload(self, _req: Any) -> Any:
        """``~config`` read again; the names, the last cloud and its answer forgotten (a refused
        config leaves everything as it was)."""
        from std_srvs.srv import TriggerResponse

        try:
            perceiver = self._perceiver()
        except Exception as e:  # a bad file: say why, keep serving the old config
            return TriggerResponse(success=False, message=f"config not reloaded: {type(e).__name__}: {e}")
        with self._busy:
            with self._cond:
                self.perceiver, self._cloud, self._last, self._rejected = perceiver, None, None, ""
        path = rospy.get_param("~config", "") or "defaults"
        rospy.loginfo(f"perception: reloaded ({path}); no names or clouds remembered")
        return TriggerResponse(success=True, message=f"perception reloaded from {path}")

    def _on_joints(self, msg: Any) -> None:
        """Merge a joint-state message (any subset of names) and keep a stamped copy."""
        t = msg.header.stamp.to_sec()
        with self._jlock:
            self._joints.update(zip(msg.name, (float(v) for v in msg.position)))
            while self._history and (self._history[0][0] < t - JOINT_HISTORY_S or self._history[-1][0] > t):
                self._history.popleft()  # old, or a clock that jumped back (a reset)
            self._history.append((t, dict(self._joints)))

    def robot_at(self, stamp: float) -> list[Shape]:
        """The arms' solids at the joint sample nearest ``stamp`` (none known: no filter)."""
        if self.body is None:
            return []
        with self._jlock:
            if not self._history:
                joints = None
            else:
                times = [h[0] for h in self._history]
                i = bisect.bisect_left(times, stamp)
                near = min((k for k in (i - 1, i) if 0 <= k < len(times)), key=lambda k: abs(times[k] - stamp))
                joints = self._history[near][1]
        if joints is None:
            if not self._warned_joints:
                rospy.logwarn(f"perception: no {JOINT_STATES} yet: the robot's own points are not filtered")
                self._warned_joints = True
            return []
        return self.body.shapes(joints)

    def _on_cloud(self, msg: Any) -> None:
        reason = future_reason(msg.header.stamp.to_sec(), rospy.Time.now().to_sec(), self.future_tolerance)
        if reason is not None:
            text = f"point cloud refused: {reason}"
            rospy.logwarn_throttle(5.0, f"perception: {text}")
            with self._cond:
                self._rejected = text
            return
        with self._cond:
            self._cloud = msg
            self._cond.notify_all()

    def _fresh(self, after: rospy.Time | None) -> Any:
        """The latest cloud if it is newer than ``after`` (caller holds ``_cond``), else None."""
        c = self._cloud
        return c if c is not None and (after is None or c.header.stamp >= after) else None

    def _wait_cloud(self, after: rospy.Time | None, deadline: float, timeout: float) -> Any:
        with self._cond:
            while True:
                c = self._fresh(after)
                if c is not None:
                    return c
                left = deadline - time.monotonic()
                if left <= 0:
                    c = self._cloud
                    have = "none yet" if c is None else f"last stamped {c.header.stamp.to_sec():.3f}"
                    why = f"; the last {self._rejected}" if self._rejected else ""
                    raise PerceptionError(
                        f"no point cloud newer than the request within {timeout:.1f} s ({have}"
                        f"{why}); is the camera publishing on the cloud topic?"
                    )
                self._cond.wait(min(left, 0.05))

    def _request_render(self, after: rospy.Time, deadline: float) -> None:
        """Ask the emulator to render until a cloud newer than ``after`` came or ``deadline`` passed."""
        if not self.trigger:
            return
        while time.monotonic() < deadline:
            try:  # wall clock; a dead camera node ends it
                rospy.wait_for_service(self.trigger, timeout=max(0.01, min(self.timeout, deadline - time.monotonic())))
                rospy.ServiceProxy(self.trigger, Trigger)()
            except (rospy.ServiceException, rospy.ROSException):
                return  # a real Kinect has no such service: its stream is fresh anyway
            until = min(deadline, time.monotonic() + RERENDER_S)
            with self._cond:
                while self._fresh(after) is None and time.monotonic() < until:
                    self._cond.wait(min(0.05, max(0.0, until - time.monotonic())))
                if self._fresh(after) is not None:
                    return

    def _lookup(self, frame: str, stamp: rospy.Time, wait: float) -> Any:
        """``lookup_transform`` polled on the wall clock: tf2's own timeout sleeps in ROS time,
        which never ends when the simulator's /clock stops (crash, kill -9)."""
        deadline = time.monotonic() + wait
        while not self.tf.can_transform(self.target, frame, stamp) and time.monotonic() < deadline:
            time.sleep(0.01)
        return self.tf.lookup_transform(self.target, frame, stamp)

    def _transform(self, frame: str, stamp: rospy.Time, deadline: float) -> dict:
        if frame == self.target:
            return {}
        wait = min(0.5, max(0.05, deadline - time.monotonic()) / 2)
        try:
            t = self._lookup(frame, stamp, wait)
        except tf2_ros.ExtrapolationException:
            try:
                t = self._lookup(frame, rospy.Time(0), wait)
            except tf2_ros.TransformException:
                return {}
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.TransformException):
            return {}  # the core names the unknown frame
        p, q = t.transform.translation, t.transform.rotation
        return {frame: ((p.x, p.y, p.z), (q.x, q.y, q.z, q.w))}

    def detect(self, after: rospy.Time | None, deadline: float, timeout: float, forget: bool) -> Perceived:
        """The world in the first cloud stamped at or after ``after`` (None: the latest), by ``deadline``.

        Caller holds ``_busy``. A cloud the previous detection already processed gives its
        result again (the same names, no work) unless names are to be forgotten.
        """
        t0 = time.monotonic()
        cloud = self._wait_cloud(after, deadline, timeout)
        self._waited = time.monotonic() - t0
        if forget:
            self.perceiver.forget()
        elif self._last is not None and self._last[0] is cloud:
            self._timing = f"waited {self._waited:.3f} s; the previous request's cloud, its answer again"
            return self._last[1]
        frame = cloud.header.frame_id.lstrip("/")
        stamp = cloud.header.stamp
        t1 = time.monotonic()
        robot = self.robot_at(stamp.to_sec())
        with clock_held():  # pure computation on a cloud in hand: the simulator need not run meanwhile
            p = self.perceiver.detect(cloud, self._transform(frame, stamp, deadline), stamp.to_sec(), deadline, robot)
        t = self.perceiver.timings
        self._timing = (
            f"waited {self._waited:.3f} s for a cloud stamped after the request, pipeline {time.monotonic() - t1:.3f} s "
            f"(unpack {t.unpack:.3f}, segmentation {t.segmentation:.3f} incl. self-filter {t.self_filter:.3f} "
            f"removing {t.self_points} points, inference {t.inference:.3f})"
        )
        self._last = (cloud, p)
        return p

    def _on_detect(self, req: Any) -> DetectWorldResponse:
        arrival = rospy.Time.now()  # on arrival, before waiting for another request: "newer than" this
        start = time.monotonic()
        try:
            timeout = request_timeout(req.timeout, self.timeout)
        except PerceptionError as e:
            return DetectWorldResponse(success=False, message=str(e))
        deadline = start + timeout
        after = None if req.allow_cached else arrival
        if after is not None or self._cloud is None:  # no cloud at all yet (or since a reload): render one
            threading.Thread(target=self._request_render, args=(arrival, deadline), daemon=True).start()
        if not self._busy.acquire(timeout=max(0.0, deadline - time.monotonic())):
            return DetectWorldResponse(
                success=False,
                message=(
                    f"perception is busy: earlier requests were still being served after this one's {timeout:.1f} s "
                    "timeout; retry, or give a longer timeout"
                ),
            )
        try:
            p = self.detect(after, deadline, timeout, req.forget_names)
        except PerceptionError as e:
            return DetectWorldResponse(success=False, message=str(e))
        except Exception as e:  # never crash the service: report
            rospy.logerr(f"perception: {type(e).__name__}: {e}")
            return DetectWorldResponse(success=False, message=f"perception failed: {type(e).__name__}: {e}")
        finally:
            self._busy.release()
        msg = to_msg(p, self.target)
        self.publish(p, msg.header)
        rospy.loginfo(f"perception: detect answered in {time.monotonic() - start:.3f} s: {self._timing}")
        n = sum(1 for lm in p.landmarks.values() if lm.type != "position")
        return DetectWorldResponse(success=True, message=f"{n} object(s)", state=msg)

    def publish(self, p: Perceived, header: Any) -> None:
        lms = [landmark_to_msg(p.landmarks[n]) for n in sorted(p.landmarks)]
        self.pub_lm.publish(Landmarks(header=header, landmarks=lms))
        arr = MarkerArray(markers=[Marker(header=header, ns="iropro_landmarks", action=Marker.DELETEALL)])
        for i, lm in enumerate(lms):
            r, g, b, a = COLOURS.get(lm.type, (0.1, 0.8, 0.2, 0.5))
            m = Marker(
                header=header,
                ns="iropro_landmarks",
                id=2 * i + 1,
                type=Marker.CUBE,
                action=Marker.ADD,
                pose=lm.pose,
                scale=lm.dims,
            )
            m.color.r, m.color.g, m.color.b, m.color.a = r, g, b, a
            t = Marker(
                header=header,
                ns="iropro_landmarks",
                id=2 * i + 2,
                type=Marker.TEXT_VIEW_FACING,
                action=Marker.ADD,
                pose=lm.pose,
                text=f"{lm.name} ({lm.type})",
            )
            t.pose.position.z += 0.05
            t.scale.z, t.color.r, t.color.g, t.color.b, t.color.a = 0.02, 1.0, 1.0, 1.0, 1.0
            arr.markers += [m, t]
        self.pub_markers.publish(arr)


def main(argv: list[str] | None = None) -> None:
    rospy.init_node("perception", argv=argv if argv is not None else sys.argv)
    try:
        PerceptionNode()
    except PerceptionError as e:
        rospy.logfatal(f"perception: {e}")
        sys.exit(2)
    hold_sim_lease()  # sim time: the simulator waits for this node's clock (robot/sim_lease.py)
    rospy.spin()
