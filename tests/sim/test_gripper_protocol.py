"""Gripper protocol state machines driven by fake physics (no ROS, no pybullet)."""

from __future__ import annotations

import json

import pytest

from baxter_sim.gripper_protocol import (
    ElectricGripperProtocol,
    FingerFeedback,
    FingerRequest,
    GripperCommand,
    NoGripperProtocol,
    SuctionFeedback,
    SuctionGripperProtocol,
    SuctionRequest,
    make_gripper_protocol,
)

DT = 0.01
STATE_KEYS = {
    "timestamp",
    "id",
    "enabled",
    "calibrated",
    "ready",
    "moving",
    "gripping",
    "missed",
    "error",
    "reverse",
    "position",
    "force",
    "state",
    "command",
    "command_sender",
    "command_sequence",
}
PROPERTY_KEYS = {
    "id",
    "ui_type",
    "manufacturer",
    "product",
    "serial_number",
    "hardware_rev",
    "firmware_rev",
    "firmware_date",
    "has_calibration",
    "controls_grip",
    "senses_grip",
    "reverses_grip",
    "controls_force",
    "senses_force",
    "controls_position",
    "senses_position",
    "properties",
}


class FakeFingers:
    """Fingers that move 2 %/tick toward the request and stall on an object at ``object_at``."""

    def __init__(self, position: float = 100.0, object_at: float | None = None) -> None:
        self.position, self.object_at, self.moving = position, object_at, False

    def feedback(self) -> FingerFeedback:
        touching = self.object_at is not None and abs(self.position - self.object_at) < 1e-6
        return FingerFeedback(
            self.position, self.moving, "cube" if touching else None, False, 40.0 if touching else 0.0
        )

    def apply(self, req: FingerRequest) -> None:
        goal = req.position_pct
        if self.object_at is not None and goal < self.object_at <= self.position:
            goal = self.object_at
        step = max(-2.0, min(2.0, goal - self.position))
        self.position += step
        self.moving = abs(step) > 1e-9


def run(g: ElectricGripperProtocol, fingers: FakeFingers, t: float, seconds: float) -> float:
    for _ in range(round(seconds / DT)):
        t += DT
        req = g.update(t, fingers.feedback())
        assert isinstance(req, FingerRequest)
        fingers.apply(req)
    return t


def cmd(g, command: str, args: object = None, seq: int = 1, sender: str = "/node_") -> GripperCommand:
    text = "" if args is None else json.dumps(args)
    return GripperCommand(g.id, command, text, sender + command, seq)


def test_fields_and_properties_complete() -> None:
    for g, ui, gid in (
        (ElectricGripperProtocol(), 2, 65538),
        (SuctionGripperProtocol(), 1, 65537),
        (NoGripperProtocol(), 3, 131073),
    ):
        s, p = g.state_fields(1.5), g.properties_fields()
        assert set(s) == STATE_KEYS and set(p) == PROPERTY_KEYS
        assert s["id"] == p["id"] == gid and p["ui_type"] == ui and s["timestamp"] == 1.5
    p = ElectricGripperProtocol().properties_fields()
    assert (p["serial_number"], p["hardware_rev"], p["firmware_rev"], p["firmware_date"]) == (
        "3712199347",
        "2",
        "3.0.0 5.5",
        "2014/7/24 18:30:00",
    )
    assert p["manufacturer"] == "Rethink Robotics" and p["has_calibration"] and p["controls_position"]
    p = NoGripperProtocol().properties_fields()
    assert (p["manufacturer"], p["product"]) == ("Rethink Research Robot", "SDK End Effector")
    assert make_gripper_protocol("none").UI_TYPE == 3
    with pytest.raises(ValueError):
        make_gripper_protocol("claw")


def test_echo_and_dedupe_one_calibration_for_100_repeats() -> None:
    g = ElectricGripperProtocol(start_calibrated=False)
    c = cmd(g, "calibrate", seq=7)
    t = 0.0
    g.handle(c, t)
    s = g.state_fields(t)
    assert (s["command"], s["command_sender"], s["command_sequence"]) == ("calibrate", "/node_calibrate", 7)
    assert s["calibrated"] == 0 and s["ready"] == 0
    fingers = FakeFingers(position=30.0)
    for i in range(100):  # the SDK's 100 Hz re-publishing while it waits
        t += DT
        g.handle(c, t)
        fingers.apply(g.update(t, fingers.feedback()))
        if g.state_fields(t)["calibrated"] == 1:
            break
    # One calibration of 0.5 s: repeats did not restart it.
    assert g.state_fields(t)["calibrated"] == 1 and g.state_fields(t)["ready"] == 1
    assert 0.45 <= t <= 0.6
    # A new sequence number is a new command.
    g.handle(cmd(g, "calibrate", seq=8), t)
    assert g.state_fields(t)["calibrated"] == 0


def test_clear_calibration_reset_reboot() -> None:
    g = ElectricGripperProtocol()
    g.handle(cmd(g, "clear_calibration", seq=1), 0.0)
    s = g.state_fields(0.0)
    assert (s["calibrated"], s["ready"]) == (0, 1)
    g.error = 1
    g.handle(cmd(g, "reset", seq=2), 0.1)
    assert (g.state_fields(0.1)["error"], g.state_fields(0.1)["ready"]) == (0, 1)
    g.calibrated, g.enabled = 1, 0
    g.handle(cmd(g, "reboot", seq=3), 0.2)
    s = g.state_fields(0.2)
    assert (s["enabled"], s["ready"], s["calibrated"]) == (1, 1, 0)


def test_go_refused_when_not_calibrated() -> None:
    g = ElectricGripperProtocol(start_calibrated=False)
    g.handle(cmd(g, "go", {"position": 0.0}), 0.0)
    assert "not calibrated" in (g.last_reason or "")
    fingers = FakeFingers()
    run(g, fingers, 0.0, 0.5)
    assert fingers.position == 100.0 and g.state_fields(0.5)["moving"] == 0
    assert any("not calibrated" in m for m in g.drain_log()) and g.drain_log() == []


def test_go_moves_then_reaches_target_and_clips() -> None:
    g, fingers = ElectricGripperProtocol(), FakeFingers()
    g.handle(
        cmd(g, "configure", {"velocity": 80.0, "moving_force": 55.0, "holding_force": 35.0, "dead_zone": 4.0}, seq=1),
        0.0,
    )
    assert g.params == {"velocity": 80.0, "moving_force": 55.0, "holding_force": 35.0, "dead_zone": 4.0}
    g.handle(cmd(g, "go", {"position": 150.0}, seq=2), 0.0)  # clipped to 100: already there
    t = run(g, fingers, 0.0, 0.05)
    assert g.state_fields(t)["moving"] == 0 and g.state_fields(t)["missed"] == 0
    g.handle(cmd(g, "go", {"position": 60.0}, seq=3), t)
    t = run(g, fingers, t, 0.1)
    s = g.state_fields(t)
    assert s["moving"] == 1 and 60.0 < s["position"] < 100.0
    t = run(g, fingers, t, 0.5)
    s = g.state_fields(t)
    assert s["moving"] == 0 and abs(s["position"] - 60.0) < 1.0 and s["gripping"] == 0
    assert s["missed"] == 1  # a closing move that met nothing


def test_go_close_on_object_grips_and_holds_with_holding_force() -> None:
    g, fingers = ElectricGripperProtocol(), FakeFingers(object_at=40.0)
    g.handle(cmd(g, "go", {"position": 0.0}), 0.0)
    t = run(g, fingers, 0.0, 1.0)
    s = g.state_fields(t)
    assert (s["gripping"], s["missed"], s["moving"]) == (1, 0, 0) and s["position"] == pytest.approx(40.0)
    assert g.update(t + DT, fingers.feedback()) == FingerRequest(0.0, 30.0, 50.0)
    # open() releases the object.
    g.handle(cmd(g, "go", {"position": 100.0}, seq=2), t)
    fingers.object_at = None
    t = run(g, fingers, t, 1.0)
    s = g.state_fields(t)
    assert (s["gripping"], s["missed"], s["moving"]) == (0, 0, 0) and s["position"] == pytest.approx(100.0)


def test_stop_holds_current_opening() -> None:
    g, fingers = ElectricGripperProtocol(), FakeFingers()
    g.handle(cmd(g, "go", {"position": 0.0}), 0.0)
    t = run(g, fingers, 0.0, 0.2)
    g.handle(cmd(g, "stop", seq=2), t)
    held = g.state_fields(t)["position"]
    t = run(g, fingers, t, 0.5)
    assert g.state_fields(t)["moving"] == 0 and fingers.position == pytest.approx(held, abs=2.0)


def test_wrong_id_and_bad_json_are_ignored() -> None:
    g = ElectricGripperProtocol()
    g.handle(GripperCommand(131073, "go", '{"position": 0}', "/x_go", 1), 0.0)
    assert "id" in (g.last_reason or "") and g.state_fields(0.0)["command"] == ""
    g.handle(GripperCommand(g.id, "go", "{position: 0", "/x_go", 2), 0.0)
    assert "JSON" in (g.last_reason or "") and g.state_fields(0.0)["command"] == ""
    g.handle(GripperCommand(g.id, "go", "[1, 2]", "/x_go", 3), 0.0)
    g.handle(GripperCommand(g.id, "fly", "", "/x_fly", 4), 0.0)
    assert len(g.drain_log()) == 4
    assert g.state_fields(0.0)["command_sequence"] == 0 and g.target == 100.0


def suction_tick(g: SuctionGripperProtocol, t: float, sensor: int, obj: str | None = None) -> SuctionRequest:
    req = g.update(t, SuctionFeedback(sensor, obj))
    assert isinstance(req, SuctionRequest)
    return req


def test_suction_grasp_state_json_and_blow_off() -> None:
    g = SuctionGripperProtocol()
    s = g.state_fields(0.0)
    assert (s["calibrated"], s["ready"], s["enabled"]) == (1, 1, 1)
    assert json.loads(s["state"]) == {"vacuum sensor": 0, "vacuum": False, "blowing": False, "sucking": False}
    g.handle(cmd(g, "configure", {"vacuum_sensor_threshold": 30.0, "blow_off_seconds": 0.3}), 0.0)
    g.handle(cmd(g, "go", {"grip_attempt_seconds": 2.0}, seq=2), 0.0)
    assert suction_tick(g, 0.01, 8) == SuctionRequest(on=True)
    st = json.loads(g.state_fields(0.01)["state"])
    assert st["sucking"] and not st["vacuum"] and g.gripping == 0
    suction_tick(g, 0.02, 70)  # 27 % < 30 % threshold
    assert not json.loads(g.state_fields(0.02)["state"])["vacuum"]
    suction_tick(g, 0.03, 80)  # 31 % > 30 %
    s = g.state_fields(0.03)
    assert json.loads(s["state"]) == {"vacuum sensor": 80, "vacuum": True, "blowing": False, "sucking": True}
    assert s["gripping"] == 1 and s["missed"] == 0
    suction_tick(g, 3.0, 200, "cube")  # holding has no deadline
    assert g.gripping == 1
    g.handle(cmd(g, "release", seq=3), 3.0)
    assert suction_tick(g, 3.01, 0) == SuctionRequest(on=False, blow=True)
    st = json.loads(g.state_fields(3.01)["state"])
    assert st["blowing"] and not st["sucking"] and g.gripping == 0
    assert suction_tick(g, 3.31, 0) == SuctionRequest(on=False, blow=False)
    st = json.loads(g.state_fields(3.31)["state"])
    assert not st["blowing"] and not st["sucking"]


def test_suction_gives_up_after_grip_attempt_seconds() -> None:
    g = SuctionGripperProtocol()
    g.handle(cmd(g, "go", {"grip_attempt_seconds": 0.5}), 0.0)
    t = 0.0
    while t < 0.49:
        t += DT
        assert suction_tick(g, t, 8).on
    assert suction_tick(g, 0.51, 8) == SuctionRequest(on=False)
    s = g.state_fields(0.51)
    assert s["missed"] == 1 and s["gripping"] == 0 and not json.loads(s["state"])["sucking"]
    # Release without a grasp does not blow.
    g.handle(cmd(g, "release", seq=2), 0.6)
    assert suction_tick(g, 0.61, 0) == SuctionRequest(on=False, blow=False)


def test_suction_repeats_do_not_extend_the_attempt() -> None:
    g = SuctionGripperProtocol()
    c = cmd(g, "go", {"grip_attempt_seconds": 0.3})
    t = 0.0
    while t < 0.6:
        g.handle(c, t)
        suction_tick(g, t, 0)
        t += DT
    assert g.missed == 1 and not g.sucking


def test_custom_gripper_acknowledges_and_accepts_overrides() -> None:
    g = NoGripperProtocol()
    g.handle(cmd(g, "configure", {}), 0.0)
    assert g.state_fields(0.0)["command"] == "configure" and g.update(0.0, None) is None
    g.apply_custom_properties({"product": "My Tool", "ui_type": 1})
    assert g.properties_fields()["product"] == "My Tool" and g.properties_fields()["ui_type"] == 3
    assert NoGripperProtocol().properties_fields()["product"] == "SDK End Effector"
    g.apply_custom_state({"gripping": 1, "state": '{"a": 1}'})
    assert g.state_fields(0.0)["gripping"] == 1 and g.state_fields(0.0)["state"] == '{"a": 1}'


def test_feedback_is_duck_typed_like_the_physics_dataclasses() -> None:
    """The physics (baxter_sim.grasp) defines its own feedback classes with the same fields."""
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class OtherFinger:
        position_pct: float
        moving: bool
        contact_object: str | None
        gripping: bool
        force_pct: float

    @dataclass(frozen=True)
    class OtherSuction:
        vacuum_sensor: int
        attached_object: str | None

    g = ElectricGripperProtocol()
    g.handle(cmd(g, "go", {"position": 0.0}), 0.0)
    g.update(0.01, OtherFinger(55.0, True, None, False, 10.0))
    assert g.state_fields(0.01)["position"] == 55.0 and g.state_fields(0.01)["moving"] == 1
    g.update(0.02, OtherFinger(50.0, False, "cube", True, 60.0))
    assert g.state_fields(0.02)["gripping"] == 1 and g.state_fields(0.02)["force"] == 60.0
    s = SuctionGripperProtocol()
    s.handle(cmd(s, "go", {"grip_attempt_seconds": 1.0}), 0.0)
    s.update(0.01, OtherSuction(230, "cube"))
    assert s.gripping == 1 and json.loads(s.state_fields(0.01)["state"])["vacuum"] is True
