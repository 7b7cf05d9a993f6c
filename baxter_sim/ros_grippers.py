"""Gripper topics of the simulator: ``/robot/end_effector/<side>_gripper/{state,properties,command}``.

The protocol (ids, echo of sender/sequence, de-duplication, calibration, JSON suction state)
lives in :mod:`baxter_sim.gripper_protocol`; the physics (fingers, vacuum, grasp constraints) in
the world. This module only moves data between them and ROS, on the main thread.

Commands are handled in the main loop, so one that cannot be handled must not end it: each is
applied under a guard (as joint commands are), the reason is logged to ``/rosout`` and the
command is dropped. At most :data:`MAX_QUEUED` commands wait between two ticks; more are
dropped and counted (a flood must not grow memory while the loop is busy).
"""

from __future__ import annotations

import collections
from typing import Any

import rospy
from baxter_core_msgs.msg import EndEffectorCommand, EndEffectorProperties, EndEffectorState

from iropro_baxter.core.baxter import SIDES

from . import gripper_protocol as gp
from .ros_bridge import OnChange

#: Commands (both grippers) kept between two ticks; the SDK sends at most 100 per second.
MAX_QUEUED = 200


def make_protocol(kind: str) -> Any:
    """Protocol object for a gripper kind (``electric``, ``suction`` or ``none``)."""
    if kind == "electric":
        return gp.ElectricGripperProtocol()
    if kind == "suction":
        return gp.SuctionGripperProtocol()
    return gp.NoGripperProtocol()


class GripperBridge:
    """Both grippers: queue commands from ROS, run the protocol each tick, drive the physics."""

    def __init__(self, world: Any, kinds: dict[str, str], sync_publish: bool = False) -> None:
        self.world = world
        self.kinds = dict(kinds)
        self.protocols = {s: make_protocol(self.kinds[s]) for s in SIDES}
        self._inbox: collections.deque[tuple[str, EndEffectorCommand]] = collections.deque()
        ns = {s: f"/robot/end_effector/{s}_gripper" for s in SIDES}
        self.pub_state = {
            s: rospy.Publisher(
                f"{ns[s]}/state", EndEffectorState, queue_size=None if sync_publish else 10, tcp_nodelay=True
            )
            for s in SIDES
        }
        self.pub_props = {
            s: rospy.Publisher(f"{ns[s]}/properties", EndEffectorProperties, queue_size=1, latch=True) for s in SIDES
        }
        self._gates = {s: OnChange() for s in SIDES}
        self._dropped = 0
        for s in SIDES:
            rospy.Subscriber(
                f"{ns[s]}/command",
                EndEffectorCommand,
                lambda m, side=s: self._receive(side, m),
                queue_size=20,
                tcp_nodelay=True,
            )
        self._props_sent = False
        self._claw_target: dict[str, float] = {}  # the last finger target sent to each claw (%)

    def _receive(self, side: str, msg: EndEffectorCommand) -> None:
        """Subscriber callback (rospy's thread): queue for the main loop, bounded."""
        if len(self._inbox) >= MAX_QUEUED:
            self._dropped += 1
            return
        self._inbox.append((side, msg))

    def reset(self, world: Any) -> None:
        """Fresh protocols for a fresh world (scene reset)."""
        self.world = world
        self.protocols = {s: make_protocol(self.kinds[s]) for s in SIDES}
        self._claw_target.clear()
        self._inbox.clear()
        self._props_sent = False

    def apply_commands(self, now: float) -> None:
        """Hand every queued command to its protocol; never raises (main thread only)."""
        if self._dropped:
            dropped, self._dropped = self._dropped, 0
            rospy.logwarn_throttle(
                1.0,
                f"baxter_sim: dropped {dropped} gripper command(s): more than {MAX_QUEUED} "
                "arrived within one tick; send at most 100 per second",
            )
        while self._inbox:
            side, m = self._inbox.popleft()
            try:
                cmd = gp.GripperCommand(
                    id=int(m.id),
                    command=str(m.command),
                    args=str(m.args),
                    sender=str(m.sender),
                    sequence=int(m.sequence),
                )
                self.protocols[side].handle(cmd, now)
            except Exception as e:  # a bad message must never stop the simulator
                rospy.logerr_throttle_identical(
                    1.0, f"baxter_sim: {side} gripper: dropped a command ({type(e).__name__}: {gp.shown(str(e))})"
                )
            # Each distinct reason is logged (a second bad command in the same second was silent
            # with a plain throttle); identical repeats, as the SDK re-sends, once per second.
            for note in self.protocols[side].drain_log():
                rospy.logwarn_throttle_identical(1.0, f"baxter_sim: {side} gripper: {note}")

    def step(self, now: float) -> None:
        """Run each protocol on physics feedback and send its request to the physics."""
        for side in SIDES:
            kind = self.kinds[side]
            proto = self.protocols[side]
            if kind == "electric":
                req = proto.update(now, self.world.finger_feedback(side))
                if req is not None:
                    self._note_claw(side, req.position_pct)
                    self.world.set_fingers(side, req.position_pct, req.force_pct)
            elif kind == "suction":
                req = proto.update(now, self.world.suction_feedback(side))
                if req is not None:
                    self.world.set_suction(side, req.on)
            else:
                proto.update(now, None)

    def _note_claw(self, side: str, target: float) -> None:
        """Log where a claw is told to close or open, and what it holds and touches then: one line
        per command, so a grasp that missed or a CUBE that stayed with an opened claw can be told
        apart in the simulator's log (the protocol repeats its request every tick: only changes)."""
        last = self._claw_target.get(side)
        self._claw_target[side] = target
        if last is None or abs(target - last) < 10.0:
            return
        p = self.world.endpoint_state(side).position
        fb = self.world.finger_feedback(side)
        rospy.loginfo(
            f"baxter_sim: {side} claw {'closes' if target < last else 'opens'} at endpoint "
            f"({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}), fingers {fb.position_pct:.0f}% open, "
            f"holding {self.world.grasped(side) or 'nothing'}, touching {fb.contact_object or 'nothing'}"
        )

    def publish(self, now: float, stamp: rospy.Time, force: bool = False) -> None:
        """Each gripper's state when it changed or every ``UNCHANGED_PERIOD`` (``OnChange``;
        position and force count as changed from 0.05 %, physics jitters below that)."""
        for side in SIDES:
            if not self.pub_state[side].get_num_connections():
                continue
            f = dict(self.protocols[side].state_fields(now))
            content = tuple(
                (k, round(v, 1) if k in ("position", "force") else v) for k, v in f.items() if k != "timestamp"
            )
            if not self._gates[side].due(content, now, force):
                continue
            f["timestamp"] = stamp
            self.pub_state[side].publish(EndEffectorState(**f))
        if not self._props_sent:
            for side in SIDES:
                self.pub_props[side].publish(EndEffectorProperties(**self.protocols[side].properties_fields()))
            self._props_sent = True
