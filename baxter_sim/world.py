"""SimWorld: the pybullet Baxter, its table and objects, advanced one 10 ms control tick at a time.

Why an injected ``BulletClient``: tests run many worlds side by side in DIRECT mode, the
viewer uses GUI mode, and determinism needs one private physics server per world. The world
frame equals the robot ``base`` frame (the robot's root link sits at the origin), so every pose
returned here is already in ``base``, as the SDK topics expect. Joints and links are looked up
by name, never by index, so URDF edits cannot silently re-wire the controllers.

Physics runs ``SUBSTEPS`` (1) pybullet steps per tick (100 Hz), or ``TORQUE_SUBSTEPS`` (4,
400 Hz) while an arm is in TORQUE mode. Why so coarse: the tick budget is <= 0.15 ms so that the
emulator, ROS publishing included, runs >= 10x real time. Position/velocity control uses
pybullet's constraint motors, which are stable and accurate at 100 Hz; grasps are welded (see
grasp.py) so the coarse step does not cost grip stability; explicit torques are not, hence the
finer step.

Where the step time goes (benchmarks/bench_sim_core.py): the URDF's 34 fixed links are merged
into their moving parents (:func:`merge_fixed_links`; 52 -> 18 pybullet links), the immovable
base does not collide with the static ground/table, resting objects may sleep, and the per-tick
Python path batches pybullet calls and skips motor commands that did not change. Merged link
frames (``<side>_gripper``, ``<side>_hand``, finger tips...) are recomputed from their host link
and the fixed-joint offsets, so :meth:`SimWorld.link_pose` / :meth:`SimWorld.endpoint_state`
return the same values as with the unmerged model.
"""

from __future__ import annotations

import hashlib
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pybullet

from iropro_baxter.core import baxter as rm

from .arm_control import ArmController, ArmOutput
from .grasp import Claw, FingerFeedback, Suction, SuctionFeedback
from .scene import ObjectType, Scene, parse_scene
from .urdf_merge import Frame, merge_fixed_links

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

SUBSTEPS: int = 1
TORQUE_SUBSTEPS: int = 4  # explicit torques on Baxter's light wrists need a finer step (400 Hz)
HEAD_MAX_SPEED: float = 2.0  # rad/s at speed_ratio 1 (the URDF's 10000 is a placeholder)
#: Contact solver iterations per step. At 30 a 5-CUBE tower kept swaying ~1 mm/s for seconds after a
#: CUBE was let go on top (tower5 failed its "nothing else disturbed" check); 100 settles it to
#: ~0.1 mm (tests/sim/test_tall_stack.py) for ~0.2 ms more physics per tick (bench_sim_core.py).
SOLVER_ITERATIONS: int = 100
CONTACT_BREAKING_THRESHOLD: float = 0.02  # pybullet's default: contact points are kept up to this distance
#: Objects at rest (Bullet: < ~0.2 m/s for 2 s) stop being simulated until something touches
#: them: six resting objects' table contacts otherwise cost ~40 % of a step.
OBJECT_SLEEPING: bool = True
ARM_GAIN: float = 0.1  # pybullet motor position gain: 0.5+ rings after full-speed stops, 0.1 settles to ~1e-4 rad


@dataclass(frozen=True)
class EndpointReading:
    """``<side>_gripper`` state in ``base``; force/torque = estimated load of a held object."""

    position: Vec3
    orientation: Quat
    linear_velocity: Vec3
    angular_velocity: Vec3
    force: Vec3
    torque: Vec3


@dataclass(frozen=True)
class ObjectTruth:
    """Ground-truth pose of a scene object (tests and benchmarks only, not for perception)."""

    type: str
    position: Vec3
    orientation_xyzw: Quat
    dims: Vec3


def _roof_mesh(dims: Vec3) -> tuple[list[list[float]], list[int]]:
    """Pentagonal prism centred on its bounding box: walls up to mid-height, then a ridge along y."""
    a, b, h = dims[0] / 2, dims[1] / 2, dims[2] / 2
    section = [(-a, -h), (a, -h), (a, 0.0), (0.0, h), (-a, 0.0)]
    verts = [[x, y, z] for y in (-b, b) for x, z in section]
    idx = [0, 2, 1, 0, 3, 2, 0, 4, 3, 5, 6, 7, 5, 7, 8, 5, 8, 9]
    for i in range(5):
        j = (i + 1) % 5
        idx += [i, j, j + 5, i, j + 5, i + 5]
    return verts, _outward(verts, idx)


def _outward(verts: list[list[float]], idx: list[int]) -> list[int]:
    """Triangle indices ordered so every face's normal points away from the (convex) centroid.

    Why: pybullet's tiny renderer culls back faces; an inside-out mesh shows only its far walls.
    """
    v = np.asarray(verts, dtype=float)
    centre = v.mean(axis=0)
    out: list[int] = []
    for k in range(0, len(idx), 3):
        a, b, c = idx[k : k + 3]
        n = np.cross(v[b] - v[a], v[c] - v[a])
        out += [a, b, c] if n @ ((v[a] + v[b] + v[c]) / 3 - centre) >= 0 else [a, c, b]
    return out


class SimWorld:
    """The emulated robot and its scene. All methods are called from ONE thread (the bridge's)."""

    dt: float = 0.01

    def __init__(
        self,
        client: Any,
        scene: Scene | None = None,
        robot: rm.RobotConfig = rm.RobotConfig(),  # noqa: B008 (frozen dataclass: immutable default)
        substeps: int = SUBSTEPS,
        start_tick: int = 0,
    ) -> None:
        self.pb = client
        self.scene = scene if scene is not None else parse_scene({})
        self.config = robot
        self.substeps = int(substeps)
        #: ticks before this world (a reset world goes on from the old one's time: the clock of
        #: a running simulator never goes back, see SimNode.reset)
        self.tick0 = int(start_tick)
        self.ticks = 0
        self.time = self.tick0 * self.dt
        self.enabled = True
        gui = client.getConnectionInfo()["connectionMethod"] == pybullet.GUI
        pb = client
        pb.resetSimulation()
        pb.setGravity(0, 0, self.scene.gravity)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=self.dt / self.substeps,
            numSubSteps=0,
            numSolverIterations=SOLVER_ITERATIONS,
            deterministicOverlappingPairs=1,
        )
        self._n_sub = self.substeps
        self._load_static()
        urdf, self._frame_of = self._urdf_file(keep_visuals=gui)
        self.robot = pb.loadURDF(str(urdf), [0, 0, 0], useFixedBase=True, flags=pybullet.URDF_USE_INERTIA_FROM_FILE)
        self.joint_index: dict[str, int] = {}
        #: pybullet index of every link that exists in pybullet (fixed links are merged, see link_frame).
        self.link_index: dict[str, int] = {pb.getBodyInfo(self.robot)[0].decode(): -1}
        self._joint_limits: dict[str, tuple[float, float]] = {}
        for i in range(pb.getNumJoints(self.robot)):
            info = pb.getJointInfo(self.robot, i)
            self.link_index[info[12].decode()] = i
            if info[2] != pybullet.JOINT_FIXED:
                self.joint_index[info[1].decode()] = i
                self._joint_limits[info[1].decode()] = (info[8], info[9])
        # every original URDF link -> (pybullet index, offset position, offset orientation, is identity)
        self._frames: dict[str, tuple[int, Vec3, Quat, bool]] = {
            name: (self.link_index[host], pos, orn, host == name) for name, (host, pos, orn) in self._frame_of.items()
        }
        self._movable = sorted(self.joint_index.values())
        self._slot = {j: k for k, j in enumerate(self._movable)}
        self.names: dict[int, str] = {}
        self.bodies: dict[str, int] = {}
        self.types: dict[str, ObjectType] = {}
        self._load_objects()
        self._static_contacts = self._fix_base_collisions()
        self.arms = {s: ArmController(s, lambda: self.time) for s in rm.SIDES}
        self._arm_idx = {s: [self.joint_index[n] for n in rm.arm_joint_names(s)] for s in rm.SIDES}
        self._arm_slots = {s: [self._slot[j] for j in self._arm_idx[s]] for s in rm.SIDES}
        self._arm_effort = {s: [float(e) for e in self.arms[s].effort] for s in rm.SIDES}
        self._torque_mode = {s: False for s in rm.SIDES}
        self._applied: dict[str, Any] = {s: None for s in rm.SIDES}  # last motor set-points sent per arm
        for s in rm.SIDES:
            self._reset_joints(self._arm_idx[s], rm.NEUTRAL)
        self.head_target, self.head_setpoint, self.head_speed = 0.0, 0.0, 1.0
        pb.setJointMotorControl2(
            self.robot,
            self.joint_index["head_pan"],
            pybullet.POSITION_CONTROL,
            targetPosition=0.0,
            force=50.0,
            positionGain=ARM_GAIN,
        )
        self.claws: dict[str, Claw] = {}
        self.suctions: dict[str, Suction] = {}
        for s in rm.SIDES:
            kind = robot.gripper(s)
            if kind == "electric":
                fj = rm.finger_joint_names(s)
                tips = tuple({self._frames[f"{s[0]}_gripper_{f}_finger{t}"][0] for t in ("", "_tip")} for f in "lr")
                for link in set.union(*tips):
                    pb.changeDynamics(self.robot, link, lateralFriction=1.5)
                self._reset_joints(
                    [self.joint_index[fj[0]], self.joint_index[fj[1]]], (rm.FINGER_TRAVEL, -rm.FINGER_TRAVEL)
                )
                self.claws[s] = Claw(
                    pb,
                    self.robot,
                    s,
                    (self.joint_index[fj[0]], self.joint_index[fj[1]]),
                    tips,
                    self._frames[f"{s}_gripper_base"][0],
                    self.names,
                )  # type: ignore[arg-type]
            elif kind == "suction":
                self.suctions[s] = Suction(
                    pb, self.robot, s, self.link_index[f"{s}_gripper_base"], self.names, self.types
                )
        self._claw_slots = {s: [self._slot[j] for j in c.joints] for s, c in self.claws.items()}
        self._js_names = list(rm.ROBOT_JOINT_NAMES) + [n for s in self.claws for n in rm.finger_joint_names(s)]
        self._js_slots = [self._slot.get(self.joint_index.get(n, -1)) for n in self._js_names]
        # bound pybullet calls of the per-tick path (BulletClient builds a partial on every lookup)
        self._pb_step = pb.stepSimulation
        self._pb_states = pb.getJointStates
        self._pb_motors = pb.setJointMotorControlArray
        self._read_state()
        for s in rm.SIDES:
            self._apply_arm(s, self.arms[s].update(self._arm_q(s), self.dt))

    # ------------------------------------------------------------------ loading
    def _urdf_file(self, keep_visuals: bool) -> tuple[Path, dict[str, Frame]]:
        """Write the URDF once per content hash; DIRECT mode drops visuals (1.1 s -> 0.04 s load).

        Fixed links are merged into their moving parents (52 -> 18 pybullet links, ~40 % of the
        step cost); suction cups stay separate links, as their contacts must be told apart from
        the hand's. Returns the file and where each original link frame lives now.
        """
        text = rm.build_urdf(self.config)
        if not keep_visuals:
            text = re.sub(r"<visual>.*?</visual>", "", text, flags=re.S)
        keep = {f"{s}_gripper_base" for s in rm.SIDES if self.config.gripper(s) == "suction"}
        text, frames = merge_fixed_links(text, keep)
        digest = hashlib.sha1(text.encode()).hexdigest()[:16]
        path = Path(tempfile.gettempdir()) / "baxter_sim_urdf" / f"baxter_{digest}.urdf"
        if not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".{id(self)}.tmp")
            tmp.write_text(text)
            tmp.replace(path)
        return path, frames

    def _fix_base_collisions(self) -> set[tuple[str, str]]:
        """Stop colliding the fixed robot base (pedestal, torso) with the static ground and table.

        Both sides are immovable, so those contacts never produce a force, yet they cost ~30 % of a
        step. The pairs that touch are remembered so that :meth:`contacts` still reports them.
        """
        pairs = set()
        for body, name in ((self.ground, "ground"), (self.table, "table")):
            # pybullet reports contacts up to its contact breaking threshold (0.02 m) apart
            if self.pb.getClosestPoints(self.robot, body, CONTACT_BREAKING_THRESHOLD, linkIndexA=-1):
                pairs.add(tuple(sorted(("robot", name))))
            self.pb.setCollisionFilterPair(self.robot, body, -1, -1, 0)
        return pairs  # type: ignore[return-value]

    def _load_static(self) -> None:
        pb, t = self.pb, self.scene.table
        plane = pb.createCollisionShape(pybullet.GEOM_PLANE)
        self.ground = pb.createMultiBody(0, plane, -1, [0, 0, t.floor_z])
        half = [t.size[0] / 2, t.size[1] / 2, (t.top_z - t.floor_z) / 2]
        col = pb.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
        vis = pb.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=[0.55, 0.4, 0.25, 1])
        self.table = pb.createMultiBody(0, col, vis, [t.center_xy[0], t.center_xy[1], (t.top_z + t.floor_z) / 2])
        pb.changeDynamics(self.table, -1, lateralFriction=0.8)

    def _load_objects(self) -> None:
        pb, sc = self.pb, self.scene
        rng = np.random.default_rng(sc.seed)
        placed: dict[str, tuple[float, float, float]] = {}
        for o in sc.objects:
            typ = sc.object_types[o.type]
            dims = typ.dims
            if o.on is not None:
                sx, sy, sz = placed[o.on]
                x, y, z = sx, sy, sz + self.types[o.on].dims[2] / 2 + dims[2] / 2 + 0.0005
            else:
                x, y = (sc.position(o.at).x, sc.position(o.at).y) if o.at is not None else o.xy  # type: ignore[misc]
                x, y = x + rng.uniform(-sc.jitter, sc.jitter), y + rng.uniform(-sc.jitter, sc.jitter)
                z = sc.table.top_z + dims[2] / 2 + 0.0005
            color = list(o.color or typ.color)
            if typ.shape == "roof":
                verts, idx = _roof_mesh(dims)
                col = pb.createCollisionShape(pybullet.GEOM_MESH, vertices=verts)
                vis = pb.createVisualShape(pybullet.GEOM_MESH, vertices=verts, indices=idx, rgbaColor=color)
            else:
                half = [d / 2 for d in dims]
                col = pb.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
                vis = pb.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=color)
            body = pb.createMultiBody(typ.mass, col, vis, [x, y, z], pb.getQuaternionFromEuler([0, 0, o.yaw]))
            pb.changeDynamics(body, -1, lateralFriction=0.8, spinningFriction=0.001, rollingFriction=0.0)
            if OBJECT_SLEEPING:
                pb.changeDynamics(body, -1, activationState=pybullet.ACTIVATION_STATE_ENABLE_SLEEPING)
            self.names[body], self.bodies[o.name], self.types[o.name] = o.name, body, typ
            placed[o.name] = (x, y, z)

    def _reset_joints(self, idx: list[int], q: Any) -> None:
        for j, v in zip(idx, q):
            self.pb.resetJointState(self.robot, j, float(v), 0.0)

    # ------------------------------------------------------------------ control
    def arm(self, side: str) -> ArmController:
        """The JointCommand controller of ``side`` (set_positions/velocities/torques, speed ratio...)."""
        return self.arms[side]

    def set_enabled(self, enabled: bool) -> None:
        """Robot enable: when disabled both arms hold their current angles and refuse commands."""
        self.enabled = bool(enabled)
        for s in rm.SIDES:
            self.arms[s].set_enabled(self.enabled)

    def reset_arm_positions(self, side: str, positions: dict[str, float]) -> None:
        """Teleport joints (tests); the controller then holds the new angles."""
        for name, v in positions.items():
            self.pb.resetJointState(self.robot, self.joint_index[name], float(v), 0.0)
        self._read_state()
        self._applied[side] = None
        self.arms[side].hold(self._arm_q(side))

    def set_fingers(self, side: str, position_pct: float, force_pct: float) -> None:
        """Electric claw: 0 = closed, 100 = open; force in % of the 20 N finger limit."""
        self._claw(side).command(position_pct, force_pct)

    def finger_feedback(self, side: str) -> FingerFeedback:
        return self._claw(side).feedback()

    def set_suction(self, side: str, on: bool) -> None:
        """Suction cup on/off; off drops the attached object."""
        self._suction(side).set(on)

    def suction_feedback(self, side: str) -> SuctionFeedback:
        return self._suction(side).feedback()

    def _claw(self, side: str) -> Claw:
        if side not in self.claws:
            raise ValueError(f"{side} arm has no electric gripper (it has {self.config.gripper(side)!r})")
        return self.claws[side]

    def _suction(self, side: str) -> Suction:
        if side not in self.suctions:
            raise ValueError(f"{side} arm has no suction gripper (it has {self.config.gripper(side)!r})")
        return self.suctions[side]

    def set_head_pan(self, target: float, speed_ratio: float = 1.0) -> None:
        """Pan the head toward ``target`` (rad, clipped) at ``speed_ratio`` x HEAD_MAX_SPEED."""
        lo, hi = self._joint_limits["head_pan"]
        self.head_target = float(np.clip(target, max(lo, rm.HEAD_PAN_LIMITS[0]), min(hi, rm.HEAD_PAN_LIMITS[1])))
        self.head_speed = float(np.clip(speed_ratio, 0.0, 1.0))

    def head_state(self) -> tuple[float, bool]:
        """(pan angle, is_turning)."""
        pan = float(self._q[self._slot[self.joint_index["head_pan"]]])
        return pan, abs(self.head_setpoint - self.head_target) > 1e-6 or abs(pan - self.head_target) > 0.01

    # ------------------------------------------------------------------ stepping
    def _arm_q(self, side: str) -> list[float]:
        q = self._q
        return [q[k] for k in self._arm_slots[side]]

    def _read_state(self) -> None:
        q, v, _, e = zip(*self._pb_states(self.robot, self._movable))
        self._q, self._v, self._effort = q, v, e

    def _arm_motor_args(self, side: str, out: ArmOutput) -> tuple[list[float], list[float]] | None:
        """Set-points to send for ``side`` this tick, or None when torque mode / unchanged."""
        if out.torque_mode:
            if not self._torque_mode[side]:
                self._pb_motors(self.robot, self._arm_idx[side], pybullet.VELOCITY_CONTROL, forces=[0.0] * 7)
                self._torque_mode[side] = True
                self._applied[side] = None
            return None
        self._torque_mode[side] = False
        sent = (list(out.positions), list(out.velocities))
        if sent == self._applied[side]:
            return None  # pybullet motors keep their last set-points
        self._applied[side] = sent
        return sent

    def _apply_arm(self, side: str, out: ArmOutput) -> None:
        sent = self._arm_motor_args(side, out)
        if sent is not None:
            self._send_motors([side], [sent])

    def _send_motors(self, sides: list[str], sent: list[tuple[list[float], list[float]]]) -> None:
        idx, pos, vel, force = [], [], [], []
        for s, (p, v) in zip(sides, sent):
            idx += self._arm_idx[s]
            pos += p
            vel += v
            force += self._arm_effort[s]
        n = len(idx)
        self._pb_motors(
            self.robot,
            idx,
            pybullet.POSITION_CONTROL,
            targetPositions=pos,
            targetVelocities=vel,
            forces=force,
            positionGains=[ARM_GAIN] * n,
            velocityGains=[1.0] * n,
        )

    def _gravity_torques(self) -> np.ndarray:
        zeros = [0.0] * len(self._q)
        return np.array(self.pb.calculateInverseDynamics(self.robot, list(self._q), zeros, zeros))

    def step(self) -> None:
        """Advance one control tick (``dt`` = 10 ms): controllers, ``substeps`` physics steps, grippers."""
        torques: dict[str, np.ndarray] = {}
        outs = [(s, self.arms[s].update(self._arm_q(s), self.dt)) for s in rm.SIDES]
        for s, out in outs:
            if out.torque_mode:
                torques[s] = np.asarray(out.torques, dtype=float)
        n = TORQUE_SUBSTEPS if torques else self.substeps
        if n != self._n_sub:
            # before any motor command: pybullet turns motor forces into impulses with the current step
            self.pb.setPhysicsEngineParameter(fixedTimeStep=self.dt / n)
            self._n_sub = n
            self._applied = {s: None for s in rm.SIDES}
            for claw in self.claws.values():
                claw.apply()
        sides, sent = [], []
        for s, out in outs:
            args = self._arm_motor_args(s, out)
            if args is not None:
                sides.append(s)
                sent.append(args)
        if sides:
            self._send_motors(sides, sent)
        if self.head_setpoint != self.head_target:
            step = HEAD_MAX_SPEED * self.head_speed * self.dt
            self.head_setpoint += float(np.clip(self.head_target - self.head_setpoint, -step, step))
            self.pb.setJointMotorControl2(
                self.robot,
                self.joint_index["head_pan"],
                pybullet.POSITION_CONTROL,
                targetPosition=self.head_setpoint,
                force=50.0,
                positionGain=ARM_GAIN,
            )
        if torques:
            for _ in range(n):
                g = self._gravity_torques()
                for s, tau in torques.items():
                    effort = self.arms[s].effort
                    total = np.clip(g[self._arm_slots[s]] + tau, -effort, effort)
                    self._pb_motors(self.robot, self._arm_idx[s], pybullet.TORQUE_CONTROL, forces=total.tolist())
                self._pb_step()
                self._read_state()
        else:
            for _ in range(n):
                self._pb_step()
            self._read_state()
        if self.claws:
            q, v, e = self._q, self._v, self._effort
            for s, claw in self.claws.items():
                a, b = self._claw_slots[s]
                claw.update((q[a], q[b]), (v[a], v[b]), float(e[a]), self.bodies)
        for suction in self.suctions.values():
            suction.update(self.bodies)
        self.ticks += 1
        self.time = (self.tick0 + self.ticks) * self.dt

    # ------------------------------------------------------------------ readout
    def joint_state(self) -> tuple[list[str], list[float], list[float], list[float]]:
        """(names, positions, velocities, efforts): the 17 robot names, then electric finger joints."""
        q, v, e = self._q, self._v, self._effort
        pos = [0.0 if k is None else float(q[k]) for k in self._js_slots]
        vel = [0.0 if k is None else float(v[k]) for k in self._js_slots]
        eff = [0.0 if k is None else float(e[k]) for k in self._js_slots]
        return list(self._js_names), pos, vel, eff

    def link_frame(self, link_name: str) -> tuple[int, Vec3, Quat]:
        """(pybullet link index, position, orientation) of a URDF link frame in the pybullet link it was merged into."""
        i, p, o, _ = self._frames[link_name]
        return i, p, o

    def _frame_pose(self, link_name: str, velocity: bool = False) -> tuple[Any, ...]:
        """(position, orientation[, linear velocity, angular velocity]) of a URDF link frame."""
        i, off_p, off_o, ident = self._frames[link_name]
        pb = self.pb
        if i == -1:
            p, o = pb.getBasePositionAndOrientation(self.robot)
            if velocity:
                lin, ang = pb.getBaseVelocity(self.robot)
        else:
            ls = pb.getLinkState(self.robot, i, computeLinkVelocity=int(velocity), computeForwardKinematics=1)
            p, o = ls[4], ls[5]
            if velocity:
                lin, ang = ls[6], ls[7]
        if not ident:
            p, o = pb.multiplyTransforms(p, o, off_p, off_o)
            if velocity and i != -1:
                # the frame's velocity is that of a point of the host link: v_com + w x (p - com)
                c = ls[0]
                r = (p[0] - c[0], p[1] - c[1], p[2] - c[2])
                lin = (
                    lin[0] + ang[1] * r[2] - ang[2] * r[1],
                    lin[1] + ang[2] * r[0] - ang[0] * r[2],
                    lin[2] + ang[0] * r[1] - ang[1] * r[0],
                )
        if velocity:
            return tuple(p), tuple(o), tuple(lin), tuple(ang)
        return tuple(p), tuple(o)

    def link_pose(self, link_name: str) -> tuple[Vec3, Quat]:
        """Pose of a URDF link frame in ``base`` (== world)."""
        return self._frame_pose(link_name)  # type: ignore[return-value]

    def endpoint_state(self, side: str) -> EndpointReading:
        """Endpoint (``<side>_gripper``) pose and twist in ``base``; wrench = held object's weight."""
        p, o, lin, ang = self._frame_pose(f"{side}_gripper", velocity=True)
        held = self.grasped(side)
        fz = -self.types[held].mass * -self.scene.gravity if held else 0.0
        return EndpointReading(p, o, lin, ang, (0.0, 0.0, fz), (0.0, 0.0, 0.0))

    def objects(self) -> dict[str, ObjectTruth]:
        """Ground truth poses of all scene objects (tests/benchmarks)."""
        out = {}
        for name, body in self.bodies.items():
            p, o = self.pb.getBasePositionAndOrientation(body)
            out[name] = ObjectTruth(self.types[name].name, tuple(p), tuple(o), self.types[name].dims)  # type: ignore[arg-type]
        return out

    def contacts(self) -> list[tuple[str, str]]:
        """Sorted unique touching body pairs; names are object names, 'robot', 'table', 'ground'."""
        fixed = {self.robot: "robot", self.table: "table", self.ground: "ground"}
        pairs = set(self._static_contacts) if self.ticks else set()
        for c in self.pb.getContactPoints():
            a, b = (self.names.get(c[k], fixed.get(c[k], str(c[k]))) for k in (1, 2))
            pairs.add(tuple(sorted((a, b))))
        return sorted(pairs)  # type: ignore[arg-type]

    def robot_touches(self) -> list[tuple[str, str, float, float]]:
        """(object, robot link, deepest contact distance m (< 0: penetration), total normal force N)
        of every object touching the robot, sorted: which finger or palm holds what (diagnosis)."""
        link_of = {i: n for n, i in self.link_index.items()}
        found: dict[tuple[str, str], list[float]] = {}
        for c in self.pb.getContactPoints(bodyA=self.robot):
            name = self.names.get(c[2])
            if name is None:
                continue
            entry = found.setdefault((name, link_of.get(c[3], str(c[3]))), [0.0, 0.0])
            entry[0], entry[1] = min(entry[0], float(c[8])), entry[1] + float(c[9])
        return sorted((o, link, round(d, 4), round(f, 2)) for (o, link), (d, f) in found.items())

    def grasped(self, side: str) -> str | None:
        """Name of the object welded to ``side``'s gripper, if any."""
        if side in self.claws:
            return self.claws[side].grasped
        return self.suctions[side].attached if side in self.suctions else None
