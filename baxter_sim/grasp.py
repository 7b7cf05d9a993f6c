"""Physical side of Baxter's grippers: claw fingers and suction cup (the protocol lives elsewhere).

Why constraints: pybullet friction grasps slip under fast arm moves at a 200 Hz physics rate, so
once a grasp is *physically* established we weld the object to the gripper with a fixed
constraint at its current relative pose, and remove it on release. The weld is only created on
real contact: for the claw both finger tips must touch the same object while the fingers are
stalled short of their target (every object both tips squeeze is welded: a side grasp of a
pile pinches the one above as well); for suction the cup must touch the flat top face of an object
whose type has a flat top, with the cup roughly perpendicular to it.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from iropro_baxter.core import baxter as rm

from .gripper_protocol import FingerFeedback, SuctionFeedback  # the protocol reads exactly what physics reports
from .scene import ObjectType

FINGER_MAX_FORCE: float = 20.0  # N, URDF effort limit of the finger joints
FINGER_SPEED: float = 0.05  # m/s per finger (the real claw closes in ~0.4 s)
STALL_SPEED: float = 0.004  # m/s below which a blocked finger counts as stalled
STALL_TICKS: int = 3
RELEASE_TICKS: int = 8  # physics ticks the fingers open before an object held by them is let go
SEAL_COS: float = float(np.cos(np.radians(20.0)))  # cup axis within 20 deg of the face normal
VACUUM_SEALED: int = 230  # sensor reading with a good seal (SDK default threshold is 18)
VACUUM_LEAK: int = 4  # sucking in free air
VACUUM_RISE: int = 60  # sensor counts gained per tick while sealing


def _fix(pb: Any, parent: int, link: int, parent_pose: Any, body: int, max_force: float) -> int:
    """Fixed constraint keeping ``body`` at its current pose relative to ``parent``'s ``link``
    (-1: its base), whose pose is ``parent_pose``; at most ``max_force`` N."""
    opos, oorn = pb.getBasePositionAndOrientation(body)
    inv_p, inv_o = pb.invertTransform(parent_pose[0], parent_pose[1])
    rel_p, rel_o = pb.multiplyTransforms(inv_p, inv_o, opos, oorn)
    cid = pb.createConstraint(parent, link, body, -1, pb.JOINT_FIXED, [0, 0, 0], rel_p, [0, 0, 0], rel_o)
    pb.changeConstraint(cid, maxForce=max_force)
    return cid


def _weld(pb: Any, robot: int, link: int, body: int, max_force: float) -> int:
    """``body`` held by the robot's ``link`` (COM frames)."""
    return _fix(pb, robot, link, pb.getLinkState(robot, link, computeForwardKinematics=1)[:2], body, max_force)


def _stick(pb: Any, support: int, rider: int, max_force: float) -> int:
    """``rider`` held on ``support`` where it rests now, at most ``max_force`` N."""
    return _fix(pb, support, -1, pb.getBasePositionAndOrientation(support), rider, max_force)


def hold_riders(pb: Any, held: Sequence[int], objects: Sequence[int]) -> list[int]:
    """Static friction for objects resting on a held object (and on those, ...): returns constraints.

    Why: Bullet's friction does not hold a CUBE on a support that buzzes by a few hundredths of
    a millimetre, which a held object always does (the arm's position servo); a CUBE left on a
    carried pile walked off it within seconds, even with the arm still. Each rider is tied to
    what it rests on by a constraint no stronger than static friction can be (μ·g·the weight it
    and its own riders put on the contact), so a push or a steep tilt still slides it off.
    """
    supports, order, on = list(held), [], {}
    attached = set(held)
    while supports:
        s = supports.pop(0)
        for o in objects:
            if o in attached:
                continue
            if any(c[7][2] > 0.7 for c in pb.getContactPoints(bodyA=o, bodyB=s)):  # normal on s points up at o
                attached.add(o)
                on[o] = s
                order.append(o)
                supports.append(o)
    load = {o: pb.getDynamicsInfo(o, -1)[0] for o in order}
    for o in reversed(order):  # riders' weight adds to what they rest on
        if on[o] in load:
            load[on[o]] += load[o]
    cids = []
    for o in order:
        mu = pb.getDynamicsInfo(o, -1)[1] * pb.getDynamicsInfo(on[o], -1)[1]
        cids.append(_stick(pb, on[o], o, max(0.05, mu * 9.81 * load[o])))
    return cids


def _clamp(x: float, lo: float, hi: float) -> float:
    """``x`` within [lo, hi] as a float (np.clip on a scalar costs ~15 us, four times a tick)."""
    return min(max(float(x), lo), hi)


class Claw:
    """Electric gripper fingers: two prismatic joints driven together (r mimics l x -1)."""

    def __init__(
        self,
        pb: Any,
        robot: int,
        side: str,
        joints: tuple[int, int],
        tips: tuple[set[int], set[int]],
        palm: int,
        names: Mapping[int, str],
    ) -> None:
        self.pb, self.robot, self.side = pb, robot, side
        self.joints, self.tips, self.palm, self.names = joints, tips, palm, names
        self.target = rm.FINGER_TRAVEL  # start open
        self.force_pct = 30.0
        self.q: Sequence[float] = (rm.FINGER_TRAVEL, -rm.FINGER_TRAVEL)
        self.v: Sequence[float] = (0.0, 0.0)
        self.applied = 0.0
        self.contact: str | None = None
        self.grasped: str | None = None
        self._cid: int | None = None
        self._extra: list[int] = []  # welds of further objects pinched in the same squeeze, and riders
        self._both: set[int] = set()
        self._stall = 0
        self._letting_go = 0  # ticks left before the welds go, once the fingers open
        self._sent: tuple[float, float] | None = None  # (target, force %) the finger motors have
        self.apply()

    def apply(self) -> None:
        """Send the finger motors their target and force (again: after the physics step changed,
        pybullet's motor impulses depend on it; ``SimWorld.step``)."""
        # setJointMotorControl2, not the array form: only it takes a per-joint maxVelocity
        # (changeDynamics(maxJointVelocity) would cap the whole robot).
        self._sent = (self.target, self.force_pct)
        force = max(1.0, FINGER_MAX_FORCE * self.force_pct / 100.0)
        for j, target in zip(self.joints, (self.target, -self.target)):
            self.pb.setJointMotorControl2(
                self.robot,
                j,
                self.pb.POSITION_CONTROL,
                targetPosition=target,
                force=force,
                positionGain=0.3,
                velocityGain=1.0,
                maxVelocity=FINGER_SPEED,
            )

    def command(self, position_pct: float, force_pct: float) -> None:
        """Drive the fingers to ``position_pct`` (0 closed .. 100 open) with ``force_pct`` of max force."""
        target = _clamp(position_pct, 0.0, 100.0) / 100.0 * rm.FINGER_TRAVEL
        self.force_pct = _clamp(force_pct, 0.0, 100.0)
        if self._cid is not None and target > self.position + 0.0005 and not self._letting_go:
            # Opening lets go of the object, but not on this tick: while held, the fingers
            # squeeze into it a little, and removing the weld then would pop it out of the
            # grip (a few mm to cm, enough to topple a tower). The fingers back off first.
            self._letting_go = RELEASE_TICKS
        self.target = target
        if self._sent != (self.target, self.force_pct):  # the protocol repeats its request every tick
            self.apply()

    @property
    def position(self) -> float:
        """Mean finger opening (m, 0..FINGER_TRAVEL)."""
        return float(0.5 * (self.q[0] - self.q[1]))

    def release(self) -> None:
        self._letting_go = 0
        for cid in ([self._cid] if self._cid is not None else []) + self._extra:
            self.pb.removeConstraint(cid)
        self._cid, self.grasped, self._stall, self._extra = None, None, 0, []

    def _touching(self) -> tuple[str | None, bool]:
        """(object touched by both finger tips, else any touched object (or None); whether both touch it).

        One contact query per tick: the robot's contacts are few (the base no longer collides
        with the table and ground), and both answers come out of the same list.
        """
        touched: tuple[set[int], set[int]] = (set(), set())
        tips0, tips1, names = self.tips[0], self.tips[1], self.names
        for c in self.pb.getContactPoints(bodyA=self.robot):
            body = c[2]
            if body in names:
                link = c[3]
                if link in tips0:
                    touched[0].add(body)
                if link in tips1:
                    touched[1].add(body)
        both = touched[0] & touched[1]
        self._both = both
        if both:
            return names[min(both)], True
        anyone = touched[0] | touched[1]
        return (names[min(anyone)] if anyone else None), False

    def update(self, q: Sequence[float], v: Sequence[float], applied: float, bodies: Mapping[str, int]) -> None:
        """Post-physics bookkeeping for one tick: contact, stall detection and welding."""
        self.q, self.v, self.applied = q, v, applied
        if self._letting_go:
            self._letting_go -= 1
            if not self._letting_go:
                self.release()
            return
        if self._cid is not None:
            return
        position = 0.5 * (q[0] - q[1])
        # still closing while anything is left of the way to the target: an object only a few mm
        # wider than the closed claw (a ROOF's 4 cm side; closed is 3.6 cm) stalls the fingers
        # 2 mm from closed, they squeeze 1 mm into it, and a 1 mm margin here then never welded it
        closing = self.target < position - 0.0001
        if closing or position < rm.FINGER_TRAVEL - 0.001:
            self.contact, both = self._touching()
        else:
            self.contact, both = None, False
        slow = abs(v[0]) < STALL_SPEED and abs(v[1]) < STALL_SPEED
        self._stall = self._stall + 1 if (closing and slow and both) else 0
        if self._stall >= STALL_TICKS and self.contact is not None:
            self._cid = _weld(self.pb, self.robot, self.palm, bodies[self.contact], 200.0)
            self.grasped = self.contact
            # Long fingers closing on the side of a pile squeeze the object above too (same width):
            # a real squeeze holds both, so every object both tips touch is held with it.
            pinched = [b for b in sorted(self._both) if b != bodies[self.contact]]
            self._extra = [_weld(self.pb, self.robot, self.palm, b, 200.0) for b in pinched]
            self._extra += hold_riders(self.pb, [bodies[self.contact]] + pinched, list(bodies.values()))

    def feedback(self) -> FingerFeedback:
        pct = 100.0 * self.position / rm.FINGER_TRAVEL
        gripping = self.grasped is not None
        moving = not gripping and abs(self.target - self.position) > 0.0005 and max(abs(v) for v in self.v) > 1e-3
        force = _clamp(100.0 * abs(self.applied) / FINGER_MAX_FORCE, 0.0, 100.0)
        contact = self.grasped or self.contact
        return FingerFeedback(_clamp(pct, 0.0, 100.0), moving, contact, gripping, force)


class Suction:
    """Vacuum cup: seals only on the flat top face of a flat-topped object type, then welds it."""

    def __init__(
        self, pb: Any, robot: int, side: str, cup: int, names: Mapping[int, str], types: Mapping[str, ObjectType]
    ) -> None:
        self.pb, self.robot, self.side, self.cup = pb, robot, side, cup
        self.names, self.types = names, types
        self.on = False
        self.vacuum = 0
        self.attached: str | None = None
        self._cid: int | None = None

    def set(self, on: bool) -> None:
        """Start (True) or stop (False) sucking; stopping drops any attached object."""
        self.on = bool(on)
        if not self.on:
            if self._cid is not None:
                self.pb.removeConstraint(self._cid)
            self._cid, self.attached, self.vacuum = None, None, 0

    def _sealing_on(self) -> int | None:
        """Body id whose flat top the cup is pressed against squarely, if any."""
        cup_orn = self.pb.getLinkState(self.robot, self.cup)[5]  # link frame, not COM frame
        cup_axis = np.array(self.pb.getMatrixFromQuaternion(cup_orn)).reshape(3, 3)[:, 2]
        for c in self.pb.getContactPoints(bodyA=self.robot, linkIndexA=self.cup):
            body = c[2]
            if body not in self.names:
                continue
            typ = self.types[self.names[body]]
            if not typ.flat_top:
                continue
            pos, orn = self.pb.getBasePositionAndOrientation(body)
            rot = np.array(self.pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
            up = rot[:, 2]
            local = rot.T @ (np.array(c[6]) - np.array(pos))
            on_top = abs(local[2] - typ.dims[2] / 2) < 0.004
            if on_top and float(np.dot(cup_axis, -up)) > SEAL_COS:
                return body
        return None

    def update(self, bodies: Mapping[str, int]) -> None:
        """Per-tick vacuum: the object is attached on the first tick the cup seals on it, and the
        sensor then rises to the sealed value over a few ticks.

        Why attach at once: any reading above free air passes the SDK's default threshold (18 %,
        46 counts; the first sealed tick reads 64), so a client may take the object as held from
        that tick on. Attaching only at half the sealed value left one tick in which a seal that
        broke again (a cup resting a hair above the top face) read "vacuum" with nothing held: a
        demonstration then carried nothing (house-rebuild-from-posM seed 5)."""
        if not self.on:
            return
        if self._cid is not None:
            self.vacuum = min(VACUUM_SEALED, self.vacuum + VACUUM_RISE)
            return
        body = self._sealing_on()
        if body is None:
            self.vacuum = VACUUM_LEAK
            return
        self._cid = _weld(self.pb, self.robot, self.cup, body, 200.0)
        self.attached = self.names[body]
        self.vacuum = min(VACUUM_SEALED, VACUUM_LEAK + VACUUM_RISE)

    def feedback(self) -> SuctionFeedback:
        return SuctionFeedback(int(self.vacuum), self.attached)
