"""The Baxter SDK ROS interface of the simulator: topics of the robot, arms, head and IO.

Threading rule: rospy runs subscriber callbacks on its own threads, but pybullet belongs to the
node's main thread. Callbacks therefore only append ``(handler, msg)`` to a deque; the main loop
calls :meth:`SdkBridge.apply_commands` before each tick, which validates and applies them, and
:meth:`SdkBridge.publish` after it. Bad commands are logged (each distinct reason; identical
repeats once per second) and dropped, never raised. At most :data:`MAX_QUEUED` commands wait
between two ticks; more are dropped and counted, so a flood cannot grow memory.
"""

from __future__ import annotations

import collections
import math
from typing import Any, Callable

import rospy
from baxter_core_msgs.msg import (
    AssemblyState,
    DigitalIOState,
    DigitalOutputCommand,
    EndpointState,
    HeadPanCommand,
    HeadState,
    JointCommand,
    NavigatorState,
)
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Empty, Float64, UInt16

from iropro_baxter.core.baxter import SIDES, arm_joint_names

from .robot_state import RobotStateMachine

#: Digital IO the SDK constructors wait for: inputs (cuffs, buttons) and navigator lights (outputs).
IO_INPUTS = [f"{s}_{n}" for s in SIDES for n in ("lower_cuff", "lower_button", "upper_button", "shoulder_button")]
NAVIGATORS = [*SIDES, *(f"torso_{s}" for s in SIDES)]  # left, right, torso_left, torso_right
IO_OUTPUTS = [f"{loc}_{n}_light" for loc in NAVIGATORS for n in ("inner", "outer")]
NOD_SECONDS = 1.0
#: Commands (all topics) kept between two ticks.
MAX_QUEUED = 500
#: s of sim time between two messages of a state topic that did not change (20 Hz: the gripper
#: state rate baxter_interface's ``gripper_action.py`` assumes). See :class:`OnChange`.
UNCHANGED_PERIOD = 0.05


class OnChange:
    """Publish a slow-changing state topic (``/robot/state``, a gripper's state) when its content
    changes, else every :data:`UNCHANGED_PERIOD` of sim time.

    Why: the simulator sent ten messages per 10 ms tick, and the sends (~50 us each on loopback,
    plus each receiver's decoding) were a large share of a sim-time run's CPU. These topics are
    constant for seconds at a time; a reader still sees every change at the tick it happens, and
    a message at least every 50 ms keeps any staleness check (3 s) far away. An arm's endpoint
    state goes the same way (:func:`endpoint_content`): one arm rests while the other moves, and
    the two topics were 2 of the client's 4 messages a tick (-11 % of a Table I task 1 run's CPU
    at one in five ticks). Joint states stay at every tick (the contract's 100 Hz, and the
    client's heartbeat)."""

    def __init__(self, period: float = UNCHANGED_PERIOD) -> None:
        self.period = period
        self._last: Any = None
        self._at = -math.inf

    def due(self, content: Any, now: float, force: bool = False) -> bool:
        """Whether to publish ``content`` (hashable, without its stamp) at sim time ``now``;
        ``force``: yes (the simulator repeats its state while its clock is held)."""
        if force or content != self._last or now - self._at >= self.period - 1e-9 or now < self._at:
            self._last, self._at = content, now
            return True
        return False


Handler = Callable[[Any], None]


class SdkBridge:
    """Publishes robot/arm/head/IO state and applies their commands to a :class:`SimWorld`."""

    def __init__(self, world: Any, io_rate: float = 10.0, sync_publish: bool = False) -> None:
        self.world = world
        # Sim-time mode publishes synchronously: rospy's queued publishers yield the GIL on every
        # message (time.sleep(0) in QueuedConnection.write_data), which halved the real-time factor.
        self._q: int | None = None if sync_publish else 10
        self.robot = RobotStateMachine()
        self._inbox: collections.deque[tuple[Handler, Any]] = collections.deque()
        self._dropped = 0
        self._io_period = 1.0 / max(io_rate, 0.1)
        self._next_io = 0.0
        self._nod_until = -1.0
        self._outputs = {name: False for name in IO_OUTPUTS}
        self._arm_names = {side: set(arm_joint_names(side)) for side in SIDES}
        self.requested_rate = 100
        #: Called with the side and mode after a valid joint command was applied (``ros_stream.py``).
        self.on_joint_command: Callable[[str, int], None] | None = None
        self._make_pubs()
        self._make_subs()

    # ------------------------------------------------------------------ wiring
    def _make_pubs(self) -> None:
        P = rospy.Publisher
        q = self._q
        self.pub_state = P("/robot/state", AssemblyState, queue_size=q)
        self._state_gate = OnChange()
        self.pub_joints = P("/robot/joint_states", JointState, queue_size=q, tcp_nodelay=True)
        self.pub_endpoint = {
            s: P(f"/robot/limb/{s}/endpoint_state", EndpointState, queue_size=q, tcp_nodelay=True) for s in SIDES
        }
        self._endpoint_gates = {s: OnChange() for s in SIDES}
        self.pub_head = P("/robot/head/head_state", HeadState, queue_size=q)
        self.pub_io = {
            n: P(f"/robot/digital_io/{n}/state", DigitalIOState, queue_size=1, latch=True)
            for n in IO_INPUTS + IO_OUTPUTS
        }
        self.pub_nav = {
            loc: P(f"/robot/navigators/{loc}_navigator/state", NavigatorState, queue_size=1, latch=True)
            for loc in NAVIGATORS
        }

    def _sub(self, topic: str, typ: type, handler: Handler, **kw: Any) -> None:
        rospy.Subscriber(topic, typ, lambda m, h=handler: self._receive(h, m), **kw)

    def subscribe(self, topic: str, typ: type, handler: Handler) -> None:
        """Another bridge's topic through this inbox: its messages and the SDK commands are
        handled in arrival order on the main thread (``ros_stream.py``)."""
        self._sub(topic, typ, handler, queue_size=10, tcp_nodelay=True)

    def _receive(self, handler: Handler, msg: Any) -> None:
        """Subscriber callback (rospy's thread): queue for the main loop, bounded."""
        if len(self._inbox) >= MAX_QUEUED:
            self._dropped += 1
            return
        self._inbox.append((handler, msg))

    def _make_subs(self) -> None:
        self._sub("/robot/set_super_enable", Bool, lambda m: self.robot.enable(bool(m.data)))
        self._sub("/robot/set_super_reset", Empty, lambda m: self.robot.reset())
        self._sub("/robot/set_super_stop", Empty, lambda m: self.robot.stop())
        self._sub("/robot/joint_state_publish_rate", UInt16, self._on_rate)
        for side in SIDES:
            self._sub(
                f"/robot/limb/{side}/joint_command",
                JointCommand,
                lambda m, s=side: self._on_joint_command(s, m),
                queue_size=10,
                tcp_nodelay=True,
            )
            self._sub(f"/robot/limb/{side}/set_speed_ratio", Float64, lambda m, s=side: self._on_speed_ratio(s, m))
            self._sub(f"/robot/limb/{side}/joint_command_timeout", Float64, lambda m, s=side: self._on_timeout(s, m))
        self._sub("/robot/head/command_head_pan", HeadPanCommand, self._on_head_pan)
        self._sub("/robot/head/command_head_nod", Bool, self._on_head_nod)
        self._sub("/robot/digital_io/command", DigitalOutputCommand, self._on_digital_output)

    # ---------------------------------------------------------------- commands
    def apply_commands(self) -> None:
        """Apply every queued command in arrival order (main thread only)."""
        if self._dropped:
            dropped, self._dropped = self._dropped, 0
            rospy.logwarn_throttle(
                1.0, f"baxter_sim: dropped {dropped} command(s): more than {MAX_QUEUED} arrived within one 10 ms tick"
            )
        while self._inbox:
            handler, msg = self._inbox.popleft()
            try:
                handler(msg)
            except Exception as e:  # a bad message must never stop the simulator
                rospy.logerr_throttle_identical(
                    1.0, f"baxter_sim: dropped {type(msg).__name__}: {type(e).__name__}: {str(e)[:200]}"
                )
        self.world.set_enabled(self.robot.enabled)

    def _on_rate(self, msg: UInt16) -> None:
        self.requested_rate = int(msg.data)  # accepted for compatibility; state topics stay at 100 Hz

    def _on_joint_command(self, side: str, msg: JointCommand) -> None:
        problem = validate_joint_command(msg, self._arm_names[side])
        if problem:
            rospy.logwarn_throttle_identical(1.0, f"baxter_sim: ignored /robot/limb/{side}/joint_command: {problem}")
            return
        if not self.robot.enabled:
            rospy.logwarn_throttle(
                2.0,
                f"baxter_sim: joint_command on {side} ignored: robot is disabled. "
                "Enable the robot (rostopic pub /robot/set_super_enable std_msgs/Bool true)",
            )
            return
        targets = dict(zip(msg.names, msg.command))
        arm = self.world.arm(side)
        if msg.mode == JointCommand.POSITION_MODE:
            arm.set_positions(targets, raw=False)
        elif msg.mode == JointCommand.RAW_POSITION_MODE:
            arm.set_positions(targets, raw=True)
        elif msg.mode == JointCommand.VELOCITY_MODE:
            arm.set_velocities(targets)
        else:
            arm.set_torques(targets)
        if self.on_joint_command is not None:
            self.on_joint_command(side, int(msg.mode))

    def _on_speed_ratio(self, side: str, msg: Float64) -> None:
        if not math.isfinite(msg.data):
            rospy.logwarn_throttle_identical(
                1.0, f"baxter_sim: set_speed_ratio on {side} must be finite, got {msg.data}"
            )
            return
        self.world.arm(side).set_speed_ratio(min(max(msg.data, 0.0), 1.0))

    def _on_timeout(self, side: str, msg: Float64) -> None:
        if not math.isfinite(msg.data) or msg.data <= 0:
            rospy.logwarn_throttle_identical(
                1.0, f"baxter_sim: joint_command_timeout on {side} must be a finite number > 0 s, got {msg.data}"
            )
            return
        self.world.arm(side).set_command_timeout(float(msg.data))

    def _on_head_pan(self, msg: HeadPanCommand) -> None:
        if not (math.isfinite(msg.target) and math.isfinite(msg.speed_ratio)):
            rospy.logwarn_throttle_identical(1.0, "baxter_sim: command_head_pan needs finite target and speed_ratio")
            return
        if not self.robot.enabled:
            rospy.logwarn_throttle(2.0, "baxter_sim: head pan ignored: robot is disabled")
            return
        if msg.enable_pan_request != HeadPanCommand.REQUEST_PAN_DISABLE:
            self.world.set_head_pan(float(msg.target), min(max(float(msg.speed_ratio), 0.0), 1.0))

    def _on_head_nod(self, msg: Bool) -> None:
        if msg.data and self.robot.enabled:
            self._nod_until = self.world.time + NOD_SECONDS

    def _on_digital_output(self, msg: DigitalOutputCommand) -> None:
        if msg.name not in self._outputs:
            name = msg.name if len(msg.name) <= 80 else msg.name[:77] + "..."
            rospy.logwarn_throttle_identical(
                1.0, f"baxter_sim: digital_io/command: {name!r} is not an output; outputs are {sorted(self._outputs)}"
            )
            return
        self._outputs[msg.name] = bool(msg.value)
        self._next_io = 0.0  # publish the change at once

    # ----------------------------------------------------------------- publish
    def publish(self, stamp: rospy.Time, force: bool = False) -> dict[str, float]:
        """Publish all state topics for the current tick; returns the joint positions by name.

        Messages are only built for topics that have subscribers (building genpy messages is a
        large share of a tick in sim-time mode); ``/robot/state`` and each arm's endpoint state
        only when it changed or every :data:`UNCHANGED_PERIOD` (:class:`OnChange`; ``force``: now).
        """
        if self.pub_state.get_num_connections():
            fields = self.robot.fields()
            if self._state_gate.due(tuple(sorted(fields.items())), stamp.to_sec(), force):
                self.pub_state.publish(AssemblyState(**fields))
        names, pos, vel, eff = self.world.joint_state()
        if self.pub_joints.get_num_connections():
            js = JointState(name=list(names), position=list(pos), velocity=list(vel), effort=list(eff))
            js.header.stamp = stamp
            self.pub_joints.publish(js)
        for side in SIDES:
            if self.pub_endpoint[side].get_num_connections():
                reading = self.world.endpoint_state(side)
                if self._endpoint_gates[side].due(endpoint_content(reading), stamp.to_sec(), force):
                    self.pub_endpoint[side].publish(endpoint_msg(reading, stamp))
        if self.pub_head.get_num_connections():
            pan, turning = self.world.head_state()
            self.pub_head.publish(
                HeadState(pan=pan, isTurning=turning, isNodding=self.world.time < self._nod_until, isPanEnabled=True)
            )
        if self.world.time >= self._next_io:
            self._next_io = self.world.time + self._io_period
            self._publish_io()
        return dict(zip(names, pos))

    def _publish_io(self) -> None:
        for name in IO_INPUTS:
            self.pub_io[name].publish(DigitalIOState(state=DigitalIOState.OFF, isInputOnly=True))
        for name, on in self._outputs.items():
            self.pub_io[name].publish(DigitalIOState(state=int(on), isInputOnly=False))
        for loc in NAVIGATORS:
            lights = [self._outputs[f"{loc}_inner_light"], self._outputs[f"{loc}_outer_light"]]
            self.pub_nav[loc].publish(
                NavigatorState(
                    button_names=["ok", "back", "show"],
                    buttons=[False] * 3,
                    wheel=0,
                    light_names=["inner", "outer"],
                    lights=lights,
                )
            )


def validate_joint_command(msg: JointCommand, allowed: set[str]) -> str | None:
    """Return why ``msg`` cannot be applied to an arm with joints ``allowed``, or None if it can."""
    if msg.mode not in (1, 2, 3, 4):
        return f"mode {msg.mode} is unknown; use 1 POSITION, 2 VELOCITY, 3 TORQUE or 4 RAW_POSITION"
    if len(msg.names) != len(msg.command):
        return f"{len(msg.names)} names but {len(msg.command)} command values; give one value per name"
    if not msg.names:
        return "no joints named"
    unknown = [n if len(n) <= 40 else n[:37] + "..." for n in msg.names if n not in allowed]
    if unknown:
        more = f" and {len(unknown) - 5} more" if len(unknown) > 5 else ""
        return f"unknown joint name(s) {unknown[:5]}{more}; this arm's joints are {sorted(allowed)}"
    if len(set(msg.names)) != len(msg.names):
        return "a joint is named twice"
    bad = [n for n, v in zip(msg.names, msg.command) if not math.isfinite(v)]
    if bad:
        return f"non-finite value (NaN or inf) for {bad}"
    return None


def endpoint_content(reading: Any) -> tuple[float, ...]:
    """What decides whether an endpoint state changed (:class:`OnChange`): position and
    orientation to 1e-5 (10 um), twist to 1e-4 (0.1 mm/s), the wrench as is. A resting arm's
    pose moves by less than that from tick to tick; a moving one by more every tick."""
    pose = (*reading.position, *reading.orientation)
    twist = (*reading.linear_velocity, *reading.angular_velocity)
    return (
        *(round(float(v), 5) for v in pose),
        *(round(float(v), 4) for v in twist),
        *map(float, reading.force),
        *map(float, reading.torque),
    )


def endpoint_msg(reading: Any, stamp: rospy.Time) -> EndpointState:
    """EndpointState in frame ``base`` from a world endpoint reading (quaternion xyzw)."""
    m = EndpointState()
    m.header.stamp = stamp
    m.header.frame_id = "base"
    p, q = m.pose.position, m.pose.orientation
    p.x, p.y, p.z = map(float, reading.position)
    q.x, q.y, q.z, q.w = map(float, reading.orientation)
    m.twist.linear.x, m.twist.linear.y, m.twist.linear.z = map(float, reading.linear_velocity)
    m.twist.angular.x, m.twist.angular.y, m.twist.angular.z = map(float, reading.angular_velocity)
    m.wrench.force.x, m.wrench.force.y, m.wrench.force.z = map(float, reading.force)
    m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z = map(float, reading.torque)
    return m
