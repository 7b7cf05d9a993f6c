"""Collision checking of one arm's joints against the planning scene, on a private pybullet client.

Why pybullet (not python-fcl/coal): the simulator and the GUI already load Baxter's URDF into
pybullet, so the checker sees exactly the collision geometry they use (the same
:func:`~iropro_baxter.core.baxter.build_urdf` text), and its broadphase answers "which pairs are
near" for all links in one call. Its own DIRECT client: checking resets joints, which must never
touch the live simulation or another thread's client.

What is checked, for the moving arm at ``q`` (the other arm stays at the scene's joints):

* every moving link and every object attached to that arm against the table and the objects,
  with a safety ``margin`` (1 cm): closer than that counts as a collision;
* the same links against the robot's body (torso, pedestal: with a smaller ``body_margin``,
  5 mm: the body's pose is known exactly from the joint encoders, not perceived; the head) and
  the other arm with what it carries (touching counts);
* the arm's own wrist and gripper against its shoulder (the only self-contact a 7-joint chain
  within its limits can make that is not between neighbours).

How the margin works: pybullet reports contacts only between shapes that overlap (its box-box
test reports nothing for boxes 5 mm apart), so obstacles, the table and the body are convex
shapes whose collision margin *is* the safety margin: Bullet rounds them by that radius (the
Minkowski sum with a sphere), and an overlap means "closer than the margin", exactly.

Speed: the five roles are pybullet collision groups, so the broadphase never pairs two things
that cannot matter (two obstacles, the body with the table, neighbouring arm links). One
``performCollisionDetection`` then yields every overlapping pair; each is confirmed with an exact,
stateless ``getClosestPoints`` (contact manifolds can keep a stale point, which may only
over-report). A free check costs about 50 us (benchmarks/bench_motion.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient

from ..core import baxter as rm
from ..core.geometry import Pose, compose
from ..core.planning_scene import Attached, Box, PlanningScene
from .robot_geometry import BODY_PRISMS, DIST_JOINTS, PROX_LINKS, collision_urdf_file, prism_vertices

PROX, MID, DIST, BODY, OBST = 1, 2, 4, 8, 16
#: role -> collision mask: which roles it is checked against
_MASK = {
    PROX: DIST | BODY | OBST,
    MID: BODY | OBST,
    DIST: PROX | BODY | OBST,
    BODY: PROX | MID | DIST,
    OBST: PROX | MID | DIST,
}
DEFAULT_MARGIN: float = 0.01
#: m kept from the torso and pedestal. Smaller than the object margin: no perception noise, and a
#: side grasp near the robot (Table I task 4) passes its forearm 6 mm from the torso.
DEFAULT_BODY_MARGIN: float = 0.005
_MIN_MARGIN: float = 1e-4  # Bullet's GJK needs some margin on convex shapes


@dataclass(frozen=True)
class Collision:
    """The first (nearest) pair found: a robot link or held object, and what it touches.

    ``obstacle`` is a scene name ('cube2', 'table') or a robot link ('torso', 'right_lower_elbow');
    ``robot_obstacle`` says which. ``distance`` < 0 is penetration, < margin is too close.
    """

    link: str
    obstacle: str
    distance: float
    robot_obstacle: bool = False


class CollisionChecker:
    """Checks 7-joint configurations of one arm against a :class:`PlanningScene`.

    Single-threaded (one pybullet client). Call :meth:`sync` with the scene before checking; it
    only rebuilds what changed, by value.
    """

    def __init__(
        self, robot: rm.RobotConfig | None = None, margin: float = DEFAULT_MARGIN, body_margin: float | None = None
    ) -> None:
        if not 0.0 <= margin <= 0.05:
            raise ValueError(f"margin: {margin} m must be in [0, 0.05]")
        body_margin = min(margin, DEFAULT_BODY_MARGIN) if body_margin is None else body_margin
        if not 0.0 <= body_margin <= 0.05:
            raise ValueError(f"body_margin: {body_margin} m must be in [0, 0.05]")
        self.body_margin = float(body_margin)
        self.robot = robot = robot if robot is not None else rm.RobotConfig()
        self.margin = float(margin)
        self._p = BulletClient(connection_mode=pybullet.DIRECT)
        p = self._p
        # bound once: BulletClient builds a partial on every attribute lookup (~6 us a call)
        self._reset, self._detect = p.resetJointStatesMultiDof, p.performCollisionDetection
        self._contacts, self._closest = p.getContactPoints, p.getClosestPoints
        self.body = p.loadURDF(
            str(collision_urdf_file(robot)), useFixedBase=True, flags=pybullet.URDF_USE_SELF_COLLISION
        )
        self.link_names: dict[int, str] = {-1: p.getBodyInfo(self.body)[0].decode()}
        self.link_index: dict[str, int] = {}
        parent: dict[int, int] = {}
        joint_of_link: dict[int, str] = {}
        fingers: list[tuple[int, float]] = []
        for i in range(p.getNumJoints(self.body)):
            info = p.getJointInfo(self.body, i)
            name, link = info[1].decode(), info[12].decode()
            self.link_names[i], self.link_index[link] = link, i
            parent[i], joint_of_link[i] = info[16], name
            if info[2] == pybullet.JOINT_PRISMATIC:  # claw fingers: fully open is the widest outline
                fingers.append((i, info[9] if info[9] > 0 else info[8]))
        for j, v in fingers:
            p.resetJointState(self.body, j, v)
        self.arm_joints = {s: [self._index_of_joint(joint_of_link, n) for n in rm.arm_joint_names(s)] for s in rm.SIDES}
        self.ee_link = {s: self.link_index[f"{s}_gripper"] for s in rm.SIDES}
        self._host: dict[int, tuple[str, int]] = {}  # link -> (arm, joint number 0..6), None for body links
        for i in range(p.getNumJoints(self.body)):
            k = i
            while k != -1:
                name = joint_of_link[k]
                side, _, suffix = name.partition("_")
                if side in rm.SIDES and suffix in rm.ARM_SUFFIXES:
                    self._host[i] = (side, rm.ARM_SUFFIXES.index(suffix))
                    break
                k = parent[k]
        self._obstacles: dict[str, tuple[int, Box]] = {}
        self._attached: dict[str, tuple[int, Attached]] = {}
        self._inflation: dict[int, float] = {}  # body -> its collision margin (m)
        self._body_parts: dict[int, str] = {}  # torso and pedestal prisms: static bodies of their own
        for name, prisms in BODY_PRISMS.items():
            for pr in prisms:
                part = self._convex_body(
                    prism_vertices(pr), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), BODY, self.body_margin
                )
                self._body_parts[part] = name
        self._body_of: dict[int, str] = {}
        self._joints: dict[str, tuple[float, ...]] = {}
        self._moving: str | None = None
        for s in rm.SIDES:
            self._set_arm_q(s, rm.NEUTRAL)
        self._to_ee: dict[str, np.ndarray] = {}
        self._base_reach = {s: self._lever_arms_of_links(s) for s in rm.SIDES}
        self.disabled = self._disable_mounts()
        self.checks = 0

    def close(self) -> None:
        """Disconnect the private pybullet client."""
        try:
            self._p.disconnect()
        except pybullet.error:
            pass

    @staticmethod
    def _index_of_joint(joint_of_link: dict[int, str], name: str) -> int:
        return next(i for i, n in joint_of_link.items() if n == name)

    def _disable_mounts(self) -> set[tuple[str, str]]:
        """Never check robot link pairs that touch at the neutral pose (a shoulder inside the
        torso it is mounted on): like MoveIt's "adjacent / always in collision" matrix entries."""
        p, out = self._p, set()
        robot = {self.body} | set(self._body_parts)
        for arm in rm.SIDES:
            self._use_arm(arm)
            p.performCollisionDetection()
            for c in p.getContactPoints():
                a, b, la, lb = c[1], c[2], c[3], c[4]
                if a in robot and b in robot:
                    p.setCollisionFilterPair(a, b, la, lb, 0)
                    out.add(tuple(sorted((self._part_name(a, la), self._part_name(b, lb)))))
        return out  # type: ignore[return-value]

    def _part_name(self, body: int, link: int) -> str:
        return self.link_names[link] if body == self.body else self._body_parts.get(body, str(body))

    # ----------------------------------------------------------------- roles and scene sync
    def _role(self, link: int, moving: str) -> int:
        host = self._host.get(link)
        if host is None or host[0] != moving:
            return BODY
        name = self.link_names[link]
        if any(name == f"{moving}_{n}" for n in PROX_LINKS):
            return PROX
        return DIST if rm.ARM_SUFFIXES[host[1]] in DIST_JOINTS else MID

    def _set_role(self, body: int, link: int, role: int) -> None:
        self._p.setCollisionFilterGroupMask(body, link, role, _MASK[role])

    def _use_arm(self, arm: str) -> None:
        if self._moving == arm:
            return
        if self._moving is not None and self._moving in self._joints:
            self._set_arm_q(self._moving, self._joints[self._moving])  # back where the scene has it
            self._place_attached(self._moving)
        for link in self.link_names:
            self._set_role(self.body, link, self._role(link, arm))
        for body, att in self._attached.values():
            self._set_role(body, -1, DIST if att.arm == arm else BODY)
        self._moving = arm

    def _set_arm_q(self, arm: str, q: Sequence[float]) -> None:
        self._reset(self.body, self.arm_joints[arm], [[float(v)] for v in q])

    def _convex_body(
        self, vertices: list[list[float]], pos: Sequence[float], orn: Sequence[float], role: int, inflate: float
    ) -> int:
        """A static convex body rounded by ``inflate`` (its collision margin, see the module doc)."""
        p = self._p
        col = p.createCollisionShape(pybullet.GEOM_MESH, vertices=vertices)
        body = p.createMultiBody(0.0, col, -1, list(pos), list(orn))
        p.changeDynamics(body, -1, collisionMargin=max(inflate, _MIN_MARGIN))
        self._set_role(body, -1, role)
        self._inflation[body] = max(inflate, _MIN_MARGIN)
        return body

    def _box_body(self, box: Box, role: int, inflate: float) -> int:
        half = np.asarray(box.dims, dtype=float) / 2.0
        corners = [[sx * half[0], sy * half[1], sz * half[2]] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
        return self._convex_body(corners, box.center, box.orientation, role, inflate)

    def sync(self, scene: PlanningScene) -> None:
        """Make the pybullet world match ``scene``: obstacles, attached objects, both arms' joints."""
        if scene.robot != self.robot:
            raise ValueError(
                f"scene.robot {scene.robot} differs from this checker's {self.robot}; make a checker for that robot"
            )
        want = {b.name: b for b in scene.obstacles()}
        for name in [n for n, (_, b) in self._obstacles.items() if want.get(n) != b]:
            self._remove(self._obstacles.pop(name)[0])
        for name, box in want.items():
            if name not in self._obstacles:
                self._obstacles[name] = (self._box_body(box, OBST, self.margin), box)
        for name in [n for n, (_, a) in self._attached.items() if scene.attached.get(n) != a]:
            self._remove(self._attached.pop(name)[0])
        for name, att in scene.attached.items():
            if name not in self._attached:  # not rounded: obstacles and body carry the margin
                role = DIST if att.arm == self._moving else BODY
                self._attached[name] = (self._box_body(att.box, role, 0.0), att)
        self._body_of = {b: n for n, (b, _) in self._obstacles.items()}
        self._body_of.update({b: n for n, (b, _) in self._attached.items()})
        for s in rm.SIDES:
            q = tuple(scene.joints[s])
            if self._joints.get(s) != q:
                self._set_arm_q(s, q)
                self._joints[s] = q
        for s in rm.SIDES:  # the other arm's loads sit where its gripper is now
            self._place_attached(s)

    def _remove(self, body: int) -> None:
        # (its collision shape stays: pybullet refuses removeCollisionShape right after removeBody)
        self._p.removeBody(body)
        self._inflation.pop(body, None)

    def _place_attached(self, arm: str) -> None:
        items = [(b, a) for b, a in self._attached.values() if a.arm == arm]
        if not items:
            return
        ee = self.fk(arm, None)
        for body, att in items:
            pos, orn = compose(ee, att.T_ee_obj)
            self._p.resetBasePositionAndOrientation(body, pos, orn)

    # ----------------------------------------------------------------- queries
    def fk(self, arm: str, q: Sequence[float] | None) -> Pose:
        """Pose of ``<arm>_gripper`` in base at ``q`` (None: the joints it is at now)."""
        if q is not None:
            self._set_arm_q(arm, q)
        st = self._p.getLinkState(self.body, self.ee_link[arm], computeForwardKinematics=1)
        if q is not None and arm in self._joints:
            self._set_arm_q(arm, self._joints[arm])  # the arm stays where the scene has it
        return tuple(st[4]), tuple(st[5])  # type: ignore[return-value]

    def check(
        self, arm: str, q: Sequence[float], allow: frozenset[str] | set[str] = frozenset(), nearest: bool = True
    ) -> Collision | None:
        """The nearest pair closer than the margin at ``q`` (None: free). ``allow``: scene names
        (already resolved, see :meth:`PlanningScene.resolve_allow`) whose contact is ignored.
        ``nearest=False`` returns the first confirmed pair (enough for a yes/no: faster)."""
        self._use_arm(arm)
        self._set_arm_q(arm, q)
        self._place_attached(arm)
        self.checks += 1
        self._detect()
        cands: set[tuple[int, int, int, int]] = set()
        body_of = self._body_of
        for c in self._contacts():
            a, b = c[1], c[2]
            if allow and (body_of.get(a) in allow or body_of.get(b) in allow):
                continue
            cands.add((a, b, c[3], c[4]))
        if not cands:
            return None
        best: Collision | None = None
        for a, b, la, lb in sorted(cands):
            pts = self._closest(a, b, 0.0, linkIndexA=la, linkIndexB=lb)
            if not pts:
                continue  # a stale manifold point: they no longer overlap
            # distance between the true shapes: add back what rounded them
            d = min(pt[8] for pt in pts) + self._inflation.get(a, 0.0) + self._inflation.get(b, 0.0)
            if best is None or d < best.distance:
                best = self._describe_pair(arm, a, b, la, lb, d)
                if not nearest:
                    break
        return best

    def _describe_pair(self, arm: str, a: int, b: int, la: int, lb: int, d: float) -> Collision:
        def name(body: int, link: int) -> tuple[str, bool]:
            if body == self.body or body in self._body_parts:
                return self._part_name(body, link), True
            return self._body_of.get(body, str(body)), False

        (na, ra), (nb, rb) = name(a, la), name(b, lb)
        a_moves = (a == self.body and self._role(la, arm) != BODY) or (
            na in self._attached and self._attached[na][1].arm == arm
        )
        if not a_moves:
            (na, ra), (nb, rb) = (nb, rb), (na, ra)
        return Collision(na, nb, float(d), robot_obstacle=rb and nb not in self._attached)

    # ----------------------------------------------------------------- lever arms
    def _lever_arms_of_links(self, arm: str) -> np.ndarray:
        """Per joint i: an upper bound of the distance from joint i to any point of the links it
        moves (chain lengths between joint origins + the farthest AABB corner of each link)."""
        p = self._p
        self._set_arm_q(arm, rm.NEUTRAL)
        js = self.arm_joints[arm]
        origins = [np.array(p.getLinkState(self.body, j, computeForwardKinematics=1)[4]) for j in js]
        reach = np.zeros(7)
        for link, (side, k) in self._host.items():
            if side != arm:
                continue
            lo, hi = (np.array(v) for v in p.getAABB(self.body, link))
            corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
            reach[k] = max(reach[k], float(np.linalg.norm(corners - origins[k], axis=1).max()))
        ee = np.array(p.getLinkState(self.body, self.ee_link[arm], computeForwardKinematics=1)[4])
        gaps = [float(np.linalg.norm(origins[k + 1] - origins[k])) for k in range(6)]
        # a carried object hangs off the endpoint: bounded via the chain to w2 and w2 -> endpoint
        self._to_ee[arm] = np.array([sum(gaps[i:6]) for i in range(7)]) + float(np.linalg.norm(ee - origins[6]))
        out = np.zeros(7)
        for i in range(7):
            out[i] = max(sum(gaps[i:k]) + reach[k] for k in range(i, 7))
        return out

    def lever_arms(self, arm: str, attached: Sequence[Attached] = ()) -> np.ndarray:
        """Per joint, metres a point of the arm (or what it carries) can move per radian of that
        joint: a joint-space step Σ r_i |Δq_i| bounds every point's displacement (chord <= arc)."""
        out = self._base_reach[arm].copy()
        for att in attached:
            extent = float(np.linalg.norm(att.box.corners() - np.asarray(att.box.center), axis=1).max())
            out = np.maximum(out, self._to_ee[arm] + float(np.linalg.norm(att.T_ee_obj[0])) + extent)
        return out
