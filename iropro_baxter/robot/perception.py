"""Client side of perception: ``detect_world()`` and WorldState ↔ :class:`Perceived` conversion.

Why conversions live here: the perception node and every client (teaching, planning, GUI) need
the same mapping between the ROS messages and the core types, and the core has no rospy.
"""

from __future__ import annotations

from typing import Any, Optional

import rospy
from geometry_msgs.msg import Point, Pose, Quaternion, Vector3
from iropro_msgs.msg import Atom as AtomMsg
from iropro_msgs.msg import Landmark as LandmarkMsg
from iropro_msgs.msg import WorldState
from iropro_msgs.srv import DetectWorld

from ..core.baxter import build_urdf
from ..core.errors import IroproPerceptionError
from ..core.perception.occlusion import ArmView
from ..core.perception.robot_body import RobotBody
from ..core.world import Atom, Landmark, Perceived, State

DETECT_SERVICE = "/iropro/detect"


class PerceptionFailed(IroproPerceptionError, RuntimeError):
    """The detect service answered with an error (its message says why)."""


def landmark_to_msg(lm: Landmark) -> LandmarkMsg:
    return LandmarkMsg(
        name=lm.name,
        type=lm.type,
        pose=Pose(position=Point(*lm.position), orientation=Quaternion(*lm.orientation)),
        dims=Vector3(*lm.dims),
    )


def landmark_from_msg(m: Any) -> Landmark:
    p, q, d = m.pose.position, m.pose.orientation, m.dims
    return Landmark(m.name, m.type, (p.x, p.y, p.z), (q.x, q.y, q.z, q.w), (d.x, d.y, d.z))


def to_msg(p: Perceived, frame_id: str = "base") -> WorldState:
    """A :class:`Perceived` as a WorldState message (atoms sorted, so equal states give equal messages)."""
    msg = WorldState()
    msg.header.stamp, msg.header.frame_id = rospy.Time.from_sec(p.stamp), frame_id
    names = sorted(p.state.objects)
    msg.object_names, msg.object_types = names, [p.state.objects[n] for n in names]
    msg.atoms = [AtomMsg(predicate=a.predicate, args=list(a.args)) for a in sorted(p.state.atoms)]
    msg.landmarks = [landmark_to_msg(p.landmarks[n]) for n in sorted(p.landmarks)]
    return msg


def from_msg(msg: Any) -> Perceived:
    state = State(
        dict(zip(msg.object_names, msg.object_types)), frozenset(Atom(a.predicate, tuple(a.args)) for a in msg.atoms)
    )
    lms = {m.name: landmark_from_msg(m) for m in msg.landmarks}
    return Perceived(state, lms, msg.header.stamp.to_sec())


def detect_world(
    timeout: float = 10.0, allow_cached: bool = False, forget_names: bool = False, service: str = DETECT_SERVICE
) -> Perceived:
    """Ask the perception node for a fresh world state; raises :class:`PerceptionFailed` with its reason."""
    try:
        rospy.wait_for_service(service, timeout=timeout)
    except rospy.ROSException as e:
        raise PerceptionFailed(
            f"{service} is not available after {timeout:.1f} s: is perception.launch running?"
        ) from e
    resp = rospy.ServiceProxy(service, DetectWorld)(
        timeout=timeout, allow_cached=allow_cached, forget_names=forget_names
    )
    if not resp.success:
        raise PerceptionFailed(f"{service}: {resp.message}")
    return from_msg(resp.state)


#: The cloud's frame of an openni Kinect (and of baxter_sim's): the camera's optical centre.
CAMERA_FRAME = "camera_rgb_optical_frame"


def arm_view(
    frame: str = CAMERA_FRAME, target: str = "base", timeout: float = 2.0, urdf: Optional[str] = None
) -> ArmView:
    """The camera's position (its TF ``target`` → ``frame``) and the arms' model (``urdf``, else
    ``/robot_description``, else the product URDF) for the clear-view world's occlusion rule.

    Raises :class:`PerceptionFailed` naming the frame when its TF does not come within
    ``timeout`` (wall clock: a stopped sim clock must not hang it).
    """
    import time

    import tf2_ros

    buf = tf2_ros.Buffer(cache_time=rospy.Duration(10.0))
    listener = tf2_ros.TransformListener(buf)
    deadline = time.monotonic() + timeout
    try:
        while not buf.can_transform(target, frame, rospy.Time(0)):
            if time.monotonic() > deadline:
                raise PerceptionFailed(
                    f"no TF from {target!r} to the camera frame {frame!r} within {timeout:.1f} s: is the camera's "
                    "TF published (sim.launch kinect:=true, or the Kinect's static transform)?"
                )
            time.sleep(0.02)
        p = buf.lookup_transform(target, frame, rospy.Time(0)).transform.translation
    finally:
        listener.unregister()
    text = urdf if urdf is not None else rospy.get_param("/robot_description", "") or build_urdf()
    return ArmView(RobotBody.from_urdf(str(text)), (p.x, p.y, p.z))
