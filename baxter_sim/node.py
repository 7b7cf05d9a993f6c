"""``baxter_sim`` node: one process, one thread owning pybullet, speaking the Baxter SDK topics.

Each loop iteration is one 10 ms control tick: apply queued ROS commands, run the gripper
protocols, step the physics, publish state (and ``/clock`` in sim-time mode). In wall-clock mode
the loop is paced to real time; in sim-time mode it runs as fast as the machine allows (or at
``~rate_factor`` × real time), but never ahead of its clients:

**Leases (sim-time mode only).** A client whose results depend on sim time (the robot adapter
of the product, the perception node, the GUI: ``iropro_baxter.robot.sim_lease``) publishes the
sim time it has observed on ``/baxter_sim/lease`` (``iropro_msgs/SimLease``) whenever its
``/clock`` moves. Before each tick the loop asks :class:`~baxter_sim.clock_lease.LeaseBook`
whether the next tick's time is at most ``~lease_lead`` (40 ms) beyond the slowest live lease,
and otherwise waits for a renewal (serving the main-thread services meanwhile). So a client
that gets no CPU on a loaded machine finds the world as it left it, and a scenario's outcome does
not depend on the load (issue 17 item 9). A lease silent for ``~lease_grace`` (2 s) of wall clock
expires and a released one ends at once, so a killed client never freezes the simulator; with no
lease it runs free as before. ``~lease_await`` names a client the clock also waits for while it
has no lease (at start and between two of its runs: ``iropro run``'s scenario process), at most
30 s of wall clock at a time. Wall-clock mode has no leases (a real robot does not wait).

Run: ``rosrun iropro_baxter baxter_sim _scene:=... _sim_time:=true`` or ``roslaunch iropro_baxter
sim.launch``. Parameters: :class:`baxter_sim.config.SimConfig`.
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pybullet
import rospy
from rosgraph_msgs.msg import Clock

from iropro_baxter.core.baxter import SIDES, RobotConfig, build_urdf, write_urdf

from .clock_lease import LEASE_TOPIC, LeaseBook
from .config import SimConfig

SOFTWARE_VERSION = "1.2.0"
#: Parameters a reset reads again (SimNode.reset); the others need a restart (grippers, Kinect size...).
RESET_PARAMS = ("scene", "seed", "kinect_noise", "kinect_seed")
#: s of wall clock between repeats of the state topics while a lease holds the clock (the SDK
#: client takes a state topic silent for 3 s for a lost robot).
HELD_REPEAT_S = 0.5
#: place_object puts objects at most this far from the base along x and y (metres).
PLACE_LIMIT_M = 3.0


def _cache_dir() -> Path:
    base = Path(os.environ.get("ROS_HOME", Path.home() / ".ros"))
    return base / "baxter_sim"


def _own_clock() -> None:
    """Stop this process listening to the ``/clock`` it publishes; the tick sets its time instead.

    Why: under ``/use_sim_time`` rospy subscribes every node to ``/clock``, this one too. Each
    tick then sent the clock to itself over TCP and woke a receive thread that competed with the
    physics thread for the GIL (py-spy put 15 % of the simulator's samples in publishing
    ``/clock``, waits included; no wall-clock gain could be measured from this change alone).
    rospy keeps the subscriber in ``rospy.impl.simtime`` (ROS 1 noetic and Debian 12's ros-comm
    alike)."""
    from rospy.impl import simtime

    sub = getattr(simtime, "_clock_sub", None)
    if sub is not None:
        sub.unregister()
        simtime._clock_sub = None


class SimNode:
    """Owns the world and the ROS bridges; :meth:`spin` is the main loop."""

    def __init__(self, cfg: SimConfig) -> None:
        from pybullet_utils.bullet_client import BulletClient

        from .ros_bridge import SdkBridge
        from .ros_collision import CollisionAvoidanceBridge
        from .ros_grippers import GripperBridge
        from .ros_services import IKServer, MainThreadServices
        from .ros_stream import StreamPlayer
        from .scene import load_scene

        self.cfg = cfg
        self.robot_cfg = RobotConfig(left=cfg.left_gripper, right=cfg.right_gripper)  # type: ignore[arg-type]
        self.scene = load_scene(Path(cfg.scene))
        if cfg.seed >= 0:
            self.scene = dataclasses.replace(self.scene, seed=cfg.seed)
        self.client = BulletClient(connection_mode=pybullet.GUI if cfg.gui else pybullet.DIRECT)
        tag = f"{cfg.left_gripper}_{cfg.right_gripper}"
        self.urdf_path = write_urdf(_cache_dir() / f"baxter_{tag}.urdf", self.robot_cfg)
        rospy.set_param("/rethink/software_version", SOFTWARE_VERSION)
        if not rospy.has_param("/robot_description"):
            rospy.set_param("/robot_description", build_urdf(self.robot_cfg, mesh_uri="file"))
        # latched: a client that connects while the clock stands (``~lease_await``) still learns the
        # time at once, and so can take the lease the clock waits for
        self.clock_pub = (
            rospy.Publisher("/clock", Clock, queue_size=None, tcp_nodelay=True, latch=True) if cfg.sim_time else None
        )
        if self.clock_pub:
            _own_clock()
            self.clock_pub.publish(Clock(clock=rospy.Time(0)))
        self.leases: LeaseBook | None = None
        self._lease_event = threading.Event()
        if cfg.sim_time:
            from iropro_msgs.msg import SimLease

            self.leases = LeaseBook(
                lead=cfg.lease_lead, grace=cfg.lease_grace, awaited=cfg.lease_await, await_max=cfg.lease_await_max
            )
            rospy.Subscriber(LEASE_TOPIC, SimLease, self._on_lease, queue_size=None, tcp_nodelay=True)
        self.world = self._make_world()
        self.latest_joints: dict[str, float] = {}
        self.bridge = SdkBridge(self.world, io_rate=cfg.io_rate, sync_publish=cfg.sim_time)
        self.streams = StreamPlayer(self.bridge, sync_publish=cfg.sim_time)
        self.grippers = GripperBridge(
            self.world, {"left": cfg.left_gripper, "right": cfg.right_gripper}, sync_publish=cfg.sim_time
        )
        self.ik = IKServer(self.urdf_path, lambda: self.latest_joints)
        self.collision = CollisionAvoidanceBridge(lambda: self.world, sync_publish=cfg.sim_time)
        self.services = MainThreadServices()
        self.kinect = None
        if cfg.kinect:
            from .ros_kinect import KinectBridge

            self.kinect = KinectBridge(
                lambda: self.world,
                cfg.kinect_rate,
                cfg.kinect_width,
                cfg.kinect_height,
                cfg.mount(),
                cfg.kinect_noise,
                cfg.kinect_seed,
            )
        rospy.loginfo(
            f"baxter_sim: scene {cfg.scene}, grippers left={cfg.left_gripper} right={cfg.right_gripper}, "
            f"{'sim time' if cfg.sim_time else 'wall clock'}; robot starts disabled"
        )

    def _make_world(self, start_tick: int = 0) -> Any:
        from .world import SimWorld

        return SimWorld(self.client, self.scene, self.robot_cfg, start_tick=start_tick)

    def _stamp(self) -> rospy.Time:
        return rospy.Time.from_sec(self.world.time) if self.cfg.sim_time else rospy.Time.now()

    def ground_truth(self) -> dict:
        """Object poses, contacts and grasps (tests and benchmarks only; perception never reads it)."""
        objs = {
            name: {
                "type": o.type,
                "position": list(map(float, o.position)),
                "orientation": list(map(float, o.orientation_xyzw)),
                "dims": list(map(float, o.dims)),
            }
            for name, o in self.world.objects().items()
        }
        return {
            "time": self.world.time,
            "objects": objs,
            "contacts": [list(c) for c in self.world.contacts()],
            "robot_touches": [list(c) for c in self.world.robot_touches()],
            "grasped": {s: self.world.grasped(s) for s in SIDES},
            "joints": self.latest_joints,
        }

    def reset(self) -> str:
        """Back to a scene's start: objects, arms at neutral, robot disabled, grippers fresh.

        The scene is read again from ``~scene`` and ``~seed`` and the Kinect's noise from
        ``~kinect_noise`` and ``~kinect_seed``, so one running simulator serves a sequence of
        scenarios (``iropro run`` sets them, then resets: no restart per run). A bad scene is
        refused with its reason and the old world stays. The clock does not go back: the new
        world starts at the old one's time (clients see one monotonic ``/clock``, and a cloud
        or a lease from before the reset is older than anything after it).
        """
        from .robot_state import RobotStateMachine
        from .scene import load_scene

        params = rospy.get_param("~", {})
        cfg = SimConfig.from_params({k: v for k, v in params.items() if k in RESET_PARAMS})
        scene = load_scene(Path(cfg.scene))  # SceneError/ValueError: refused before anything changes
        if cfg.seed >= 0:
            scene = dataclasses.replace(scene, seed=cfg.seed)
        self.cfg = dataclasses.replace(self.cfg, **{k: getattr(cfg, k) for k in RESET_PARAMS if k in params})
        self.scene = scene
        start = self.world.tick0 + self.world.ticks + 1
        self.streams.abort_all("the simulator was reset")
        self.client.resetSimulation()
        self.world = self._make_world(start)
        self.bridge.world = self.world
        self.bridge.robot = RobotStateMachine()
        self.grippers.reset(self.world)
        if self.kinect is not None:
            self.kinect.reseed(self.cfg.kinect_noise, self.cfg.kinect_seed)
        text = (
            f"scene {Path(self.cfg.scene).name} (seed {self.scene.seed}) reset at sim time {self.world.time:.2f}; "
            f"robot disabled, arms at neutral"
        )
        rospy.loginfo(f"baxter_sim: {text}")
        return text

    def place_object(self, name: str, x: float, y: float) -> str:
        """Put object ``name`` upright on the table at (x, y), as a person would by hand."""
        body = self.world.bodies.get(name)
        if body is None:
            raise ValueError(f"no object {name!r}; objects: {sorted(self.world.bodies)}")
        if any(self.world.grasped(s) == name for s in SIDES):
            raise ValueError(f"{name} is held by a gripper; release it first")
        if not (math.isfinite(x) and math.isfinite(y)) or max(abs(x), abs(y)) > PLACE_LIMIT_M:
            raise ValueError(
                f"x and y must be finite numbers within {PLACE_LIMIT_M} m of the robot (metres, base "
                f"frame), got ({x}, {y})"
            )
        dims = self.world.objects()[name].dims
        z = self.scene.table.top_z + dims[2] / 2 + 0.002
        self.client.resetBasePositionAndOrientation(body, [x, y, z], [0, 0, 0, 1])
        self.client.changeDynamics(body, -1, activationState=pybullet.ACTIVATION_STATE_WAKE_UP)
        return f"{name} placed at ({x:.3f}, {y:.3f})"

    def tick(self) -> None:
        self.bridge.apply_commands()
        self.streams.step()
        self.grippers.apply_commands(self.world.time)
        self.services.serve(self.ground_truth, self.reset, self.place_object)
        self.grippers.step(self.world.time)
        self.world.step()
        stamp = self._stamp()
        if self.clock_pub:
            self.clock_pub.publish(Clock(clock=stamp))
            rospy.rostime._set_rostime(stamp)  # this node's own time: see _own_clock
        self.latest_joints = self.bridge.publish(stamp)
        self.grippers.publish(self.world.time, stamp)
        self.collision.tick(stamp)
        if self.kinect is not None:
            self.kinect.tick(self.world.time, stamp)

    def _on_lease(self, msg: Any) -> None:
        """A client renewed or released its lease (rospy thread: record it, wake the loop)."""
        assert self.leases is not None
        try:
            if msg.release:
                self.leases.release(str(msg.holder))
            else:
                self.leases.renew(str(msg.holder), msg.observed.to_sec(), time.monotonic())
        except Exception as e:  # a malformed lease must not kill the subscriber thread
            rospy.logwarn_throttle(5.0, f"baxter_sim: lease message ignored: {type(e).__name__}: {e}")
        self._lease_event.set()

    def _log_lease_notes(self) -> None:
        assert self.leases is not None
        for note in self.leases.drain_notes():
            if "refused" in note or "ignored" in note:  # bad lease messages: at most one line per 5 s
                rospy.logwarn_throttle(5.0, f"baxter_sim: {note}")
            elif "expired" in note or "stuck" in note:
                rospy.logwarn(f"baxter_sim: {note}")
            else:
                rospy.loginfo(f"baxter_sim: {note}")

    def wait_for_leases(self) -> bool:
        """Hold the clock until every live lease lets the next tick happen; True if it had to wait.

        Main-thread services (ground truth, reset, place) are served meanwhile, so a client
        that holds the clock can still ask for them."""
        if self.leases is None:
            return False
        waited = False
        repeat_at = time.monotonic() + HELD_REPEAT_S
        while not rospy.is_shutdown():
            self._lease_event.clear()
            ok = self.leases.may_step(self.world.time + self.world.dt, time.monotonic())
            self._log_lease_notes()
            if ok:
                break
            waited = True
            self.services.serve(self.ground_truth, self.reset, self.place_object)
            # commands and streams take effect at the next tick anyway; taking them now lets a
            # client hold the clock until the simulator has its stream (robot/io.py _play_in_sim)
            self.bridge.apply_commands()
            if self.kinect is not None:  # a client detecting with the clock held
                self.kinect.serve_requests(self._stamp())
            self._lease_event.wait(0.005)
            if time.monotonic() >= repeat_at:  # a held clock is not a lost robot (heartbeats are wall clock)
                repeat_at = time.monotonic() + HELD_REPEAT_S
                self.latest_joints = self.bridge.publish(self._stamp(), force=True)
                self.grippers.publish(self.world.time, self._stamp(), force=True)
        return waited

    def spin(self) -> None:
        dt = self.world.dt
        period = dt if not self.cfg.sim_time else (dt / self.cfg.rate_factor if self.cfg.rate_factor > 0 else 0.0)
        deadline = time.monotonic()
        while not rospy.is_shutdown():
            if self.wait_for_leases():
                deadline = time.monotonic()  # held by a client: no catching up on the wall clock
            if rospy.is_shutdown():
                break
            self.tick()
            if period <= 0:
                continue
            deadline += period
            lag = deadline - time.monotonic()
            if lag > 0:
                time.sleep(lag)
            elif lag < -0.1:
                rospy.logwarn_throttle(10.0, f"baxter_sim: running {-lag:.2f} s behind real time; skipping ahead")
                deadline = time.monotonic()
        self.ik.shutdown()


def main(argv: list[str] | None = None) -> None:
    """Entry point of ``rosrun iropro_baxter baxter_sim`` and the ``baxter-sim`` console script."""
    rospy.init_node("baxter_sim", argv=argv if argv is not None else sys.argv)
    # Hand the GIL back to the main (physics) thread quickly after rospy's I/O threads run.
    sys.setswitchinterval(0.0005)
    try:
        cfg = SimConfig.from_params(rospy.get_param("~", {}))
    except ValueError as e:
        rospy.logfatal(f"baxter_sim: {e}")
        sys.exit(2)
    if cfg.sim_time and not rospy.get_param("/use_sim_time", False):
        rospy.logwarn(
            "baxter_sim: ~sim_time is true but /use_sim_time is not set; set it before starting "
            "other nodes (sim.launch sim_time:=true does)"
        )
    from .scene import SceneError

    try:
        node = SimNode(cfg)
    except SceneError as e:  # one line naming the field, not a traceback
        rospy.logfatal(f"baxter_sim: {e}")
        sys.exit(2)
    node.spin()
