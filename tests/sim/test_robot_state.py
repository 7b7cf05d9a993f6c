"""RobotStateMachine: the /robot/state transitions baxter_interface.RobotEnable waits for."""

from __future__ import annotations

from baxter_sim.robot_state import (
    ESTOP_BUTTON_PRESSED,
    ESTOP_BUTTON_RELEASED,
    ESTOP_SOURCE_UNKNOWN,
    ESTOP_SOURCE_USER,
    RobotStateMachine,
)

RESET_STATE = {"ready": False, "enabled": False, "stopped": False, "error": False, "estop_button": 0, "estop_source": 0}


def test_boots_disabled_and_reset_shaped() -> None:
    assert RobotStateMachine().fields() == RESET_STATE


def test_enable_disable_and_ready_mirrors_enabled() -> None:
    sm = RobotStateMachine()
    assert sm.enable(True)
    f = sm.fields()
    assert f["enabled"] and f["ready"] and not f["stopped"]
    assert sm.enable(False)
    f = sm.fields()
    assert not f["enabled"] and not f["ready"]


def test_stop_then_enable_is_ignored_until_reset() -> None:
    sm = RobotStateMachine()
    sm.enable(True)
    sm.stop()
    f = sm.fields()
    assert (f["enabled"], f["stopped"], f["estop_source"], f["estop_button"]) == (False, True, ESTOP_SOURCE_UNKNOWN, 0)
    for _ in range(100):  # the SDK re-publishes at 100 Hz; every copy is refused
        assert not sm.enable(True)
    assert not sm.fields()["enabled"] and sm.stopped
    assert sm.reset()
    assert sm.fields() == RESET_STATE  # reset leaves the robot disabled
    assert sm.enable(True) and sm.enabled


def test_disable_while_stopped_keeps_stop() -> None:
    sm = RobotStateMachine()
    sm.stop()
    sm.enable(False)
    assert sm.stopped and not sm.enabled


def test_estop_button_blocks_reset_until_released() -> None:
    sm = RobotStateMachine()
    sm.enable(True)
    sm.press_estop()
    f = sm.fields()
    assert (f["enabled"], f["stopped"], f["estop_button"], f["estop_source"]) == (
        False,
        True,
        ESTOP_BUTTON_PRESSED,
        ESTOP_SOURCE_USER,
    )
    assert not sm.reset() and sm.stopped
    sm.stop()  # a software stop keeps the pressed button visible
    assert sm.fields()["estop_button"] == ESTOP_BUTTON_PRESSED
    sm.release_estop()
    assert sm.stopped and sm.fields()["estop_button"] == ESTOP_BUTTON_RELEASED
    assert not sm.enable(True)
    assert sm.reset() and sm.fields() == RESET_STATE


def test_error_disables_and_reset_clears_it() -> None:
    sm = RobotStateMachine()
    sm.enable(True)
    sm.set_error()
    assert sm.fields()["error"] and not sm.enabled
    assert not sm.enable(True)
    sm.reset()
    assert sm.fields() == RESET_STATE


def test_on_change_fires_only_on_real_changes() -> None:
    seen: list[dict[str, bool | int]] = []
    sm = RobotStateMachine(on_change=seen.append)
    sm.enable(True)
    sm.enable(True)
    sm.enable(True)
    assert len(seen) == 1 and seen[0]["enabled"]
    sm.stop()
    assert len(seen) == 2 and seen[1]["stopped"]
