"""A rosbag of every demonstration, and its replay under a namespace.

Why: iRoPro logged what the user clicked; nothing recorded what the robot did while it was shown
an action, so a study could not be replayed or a strange keyframe explained. The Teacher (GUI,
Python API, ``iropro run``) starts a :class:`BagRecorder` recording after the detection before the
demonstration (O1) and closes it with the detection after (O2); the library keeps the bag's path
with the action (:mod:`iropro_baxter.core.library.recordings`). Written with Debian's
``python3-rosbag``; ``rosbag info`` and ``rosbag play`` read it.

Topics recorded (README "Recording every demonstration"): :data:`TOPICS` as the robot publishes
them, and the two detections as ``iropro_msgs/WorldState`` (landmarks and atoms) on
``/iropro/demonstration/before`` and ``/after``. :func:`replay` publishes a bag back under a
namespace (``/replay/robot/joint_states`` ...), so rviz or a GUI shows the demonstration while
the robot, which listens on ``/robot/...``, does not move.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import Any, Optional

import rosbag
import rospy
from baxter_core_msgs.msg import EndEffectorState, EndpointState
from sensor_msgs.msg import JointState
from visualization_msgs.msg import MarkerArray

from ..core.baxter import SIDES
from ..core.errors import IroproRobotError
from ..core.world import Perceived
from .perception import to_msg
from .sim_lease import held

#: topic → message type, recorded while a demonstration runs.
TOPICS: dict[str, Any] = {
    "/robot/joint_states": JointState,
    **{f"/robot/limb/{s}/endpoint_state": EndpointState for s in SIDES},
    **{f"/robot/end_effector/{s}_gripper/state": EndEffectorState for s in SIDES},
    "/iropro/landmark_markers": MarkerArray,  # perception's markers (latched: the latest detection's)
}
BEFORE, AFTER = "/iropro/demonstration/before", "/iropro/demonstration/after"
#: Namespace :func:`replay` publishes under by default.
REPLAY_NS = "/replay"


class RecordingError(IroproRobotError, RuntimeError):
    """A bag cannot be written or read; the message names the file and what to do."""


class BagRecording:
    """One open bag, fed by the subscribers until :meth:`finish` or :meth:`discard`."""

    def __init__(self, path: Path, before: Perceived, topics: dict[str, Any]) -> None:
        self.path = path
        self._lock = threading.Lock()
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            self._bag: Optional[rosbag.Bag] = rosbag.Bag(str(path), "w")
        except (OSError, rosbag.ROSBagException) as e:
            raise RecordingError(f"cannot write {path}: {e}") from None
        self._write(BEFORE, to_msg(before))
        # rospy shares one subscription per topic and process with the robot IO's own (Limb,
        # Gripper): so typed, never rospy.AnyMsg (the IO's callbacks would get undecoded
        # messages), and queue_size=None, which keeps the IO's queue_size=1 (a number here would
        # replace it for good: the IO would read a backlog instead of the latest state). Decoding
        # is shared; recording adds the bag write (~65 us of CPU per message). Like the IO, the
        # recording skips messages its process had no time for.
        self._subs = [
            rospy.Subscriber(topic, kind, self._on_message, callback_args=topic, queue_size=None)
            for topic, kind in topics.items()
        ]

    def _on_message(self, msg: Any, topic: str) -> None:
        self._write(topic, msg)

    def _write(self, topic: str, msg: Any) -> None:
        with self._lock:
            if self._bag is not None:
                self._bag.write(topic, msg, rospy.Time.now())

    def _close(self) -> None:
        for s in self._subs:
            s.unregister()
        with self._lock:
            bag, self._bag = self._bag, None
        if bag is not None:
            bag.close()

    @held
    def finish(self, after: Perceived) -> str:
        """Write O2, stop recording and close the bag; returns its path."""
        self._write(AFTER, to_msg(after))
        self._close()
        return str(self.path)

    def discard(self) -> None:
        self._close()
        self.path.unlink(missing_ok=True)


class BagRecorder:
    """The ROS implementation of :class:`iropro_baxter.core.ports.DemoRecorder` (needs ``rospy.init_node``)."""

    def __init__(self, topics: Optional[dict[str, Any]] = None) -> None:
        self.topics = dict(TOPICS if topics is None else topics)

    @held  # opening the bag and subscribing: no sim time need pass meanwhile
    def start(self, path: str, arm: str, before: Perceived) -> BagRecording:
        return BagRecording(Path(path), before, self.topics)


def bag_info(path: str | Path) -> dict[str, int]:
    """Topic → message count of a bag (what ``rosbag info`` lists)."""
    try:
        with rosbag.Bag(str(path)) as bag:
            return {t: i.message_count for t, i in bag.get_type_and_topic_info().topics.items()}
    except (OSError, rosbag.ROSBagException) as e:
        raise RecordingError(f"cannot read {path}: {e}") from None


def _restamp(msg: Any, now: rospy.Time) -> None:
    """Headers to the replay's time (rviz and robot_state_publisher drop stale stamps)."""
    if hasattr(msg, "header"):
        msg.header.stamp = now
    for m in getattr(msg, "markers", ()):
        m.header.stamp = now


def replay(
    path: str | Path,
    ns: str = REPLAY_NS,
    rate: float = 1.0,
    restamp: bool = True,
    wait_subscribers: float = 1.0,
) -> dict[str, int]:
    """Publish the bag at ``path`` with its original timing divided by ``rate``, each topic under
    ``ns`` (``/robot/joint_states`` → ``/replay/robot/joint_states``; ``ns="/"``: the original
    names, only for a master without a robot). Waits ``wait_subscribers`` s (wall clock) after
    advertising, so listeners connect before the first message. Returns topic → messages sent.
    Needs ``rospy.init_node``; timing is wall clock (a replay needs no simulator clock)."""
    if not rate > 0:
        raise RecordingError(f"rate must be more than 0, got {rate}")
    prefix = "/" + ns.strip("/") if ns.strip("/") else ""
    try:
        bag = rosbag.Bag(str(path))
    except (OSError, rosbag.ROSBagException) as e:
        raise RecordingError(f"cannot read {path}: {e}") from None
    sent: dict[str, int] = {}
    with bag:
        info = bag.get_type_and_topic_info().topics
        pubs = {}
        for topic in info:
            kind = _message_class(bag, topic)
            pubs[topic] = rospy.Publisher(prefix + topic, kind, queue_size=100, latch=topic in (BEFORE, AFTER))
        time.sleep(wait_subscribers)
        start_wall, start_bag = time.monotonic(), None
        for topic, msg, t in bag.read_messages():
            if rospy.is_shutdown():
                break
            start_bag = t.to_sec() if start_bag is None else start_bag
            delay = start_wall + (t.to_sec() - start_bag) / rate - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            if restamp:
                _restamp(msg, rospy.Time.now())
            pubs[topic].publish(msg)
            sent[topic] = sent.get(topic, 0) + 1
    time.sleep(0.2)  # let the last messages leave before the node goes down
    return sent


def _message_class(bag: rosbag.Bag, topic: str) -> Any:
    """The message class a bag's connection for ``topic`` carries (generated from the bag's own
    definition when this machine lacks the package)."""
    for _, msg, _ in bag.read_messages(topics=[topic]):
        return type(msg)
    raise RecordingError(f"{topic} has no messages")


__all__ = [
    "BagRecorder",
    "BagRecording",
    "RecordingError",
    "TOPICS",
    "BEFORE",
    "AFTER",
    "REPLAY_NS",
    "bag_info",
    "replay",
]
