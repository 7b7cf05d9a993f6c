"""``/robot/limb/<side>/collision_avoidance_state`` and ``.../suppress_collision_avoidance`` of the simulator.

Publishes, every tick (100 Hz, like the other state topics) and only while someone subscribes,
a ``baxter_core_msgs/CollisionAvoidanceState`` per arm from :mod:`baxter_sim.collision_avoidance`:
``other_arm`` and the robot parts the arm touches (``torso``, ``head``, ``<other>_arm``), stamped
like ``/robot/joint_states``. ``suppress_collision_avoidance`` (std_msgs/Empty) is accepted as on
the robot, where each message switches the field off for a short while (``tuck_arms.py`` sends
it at 20 Hz): the simulator has no field to switch off, so it only logs when an arm's
suppression starts and ends, and the state keeps reporting contacts (``tuck_arms.py`` needs them
while suppressing, to disable the robot once tucked).

Threading: the subscriber only records the wall time of the last message; everything else runs
on the node's main thread (``SimNode.tick``).
"""

from __future__ import annotations

import time
from typing import Any, Callable

import rospy
from baxter_core_msgs.msg import CollisionAvoidanceState
from std_msgs.msg import Empty

from iropro_baxter.core.baxter import SIDES

from .collision_avoidance import CollisionZones

#: wall s a suppression lasts after its last message (the robot's is of this order: clients re-send at > 5 Hz)
SUPPRESS_HOLD = 0.2


class CollisionAvoidanceBridge:
    """Collision-avoidance topics of both arms for the world that ``world()`` returns."""

    def __init__(self, world: Callable[[], Any], sync_publish: bool = False) -> None:
        self._world = world
        self._zones: CollisionZones | None = None
        self._zones_of: Any = None
        q = None if sync_publish else 10
        self._pubs = {
            s: rospy.Publisher(f"/robot/limb/{s}/collision_avoidance_state", CollisionAvoidanceState, queue_size=q)
            for s in SIDES
        }
        self._suppressed_at = {s: -1.0 for s in SIDES}
        self._logged = {s: False for s in SIDES}
        for s in SIDES:
            rospy.Subscriber(
                f"/robot/limb/{s}/suppress_collision_avoidance", Empty, lambda _m, side=s: self._on_suppress(side)
            )

    def _on_suppress(self, side: str) -> None:
        self._suppressed_at[side] = time.monotonic()

    def suppressed(self, side: str) -> bool:
        """Whether ``side``'s avoidance is suppressed now (a message within the last 0.2 s of wall clock)."""
        return time.monotonic() - self._suppressed_at[side] <= SUPPRESS_HOLD

    def _zones_now(self) -> CollisionZones:
        world = self._world()
        if self._zones is None or self._zones_of is not world:  # a scene reset builds a new world
            self._zones = CollisionZones(world.pb, world.robot, world.link_index)
            self._zones_of = world
        return self._zones

    def tick(self, stamp: rospy.Time) -> None:
        """Publish both arms' states (main thread, after the physics step)."""
        for s in SIDES:
            on = self.suppressed(s)
            if on != self._logged[s]:
                self._logged[s] = on
                rospy.loginfo(
                    f"baxter_sim: {s} collision avoidance {'suppressed' if on else 'back on'} "
                    "(the simulator has no avoidance field: contacts are still reported)"
                )
        if not any(p.get_num_connections() for p in self._pubs.values()):
            return
        for side, (other_arm, names) in self._zones_now().state().items():
            msg = CollisionAvoidanceState(other_arm=other_arm, collision_object=names)
            msg.header.stamp = stamp
            msg.header.frame_id = "base"
            self._pubs[side].publish(msg)
