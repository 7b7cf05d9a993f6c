"""Gripper commands that killed the simulator (issue 17, item 1), one regression test per class.

Each used to raise out of the main loop: a 400-digit integer in a numeric field (OverflowError in
``float``/``math.isfinite``), deeply nested ``args`` (RecursionError in ``json.loads``). Now the
protocol ignores the command and says why, and the ROS edge (``GripperBridge``) logs the reason
and keeps serving; its state stays publishable.
"""

from __future__ import annotations

import io
import json
from typing import Any

import badkit as K
import genpy
import pytest
from baxter_core_msgs.msg import EndEffectorCommand, EndEffectorState

from baxter_sim import ros_grippers
from baxter_sim.gripper_protocol import (
    MAX_ARGS_CHARS,
    ElectricGripperProtocol,
    GripperCommand,
    NoGripperProtocol,
    SuctionGripperProtocol,
)

HUGE = 10**400  # a 401-digit JSON integer: beyond float range


def cmd(g: Any, command: str, args: str | dict, seq: int = 1) -> GripperCommand:
    text = args if isinstance(args, str) else json.dumps(args)
    return GripperCommand(id=g.id, command=command, args=text, sender="test", sequence=seq)


def publishable(g: Any) -> None:
    """The state the bridge publishes every tick still serialises (else publish would raise)."""
    fields = dict(g.state_fields(1.0), timestamp=genpy.Time(1))  # the bridge stamps it so
    EndEffectorState(**fields).serialize(io.BytesIO())


ROWS = [
    pytest.param(
        ElectricGripperProtocol,
        "go",
        {"position": HUGE},
        ["'position' must be a number"],
        id="sim-go-position-400-digits",
    ),
    pytest.param(
        ElectricGripperProtocol, "go", '{"position": NaN}', ["'position' must be a number"], id="sim-go-position-nan"
    ),
    pytest.param(
        ElectricGripperProtocol,
        "configure",
        {"moving_force": HUGE},
        ["ignored parameters", "moving_force", "finite number"],
        id="sim-configure-moving-force-400-digits",
    ),
    pytest.param(
        ElectricGripperProtocol,
        "configure",
        {"holding_force": -HUGE},
        ["ignored parameters", "holding_force"],
        id="sim-configure-holding-force-400-digits",
    ),
    pytest.param(
        SuctionGripperProtocol,
        "go",
        {"grip_attempt_seconds": HUGE},
        ["'grip_attempt_seconds' must be a finite number", "401-digit"],
        id="sim-suction-attempt-400-digits",
    ),
    pytest.param(
        SuctionGripperProtocol,
        "go",
        '{"grip_attempt_seconds": Infinity}',
        ["'grip_attempt_seconds' must be a finite number"],
        id="sim-suction-attempt-infinite",
    ),
    pytest.param(
        SuctionGripperProtocol,
        "configure",
        {"vacuum_sensor_threshold": HUGE},
        ["ignored parameters", "vacuum_sensor_threshold"],
        id="sim-suction-threshold-400-digits",
    ),
    pytest.param(
        ElectricGripperProtocol,
        "go",
        "[" * 2000 + "]" * 2000,
        ["nested 2000 levels deep", "flat"],
        id="sim-args-nested-2000-lists",
    ),
    pytest.param(
        SuctionGripperProtocol,
        "go",
        '{"a": ' * 3000 + "1" + "}" * 3000,
        ["characters long", f"at most {MAX_ARGS_CHARS}"],
        id="sim-args-too-long",
    ),
    pytest.param(
        NoGripperProtocol, "configure", '{"x": ' * 9 + "1" + "}" * 9, ["nested 9 levels"], id="sim-custom-args-nested"
    ),
]


@pytest.mark.parametrize("kind,command,args,words", ROWS)
def test_bad_gripper_field_is_ignored_with_a_reason(kind: type, command: str, args: Any, words: list[str]) -> None:
    g = kind()
    before = (dict(g.params), g.state_fields(0.0)["moving"], getattr(g, "target", None), getattr(g, "sucking", None))
    g.handle(cmd(g, command, args), 0.0)
    K.assert_says(g.last_reason or "", *words)
    after = (dict(g.params), g.state_fields(0.0)["moving"], getattr(g, "target", None), getattr(g, "sucking", None))
    assert after == before, "an ignored command changed the gripper"
    assert len(g.drain_log()[0]) < 400, "the reason must stay one short line"
    publishable(g)


def test_a_good_command_after_a_bad_one_is_carried_out() -> None:
    g = ElectricGripperProtocol()
    g.handle(cmd(g, "go", {"position": HUGE}), 0.0)
    g.handle(cmd(g, "go", {"position": 20.0}, seq=2), 0.1)
    assert g.last_reason is None and g.target == 20.0 and g.state_fields(0.1)["command_sequence"] == 2


def test_in_range_clipping_is_unchanged() -> None:
    """Finite values out of range are clipped, as before and as the SDK does."""
    g = ElectricGripperProtocol()
    g.handle(cmd(g, "configure", {"moving_force": 1e300, "holding_force": -5}), 0.0)
    assert (g.params["moving_force"], g.params["holding_force"]) == (100.0, 0.0)
    g.handle(cmd(g, "go", {"position": 1e300}, seq=2), 0.0)
    assert g.target == 100.0


def test_custom_state_and_properties_take_only_fields_that_fit_the_message() -> None:
    g = NoGripperProtocol()
    g.apply_custom_state({"gripping": HUGE, "position": float("nan"), "force": 12.5, "id": -1})
    g.apply_custom_properties({"product": ["not", "text"], "controls_grip": True, "id": HUGE, "bogus": 1})
    assert g.force == 12.5 and g.gripping == 0 and g.id == NoGripperProtocol.DEFAULT_ID
    assert g.properties_fields()["controls_grip"] is True and g.properties_fields()["product"] == "SDK End Effector"
    notes = " ".join(g.drain_log())
    K.assert_says(notes, "ignored gripping", "0..255", "ignored position", "finite number", "ignored id", "bogus")
    publishable(g)


# ------------------------------------------------------------------------------------- ROS edge
class _Quiet:
    """Stands in for rospy's Publisher/Subscriber: the bridge is exercised without a master."""

    def __init__(self, *args: Any, **kw: Any) -> None:
        pass

    def get_num_connections(self) -> int:
        return 0


@pytest.fixture
def bridge(monkeypatch: pytest.MonkeyPatch) -> tuple[Any, list[str]]:
    logs: list[str] = []
    monkeypatch.setattr(ros_grippers.rospy, "Publisher", _Quiet)
    monkeypatch.setattr(ros_grippers.rospy, "Subscriber", _Quiet)
    for name in ("logwarn_throttle_identical", "logerr_throttle_identical", "logwarn_throttle"):
        monkeypatch.setattr(ros_grippers.rospy, name, lambda period, msg: logs.append(msg))
    b = ros_grippers.GripperBridge(world=None, kinds={"left": "electric", "right": "suction"})
    return b, logs


def _msg(hw_id: int, command: str, args: str, seq: int) -> EndEffectorCommand:
    return EndEffectorCommand(id=hw_id, command=command, args=args, sender="fuzz", sequence=seq)


def test_bridge_logs_each_bad_command_and_keeps_serving(bridge: tuple[Any, list[str]]) -> None:
    b, logs = bridge
    left, right = b.protocols["left"], b.protocols["right"]
    b._receive("left", _msg(left.id, "go", json.dumps({"position": HUGE}), 1))
    b._receive("left", _msg(left.id, "configure", "[" * 1000, 2))
    b._receive("right", _msg(right.id, "go", json.dumps({"grip_attempt_seconds": HUGE}), 3))
    b._receive("left", _msg(left.id, "go", '{"position": 30}', 4))
    b.apply_commands(0.0)
    assert len(logs) == 3, logs  # each distinct reason, not one per second
    K.assert_says(logs[0], "left gripper", "'position' must be a number")
    K.assert_says(logs[1], "left gripper", "nested 1000 levels deep")
    K.assert_says(logs[2], "right gripper", "grip_attempt_seconds")
    assert left.target == 30.0 and not right.sucking


def test_bridge_survives_a_handler_that_raises(bridge: tuple[Any, list[str]], monkeypatch: pytest.MonkeyPatch) -> None:
    """The guard of the main loop: a failure nobody foresaw is logged, the next command runs."""
    b, logs = bridge
    left = b.protocols["left"]
    monkeypatch.setattr(left, "_cmd_stop", lambda args, now: 1 / 0)
    b._receive("left", _msg(left.id, "stop", "", 1))
    b._receive("left", _msg(left.id, "go", '{"position": 10}', 2))
    b.apply_commands(0.0)
    K.assert_says(" ".join(logs), "stop", "could not be applied", "ZeroDivisionError")
    assert left.target == 10.0


def test_bridge_queue_is_bounded(bridge: tuple[Any, list[str]]) -> None:
    b, logs = bridge
    left = b.protocols["left"]
    for i in range(ros_grippers.MAX_QUEUED + 50):
        b._receive("left", _msg(left.id, "no_op", "", i))
    assert len(b._inbox) == ros_grippers.MAX_QUEUED
    b.apply_commands(0.0)
    K.assert_says(" ".join(logs), "dropped 50 gripper command(s)", "at most 100 per second")
