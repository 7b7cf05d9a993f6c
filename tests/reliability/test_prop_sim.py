"""Property: no field value of a command message makes a simulator handler raise (issue 17).

The handlers run in the simulator's main loop, so an exception there ends the simulation. The
properties feed random commands (known and unknown names, right and wrong ids, args that are
random JSON with huge integers, NaN, deep nesting, or not JSON at all) to every gripper kind and
random typed messages to the arm/head/IO handlers, and require that

* nothing raises, and nothing is caught by the last-resort guard either (a bad field is refused
  by validation, with a reason, not by an accident);
* what the simulator publishes every tick (EndEffectorState/Properties) still serialises.

Bounded in ``make test`` (profile ``ci``); ``make fuzz`` runs the ``deep`` profile.
"""

from __future__ import annotations

import io
import json
import math
from typing import Any

import genpy
from baxter_core_msgs.msg import (
    DigitalOutputCommand,
    EndEffectorCommand,
    EndEffectorProperties,
    EndEffectorState,
    HeadPanCommand,
    JointCommand,
)
from hypothesis import given
from hypothesis import strategies as st
from std_msgs.msg import Bool, Float64, UInt16

from baxter_sim import ros_bridge, ros_grippers
from baxter_sim.gripper_protocol import GripperCommand, make_gripper_protocol
from iropro_baxter.core.baxter import arm_joint_names

KINDS = ("electric", "suction", "none")
COMMANDS = (
    "go",
    "release",
    "stop",
    "configure",
    "calibrate",
    "clear_calibration",
    "reset",
    "reboot",
    "no_op",
    "set",
    "prepare_to_grip",
    "grip",
)
FIELDS = (
    "position",
    "velocity",
    "moving_force",
    "holding_force",
    "dead_zone",
    "grip_attempt_seconds",
    "vacuum_sensor_threshold",
    "blow_off_seconds",
)

numbers = st.one_of(
    st.integers(min_value=-(10**600), max_value=10**600),
    st.floats(allow_nan=True),
    st.floats(min_value=-200, max_value=200),
)
json_values = st.recursive(
    st.none() | st.booleans() | numbers | st.text(max_size=12),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=8,
)


def _nested(depth: int, brackets: str) -> str:
    return "".join(brackets[0] for _ in range(depth)) + "".join(brackets[1] for _ in range(depth))


args_texts = st.one_of(
    st.dictionaries(st.sampled_from(FIELDS) | st.text(max_size=8), json_values, max_size=4).map(json.dumps),
    json_values.map(json.dumps),
    st.text(max_size=60),
    st.builds(_nested, st.integers(1, 3000), st.sampled_from(["[]", "{}"])),
    st.builds(lambda d: '{"position": ' * d + "1" + "}" * d, st.integers(1, 2000)),
    st.just(""),
)
commands = st.tuples(
    st.sampled_from(COMMANDS) | st.text(max_size=12),
    args_texts,
    st.booleans(),  # True: the gripper's own id
    st.integers(-(2**31), 2**32 - 1),
    st.integers(0, 2**31 - 1),
)


def _state_serialises(proto: Any) -> None:
    EndEffectorState(**dict(proto.state_fields(1.0), timestamp=genpy.Time(1))).serialize(io.BytesIO())
    EndEffectorProperties(**proto.properties_fields()).serialize(io.BytesIO())


class _FakeFeedback:
    position_pct, moving, contact_object, gripping, force_pct = 50.0, False, None, False, 0.0
    vacuum_sensor, attached_object = 120, None


@given(st.sampled_from(KINDS), st.lists(commands, min_size=1, max_size=8))
def test_gripper_protocol_never_raises(kind: str, cmds: list[tuple[str, str, bool, int, int]]) -> None:
    proto = make_gripper_protocol(kind)
    now = 0.0
    for command, args, own_id, other_id, seq in cmds:
        proto.handle(GripperCommand(proto.id if own_id else other_id, command, args, "fuzz", seq), now)
        proto.update(now, _FakeFeedback())
        now += 0.01
    notes = proto.drain_log()
    assert not [n for n in notes if "could not be applied" in n], notes  # validation refused them, not the guard
    assert all(len(n) < 600 for n in notes)
    _state_serialises(proto)


class _Quiet:
    def __init__(self, *args: Any, **kw: Any) -> None:
        pass

    def get_num_connections(self) -> int:
        return 0


def _silence(module: Any, logs: list[str]) -> None:
    module.rospy.Publisher = module.rospy.Subscriber = _Quiet  # restored by the caller
    for name in ("logwarn_throttle_identical", "logerr_throttle_identical", "logwarn_throttle", "logwarn", "logerr"):
        setattr(module.rospy, name, (lambda *a: logs.append(str(a[-1]))))


class _Saved:
    """Save and restore rospy attributes (a function-scoped fixture cannot be used with @given)."""

    NAMES = (
        "Publisher",
        "Subscriber",
        "logwarn_throttle_identical",
        "logerr_throttle_identical",
        "logwarn_throttle",
        "logwarn",
        "logerr",
    )

    def __init__(self, rospy: Any) -> None:
        self.rospy, self.saved = rospy, {n: getattr(rospy, n) for n in self.NAMES}

    def __enter__(self) -> list[str]:
        logs: list[str] = []
        _silence(ros_grippers, logs)
        return logs

    def __exit__(self, *exc: Any) -> None:
        for n, v in self.saved.items():
            setattr(self.rospy, n, v)


@given(st.lists(st.tuples(st.sampled_from(["left", "right"]), commands), min_size=1, max_size=10))
def test_gripper_bridge_never_raises(msgs: list[tuple[str, tuple[str, str, bool, int, int]]]) -> None:
    with _Saved(ros_grippers.rospy) as logs:
        b = ros_grippers.GripperBridge(world=None, kinds={"left": "electric", "right": "suction"})
        for side, (command, args, own_id, other_id, seq) in msgs:
            hw = b.protocols[side].id if own_id else other_id
            b._receive(side, EndEffectorCommand(id=hw, command=command, args=args, sender="fuzz", sequence=seq))
        b.apply_commands(0.0)
    assert not [m for m in logs if "dropped a command" in m or "could not be applied" in m], logs
    for side in ("left", "right"):
        _state_serialises(b.protocols[side])


class _FakeArm:
    def __init__(self) -> None:
        self.calls: list[tuple[str, Any]] = []

    def __getattr__(self, name: str) -> Any:
        return lambda *a: self.calls.append((name, a))


class _FakeWorld:
    time = 0.0

    def __init__(self) -> None:
        self.arms = {"left": _FakeArm(), "right": _FakeArm()}
        self.head: list[tuple[float, float]] = []

    def arm(self, side: str) -> _FakeArm:
        return self.arms[side]

    def set_head_pan(self, target: float, speed: float) -> None:
        self.head.append((target, speed))

    def set_enabled(self, on: bool) -> None:
        pass


floats = st.floats(allow_nan=True, allow_infinity=True)
joint_names = st.sampled_from(arm_joint_names("left") + arm_joint_names("right")) | st.text(max_size=10)
messages = st.one_of(
    st.builds(
        lambda m, n, c: ("joint_command", JointCommand(mode=m, names=n, command=c)),
        st.integers(-128, 127),
        st.lists(joint_names, max_size=8),
        st.lists(floats, max_size=8),
    ),
    st.builds(lambda x: ("set_speed_ratio", Float64(data=x)), floats),
    st.builds(lambda x: ("joint_command_timeout", Float64(data=x)), floats),
    st.builds(
        lambda t, s, e: ("head_pan", HeadPanCommand(target=t, speed_ratio=s, enable_pan_request=e)),
        floats,
        floats,
        st.integers(0, 255),
    ),
    st.builds(
        lambda n, v: ("digital_io", DigitalOutputCommand(name=n, value=v)),
        st.sampled_from(ros_bridge.IO_OUTPUTS) | st.text(max_size=20),
        st.booleans(),
    ),
    st.builds(lambda x: ("rate", UInt16(data=x)), st.integers(0, 65535)),
    st.builds(lambda x: ("enable", Bool(data=x)), st.booleans()),
)


@given(st.lists(st.tuples(st.sampled_from(["left", "right"]), messages), min_size=1, max_size=12))
def test_arm_head_io_handlers_never_raise(msgs: list[tuple[str, tuple[str, Any]]]) -> None:
    rospy = ros_bridge.rospy
    saved = {n: getattr(rospy, n) for n in _Saved.NAMES}
    logs: list[str] = []
    try:
        _silence(ros_bridge, logs)
        world = _FakeWorld()
        b = ros_bridge.SdkBridge(world)
        b.robot.enable(True)
        handlers = {
            "joint_command": b._on_joint_command,
            "set_speed_ratio": b._on_speed_ratio,
            "joint_command_timeout": b._on_timeout,
        }
        for side, (what, msg) in msgs:
            if what in handlers:
                b._receive(lambda m, s=side, h=handlers[what]: h(s, m), msg)
            else:
                b._receive(
                    {
                        "head_pan": b._on_head_pan,
                        "digital_io": b._on_digital_output,
                        "rate": b._on_rate,
                        "enable": lambda m: b.robot.enable(bool(m.data)),
                    }[what],
                    msg,
                )
        b.apply_commands()
    finally:
        for n, v in saved.items():
            setattr(rospy, n, v)
    assert not [m for m in logs if m.startswith("baxter_sim: dropped")], logs  # refused by validation
    for arm in world.arms.values():  # what reached the arm is finite
        for name, args in arm.calls:
            values = args[0].values() if isinstance(args[0], dict) else [args[0]]
            assert all(math.isfinite(v) for v in values), (name, args)
    assert all(math.isfinite(t) and 0.0 <= s <= 1.0 for t, s in world.head)
