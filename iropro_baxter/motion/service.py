"""The motion port (:class:`~iropro_baxter.core.ports.MotionPort`) over :class:`MotionPlanner`:
what execution, teleoperation and the clear-view moves plan through.

Why a service between the port and the planner: the planner is a pure function of a scene and a
query; the product also needs *the* scene (the latest detection, both arms where they are now,
what each gripper holds) and a planner per thread (a pybullet client is single-threaded: the GUI
plans in its job thread, the executor node in its action-server threads). The service keeps the
scene of the latest detection and updates it with every gripper change it is told about
(:class:`TrackedIO`): a close that holds something attaches it (and what rests on it) to the
gripper, an open sets it down where it is. Between detections that is how the scene knows where
the user or a program has put things.

Errors are :mod:`iropro_baxter.motion.errors` (an :class:`~iropro_baxter.core.errors.IroproRobotError`
naming the obstacle), raised before anything moves.
"""

from __future__ import annotations

import dataclasses
import json
import os
import threading
import time
from typing import Any, Callable, Iterable, Mapping, Optional, Sequence

import numpy as np

from ..core import baxter as rm
from ..core.carrying import pick_up, put_down
from ..core.geometry import Pose
from ..core.planning_scene import PlanningScene, from_perceived
from ..core.ports import ArmTrajectory, RobotIO
from ..core.trajectory import DEFAULT_SPEED_RATIO, JointPath, time_parameterize
from ..core.world import Landmark, Perceived, State
from .errors import LineBlocked, StartInCollision
from .planner import DEFAULT_BUDGET, MotionPlanner, planner_for

#: Fraction of the speed ratio for lines into and out of contact. An arm in motion lags its
#: set-points, each joint by its own amount, so the gripper leaves the planned line while it
#: moves: the claw's descent onto a CUBE at posB was 6-7 mm off the line at full speed (the
#: fingers clear a CUBE by 6 mm), landed a finger on its edge and pushed it into the table
#: (table1 task 4, seed 1). The lag scales with speed; real Baxter's compliant joints lag too.
CONTACT_SPEED = 0.5
#: m of travel a transit may take to leave objects it starts within the margin of (see _escape).
ESCAPE = 0.08
#: m of real clearance kept meanwhile (no contact: the margin is for perception noise).
GAP = 0.002
#: m the arm may overlap the robot's own collision model (head spheres, torso) at the start of a
#: transit that leaves it at once (see _escape_body). The body is checked without margin, so a
#: motion planned to end at 0.1 mm from the head ends touching it after tracking (0.5 deg of
#: arrival tolerance is 2-3 mm at the upper elbow): table1 task 2 seed 8 ended its retreat above
#: a 4-CUBE tower 0.3 mm inside a head sphere and could not leave for the camera's view.
BODY_TOLERANCE = 0.005
#: m of real clearance a line into or out of contact keeps from a *neighbouring* object it passes
#: within the margin. The claw, open 7.8 cm round a ROOF's 4 cm side on posB, comes 7.6 mm from
#: a CUBE on posM (iRoPro's default positions, seeds 4 and 10 of table1_task5/6_house_defaults)
#: and either of its two grips does: the margin alone refused the grasp. Such a line runs at
#: CONTACT_SPEED, where the lag is a few mm, and perception is off by 1-2 mm.
NEAR_GAP = 0.005

_LO = np.array([rm.ARM_LIMITS[j][0] for j in rm.ARM_SUFFIXES])
_HI = np.array([rm.ARM_LIMITS[j][1] for j in rm.ARM_SUFFIXES])


class MotionService:
    """Plans collision-free motions of ``io``'s arms in the scene of the latest detection.

    Args:
        io: the robot (current joints, the grippers' kinds).
        robot: which gripper each arm carries (default: asked from ``io`` on first use).
        latest: the latest detection (compose gives the stack world's memory); None: none yet.
        speed_ratio: fraction of Baxter's joint velocity limits the trajectories use (default:
            ``io.speed_ratio``, else the SDK's 0.3).
        budget: planning seconds per transit before it fails as blocked.
    """

    def __init__(
        self,
        io: RobotIO,
        robot: Optional[rm.RobotConfig] = None,
        latest: Optional[Callable[[], Optional[Perceived]]] = None,
        speed_ratio: Optional[float] = None,
        budget: float = DEFAULT_BUDGET,
    ) -> None:
        self.io = io
        self._robot = robot
        self.latest: Callable[[], Optional[Perceived]] = latest or (lambda: None)
        self.speed_ratio = float(
            speed_ratio if speed_ratio is not None else getattr(io, "speed_ratio", DEFAULT_SPEED_RATIO)
        )
        self.budget = budget
        self._lock = threading.RLock()
        self._base: Optional[Perceived] = None  # the detection the tracked scene was built from
        self._tracked: Optional[PlanningScene] = None
        self._holding: dict[str, bool] = {}

    # ----------------------------------------------------------------- parts
    @property
    def robot(self) -> rm.RobotConfig:
        """The grippers, from the IO's ``gripper_type`` when it has one (else iRoPro's Baxter)."""
        if self._robot is None:
            kind = getattr(self.io, "gripper_type", None)
            kinds = {s: (kind(s) if kind is not None else None) for s in rm.SIDES}
            pick = {
                s: k if k in ("electric", "suction") else ("none" if kind is not None else None)
                for s, k in kinds.items()
            }
            self._robot = rm.RobotConfig(left=pick["left"] or "electric", right=pick["right"] or "suction")  # type: ignore[arg-type]
        return self._robot

    def planner(self) -> MotionPlanner:
        """This thread's planner (one pybullet client per thread)."""
        return planner_for(self.robot)

    def _vec(
        self, arm: str, joints: Optional[Mapping[str, float]], default: Optional[Sequence[float]] = None
    ) -> tuple[float, ...]:
        """7 angles in SDK order from a name → angle map (missing joints from ``default``, else
        the arm's current angles), clipped to the limits (a real arm rests a hair past one)."""
        names = rm.arm_joint_names(arm)
        given = dict(joints or {})
        if default is None and any(n not in given for n in names):
            now = self.io.joint_angles(arm)
            default = [now.get(n, v) for n, v in zip(names, rm.NEUTRAL)]
        fill = list(default) if default is not None else list(rm.NEUTRAL)
        q = np.array([float(given.get(n, fill[i])) for i, n in enumerate(names)])
        return tuple(float(v) for v in np.clip(q, _LO, _HI))

    # ----------------------------------------------------------------- the scene
    def scene(self, landmarks: Optional[Mapping[str, Landmark]] = None) -> PlanningScene:
        """The latest detection's scene (or the one of ``landmarks`` when they are not the latest
        detection's), with what the grippers carry and both arms' current joints."""
        joints = {s: self._vec(s, None) for s in rm.SIDES}
        p = self.latest()
        if landmarks is not None and (
            p is None or (p.landmarks is not landmarks and dict(p.landmarks) != dict(landmarks))
        ):
            p = Perceived(State({n: lm.type for n, lm in landmarks.items()}, frozenset()), landmarks)
        with self._lock:
            if self._tracked is None or p is not self._base:
                sc = (
                    from_perceived(p, self.robot, joints)
                    if p is not None
                    else PlanningScene(robot=self.robot, joints=joints)
                )
                for arm, held in self._holding.items():  # still holding across a new detection
                    if held and not sc.held_by(arm):
                        sc = pick_up(sc, arm, self.planner().fk(arm, joints[arm]))[0]
                self._base, self._tracked = p, sc
            sc = self._tracked
        for s in rm.SIDES:
            sc = sc.with_joints(s, joints[s])
        return sc

    def note_gripper(self, arm: str, close: bool, holding: bool) -> None:
        """The gripper of ``arm`` was closed (``holding``: it holds something) or opened: attach
        what it holds, or set down what it carried, in the tracked scene."""
        sc = self.scene()
        ee = self.planner().fk(arm, sc.joints[arm])
        with self._lock:
            if close and holding and not sc.held_by(arm):
                sc = pick_up(sc, arm, ee)[0]
            elif not close and sc.held_by(arm):
                sc = put_down(sc, arm, ee)[0]
            self._tracked = sc
            self._holding[arm] = bool(close and holding)

    # ----------------------------------------------------------------- the port
    def _traj(self, arm: str, plan: Any, label: str, sc: Optional[PlanningScene] = None) -> ArmTrajectory:
        if sc is not None and os.environ.get(MOTION_LOG):
            _log_plan(os.environ[MOTION_LOG], arm, plan, label, sc)
        return ArmTrajectory(arm, tuple(rm.arm_joint_names(arm)), plan.trajectory, label)

    def transit(
        self,
        arm: str,
        start: Mapping[str, float],
        goal: Mapping[str, float],
        scene: Optional[PlanningScene] = None,
        *,
        label: str = "the goal",
    ) -> ArmTrajectory:
        """A collision-free joint motion. It may start within the margin of objects the arm is
        next to (what it just let go, its fingers still round it), if it leaves them at once
        without touching (:meth:`_escape`); anything else at the start is StartInCollision."""
        qs = self._vec(arm, start)
        qg = self._vec(arm, goal, default=qs)
        sc = scene if scene is not None else self.scene()
        mp = self.planner()
        try:
            plan = mp.plan(arm, qs, qg, sc, allow=(), budget=self.budget, label=label, speed_ratio=self.speed_ratio)
        except StartInCollision:
            near = self.touching(arm, dict(zip(rm.arm_joint_names(arm), qs)), sc)
            q_out = self._escape(arm, qs, qg, sc, near) if near else self._escape_body(arm, qs, qg, sc)
            if q_out is None:
                raise
            rest = mp.plan(arm, q_out, qg, sc, allow=(), budget=self.budget, label=label, speed_ratio=self.speed_ratio)
            path = rest.trajectory.path  # its blends were checked; the corner at the way out is sharp
            joined = JointPath([qs, *path.waypoints], [0.0, *path.deviation])
            return ArmTrajectory(
                arm, tuple(rm.arm_joint_names(arm)), time_parameterize(joined, self.speed_ratio), label
            )
        return self._traj(arm, plan, label, sc)

    def _walk_out(
        self,
        arm: str,
        qs: Sequence[float],
        qg: Sequence[float],
        sc: PlanningScene,
        ok: Callable[[Any, tuple[float, ...]], bool],
    ) -> Optional[tuple[float, ...]]:
        """The first free configuration on the straight joint segment from ``qs`` towards ``qg``,
        within ESCAPE m of travel, if ``ok`` accepts the collision at every configuration before
        it; else None (shared by :meth:`_escape` and :meth:`_escape_body`)."""
        mp = self.planner()
        mp.checker.sync(sc)
        lever = mp.checker.lever_arms(arm, sc.held_by(arm))
        travelled = 0.0
        prev = np.asarray(qs, dtype=float)
        for _, q in JointPath([qs, qg]).points(lever.tolist(), mp.step / 2):
            travelled += float(np.dot(lever, np.abs(q - prev)))
            prev = q
            here = tuple(float(v) for v in q)
            c = mp.check(arm, here, sc)
            if c is None:
                return here
            if travelled > ESCAPE or not ok(c, here):
                return None
        return None

    def _escape(
        self, arm: str, qs: Sequence[float], qg: Sequence[float], sc: PlanningScene, near: Sequence[str]
    ) -> Optional[tuple[float, ...]]:
        """The first free configuration towards ``qg`` (:meth:`_walk_out`), if every configuration
        before it keeps a real gap of GAP to the objects in ``near`` and the margin to everything else."""
        mp = self.planner()
        return self._walk_out(
            arm, qs, qg, sc, lambda c, q: c.distance >= GAP and mp.check(arm, q, sc, allow=near) is None
        )

    def _escape_body(
        self, arm: str, qs: Sequence[float], qg: Sequence[float], sc: PlanningScene
    ) -> Optional[tuple[float, ...]]:
        """The first free configuration towards ``qg`` (:meth:`_walk_out`) when the start only
        grazes the robot's own body (at most BODY_TOLERANCE deep, the arm's pose is exact from its
        encoders) and every configuration before it grazes the same part, no deeper."""
        c0 = self.planner().check(arm, qs, sc)
        if c0 is None or not c0.robot_obstacle or c0.distance < -BODY_TOLERANCE:
            return None
        deepest = [c0.distance]

        def ok(c: Any, _q: tuple[float, ...]) -> bool:
            if not c.robot_obstacle or c.obstacle != c0.obstacle or c.distance < deepest[0] - 1e-4:
                return False
            deepest[0] = min(deepest[0], c.distance)
            return True

        return self._walk_out(arm, qs, qg, sc, ok)

    def line(
        self,
        arm: str,
        waypoints: Sequence[Mapping[str, float]],
        scene: Optional[PlanningScene] = None,
        *,
        allow: Iterable[str] = (),
        label: str = "the line's end",
    ) -> ArmTrajectory:
        qs = [self._vec(arm, w) for w in waypoints]
        sc = scene if scene is not None else self.scene()
        known = sc.names()
        allowed = [n for n in allow if n in known]
        # a line allowed to touch something goes into or out of contact (a grasp's or place's
        # approach and retreat, a user going down onto an object): at CONTACT_SPEED of the ratio,
        # where a tracking lag is a finger on the object's edge (see CONTACT_SPEED)
        ratio = self.speed_ratio * (CONTACT_SPEED if allowed else 1.0)
        mp, near = self.planner(), []  # type: MotionPlanner, list[str]
        first: Optional[LineBlocked] = None
        while True:  # such a line may pass neighbours within the margin, NEAR_GAP from them
            try:
                plan = mp.plan_line(arm, qs, sc, allow=allowed + near, label=label, speed_ratio=ratio)
                break
            except LineBlocked as e:
                first = first or e
                if not allowed or e.obstacle not in sc.objects or e.obstacle in near or len(near) >= 4:
                    raise first from None
                near.append(e.obstacle)
        if near:  # the nearest pair along the path not allowed: a neighbour, and NEAR_GAP from it
            lever = mp.checker.lever_arms(arm, sc.held_by(arm))
            for _, q in plan.trajectory.path.points(lever.tolist(), mp.step / 2):
                c = mp.check(arm, tuple(float(v) for v in q), sc, allow=allowed)
                if c is not None and (c.obstacle not in near or c.distance < NEAR_GAP):
                    assert first is not None
                    raise first from None
        return self._traj(arm, plan, label, sc)

    def endpoint(self, arm: str, joints: Mapping[str, float]) -> Pose:
        return self.planner().fk(arm, self._vec(arm, joints))

    def touching(self, arm: str, joints: Mapping[str, float], scene: Optional[PlanningScene] = None) -> tuple[str, ...]:
        sc = scene if scene is not None else self.scene()
        q = self._vec(arm, joints)
        out: list[str] = []
        mp = self.planner()
        while len(out) < 16:
            c = mp.check(arm, q, sc, allow=out)
            if c is None or c.robot_obstacle or c.obstacle in out:
                break
            out.append(c.obstacle)
        return tuple(out)

    def blocked_by(
        self, arm: str, joints: Mapping[str, float], scene: Optional[PlanningScene] = None, allow: Iterable[str] = ()
    ) -> Optional[str]:
        sc = scene if scene is not None else self.scene()
        mp = self.planner()
        c = mp.check(arm, self._vec(arm, joints), sc, allow=[n for n in allow if n in sc.names()])
        return None if c is None else mp.words(c, sc)

    def body_hit(self, arm: str, joints: Mapping[str, float]) -> Optional[str]:
        """What of the robot itself (head, torso, pedestal, the other arm where it is now) ``arm``
        at ``joints`` touches, in words, or None. Objects and the table do not count: they are
        the scene's, and a grasp may come close to them; the body never moves out of the way."""
        q = self._vec(arm, joints)
        js = {s: (q if s == arm else self._vec(s, None)) for s in rm.SIDES}
        sc = PlanningScene(robot=self.robot, joints=js)
        mp = self.planner()
        c = mp.check(arm, q, sc, allow=("table",))
        return None if c is None else mp.words(c, sc)

    def collides(self, arm: str, joints: Mapping[str, float]) -> Optional[str]:
        """What ``arm`` at ``joints`` hits among the robot itself (the other arm at its neutral
        pose) and the table, in words, or None: the reach checker's collision test. Objects do not
        count (they move during a plan), and the table only when the arm is in it: a grasp near
        the table comes within the margin of it, which its approach line may (the place is
        allowed to touch its position)."""
        q = self._vec(arm, joints)
        js = {s: (q if s == arm else tuple(rm.NEUTRAL)) for s in rm.SIDES}
        sc = PlanningScene(robot=self.robot, joints=js)
        mp = self.planner()
        c = mp.check(arm, q, sc, allow=("table",))
        if c is not None:
            return mp.words(c, sc)
        c = mp.check(arm, q, sc)
        return None if c is None or c.distance >= 0.0 else mp.words(c, sc)


#: Environment variable: a file to append every planned motion to (one JSON line: the arm, the
#: method, the joint waypoints, the scene's objects and what is attached), for diagnosing a
#: motion that touched something in the simulator (`IROPRO_TRACE=1 iropro run` sets it).
MOTION_LOG = "IROPRO_MOTION_LOG"


def _log_plan(path: str, arm: str, plan: Any, label: str, sc: PlanningScene) -> None:
    """Append one planned motion to ``path`` (diagnosis only: a failure to write is ignored)."""
    try:
        rec = {
            "t": time.time(),
            "arm": arm,
            "label": label,
            "method": plan.method,
            "waypoints": [list(map(float, w)) for w in plan.waypoints],
            "objects": {n: dataclasses.asdict(b) for n, b in sc.objects.items()},
            "attached": {n: dataclasses.asdict(a) for n, a in sc.attached.items()},
            "joints": {s: list(q) for s, q in sc.joints.items()},
        }
        with open(path, "a") as f:
            f.write(json.dumps(rec, default=str) + "\n")
    except (OSError, TypeError, ValueError):
        pass


class TrackedIO:
    """``io`` with every gripper change reported to ``service`` (so its scene knows what is held)
    and IK answers clear of the robot's body (:meth:`solve_ik`). Everything else is ``io``'s own
    (attributes are delegated)."""

    def __init__(self, io: RobotIO, service: MotionService) -> None:
        self._io = io
        self._service = service

    def __getattr__(self, name: str) -> Any:
        return getattr(self._io, name)

    @property
    def wrapped(self) -> RobotIO:
        return self._io

    def solve_ik(self, arm: str, pose: Pose, seed: Optional[Mapping[str, float]]) -> Optional[dict[str, float]]:
        """``io``'s IK, clear of the robot's own body. The IK service knows only the kinematics:
        from a seed near a raised elbow it answers with the elbow in the head's collision spheres,
        which no motion can then reach. Such an answer is solved again from
        :data:`~iropro_baxter.core.baxter.ELBOW_OUT_SEEDS` and the first clear one is kept; when
        none is clear the first answer is returned (the motion then fails naming the body part)."""
        sol = self._io.solve_ik(arm, pose, seed)
        if sol is None or self._service.body_hit(arm, sol) is None:
            return sol
        names = rm.arm_joint_names(arm)
        for left in rm.ELBOW_OUT_SEEDS:
            alt = self._io.solve_ik(arm, pose, dict(zip(names, rm.for_side(arm, left))))
            if alt is not None and self._service.body_hit(arm, alt) is None:
                return alt
        return sol

    def gripper(self, arm: str, close: bool) -> bool:
        held = self._io.gripper(arm, close)
        try:
            self._service.note_gripper(arm, close, bool(held))
        except Exception:  # noqa: BLE001 - bookkeeping must never fail a grasp; the next detection repairs it
            pass
        return held


__all__ = ["MotionService", "TrackedIO"]
