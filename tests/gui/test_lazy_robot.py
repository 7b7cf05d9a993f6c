"""The GUI's robot port before and after the robot is there (gui/iropro_gui/lazy_robot.py), headless.

A fake adapter class stands in for RosRobotIO: the point is what happens *before* the
connection (nothing waits, STOP has nothing to halt, a job's call connects or fails with the
adapter's own error) and that afterwards every attribute is the adapter's.
"""

from __future__ import annotations

import pytest

from iropro_gui.lazy_robot import RobotWhenUp


class FakeIO:
    made = 0

    def __init__(self, enable: bool = True, speed_ratio: float = 0.6) -> None:
        FakeIO.made += 1
        self.robot = "the robot"
        self._speed = speed_ratio
        self.calls: list[tuple[str, object]] = []

    @property
    def speed_ratio(self) -> float:
        return self._speed

    def joint_angles(self, arm: str) -> dict[str, float]:
        return {f"{arm}_s0": 0.1}

    def halt(self, arm: str) -> None:
        self.calls.append(("halt", arm))

    def hold(self, arm: str) -> None:
        self.calls.append(("hold", arm))


class NoRobot(Exception):
    pass


def test_nothing_connects_until_a_call_needs_the_robot() -> None:
    FakeIO.made = 0
    tries: list[int] = []

    def connect() -> FakeIO:
        tries.append(1)
        if len(tries) == 1:
            raise NoRobot("timed out after 2.0 s waiting for /robot/state (is the robot or baxter_sim running?)")
        return FakeIO(speed_ratio=0.5)

    io = RobotWhenUp(connect, FakeIO)
    assert not io.connected and tries == []
    assert io.speed_ratio == 0.6  # the adapter's default: what it will move at
    assert hasattr(io, "halt") and callable(io.joint_angles)  # the port's methods are offered
    assert io.halt("right") is None and io.hold("left") is None  # STOP without a robot: nothing to halt
    assert tries == []
    with pytest.raises(AttributeError, match="not connected"):
        _ = io.robot  # instance data exists only once connected
    assert getattr(io, "robot", "absent") == "absent"
    assert getattr(io, "no_such_method", None) is None
    with pytest.raises(NoRobot, match="/robot/state"):
        io.joint_angles("left")  # a job's call: the adapter's own message
    assert not io.connected
    assert io.joint_angles("left") == {"left_s0": 0.1}  # the robot is there now
    assert io.connected and FakeIO.made == 1 and len(tries) == 2
    assert io.speed_ratio == 0.5 and io.robot == "the robot"
    io.halt("right")
    assert io.connect().calls == [("halt", "right")]  # halts go to the robot once connected
    io.joint_angles("right")
    assert FakeIO.made == 1  # connected once


def test_default_class_is_the_ros_adapter() -> None:
    from iropro_baxter.robot.io import RosRobotIO

    io = RobotWhenUp(lambda: None)
    assert io._cls is RosRobotIO  # noqa: SLF001
    assert io.speed_ratio > 0
    assert callable(io.solve_ik) and callable(io.move_joints)
