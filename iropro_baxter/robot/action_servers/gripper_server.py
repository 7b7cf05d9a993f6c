"""``/robot/end_effector/<side>_gripper/gripper_action`` (control_msgs/GripperCommand), in Python 3.

Why: iRoPro / Rapid PbD and MoveIt open and close Baxter's grippers through this action; Rethink's
server is Python 2. Behaviour and parameters are upstream's (``GripperActionServer.cfg``, read
from the node's private parameters at every goal):

* ``command.position`` is a percentage: 0 closed, 100 open (Baxter's scale, not metres);
* electric claw: the fingers go to ``position``; done when within ``~<side>_gripper_goal`` %
  (the dead zone, 5) of it or when the claw grips (stalls on an object). ``max_effort`` sets
  the moving force (% ; 0: ``~<side>_gripper_moving_force``, 40; -1: 100); also
  ``_velocity`` (50), ``_holding_force`` (30);
* suction: ``position`` >= 100 releases (done when neither sucking nor blowing), anything lower
  sucks (done on vacuum, i.e. the gripper reports gripping). ``max_effort`` is the vacuum
  threshold (0: ``~<side>_gripper_vacuum_threshold``, 18); ``_blow_off`` (0 s) after a release;
* ``~<side>_gripper_timeout`` (5 s; negative: no limit): abort when not done by then;
* feedback at 20 Hz: ``position`` (%), ``effort`` (force % or vacuum sensor), ``stalled``,
  ``reached_goal``; a cancel stops the gripper and preempts.

A gripper of type 'custom' (nothing mounted) gets no server, as upstream. Before serving, an
electric gripper in error is reset and an uncalibrated one calibrated.
"""

from __future__ import annotations

import json
from typing import Any

import actionlib
import rospy
from baxter_core_msgs.msg import EndEffectorCommand
from control_msgs.msg import GripperCommandAction, GripperCommandFeedback, GripperCommandResult

from ..gripper import Gripper

#: upstream defaults of GripperActionServer.cfg (suffix -> value)
DEFAULTS = {
    "timeout": 5.0,
    "goal": 5.0,
    "velocity": 50.0,
    "moving_force": 40.0,
    "holding_force": 30.0,
    "vacuum_threshold": 18.0,
    "blow_off": 0.0,
}
FEEDBACK_RATE = 20.0  # Hz, the gripper state rate upstream assumes


class GripperActionServer:
    """One gripper's GripperCommand server; :attr:`server` is None when the gripper cannot serve."""

    def __init__(self, side: str) -> None:
        self.side = side
        self.name = f"{side}_gripper"
        self.gripper = Gripper(side)
        self.kind = self.gripper.type()
        self.server: actionlib.SimpleActionServer | None = None
        if self.kind == "custom":
            rospy.logerr(f"{rospy.get_name()}: no {self.name} action server: a custom gripper cannot open or close")
            return
        if self.kind == "electric":
            if self.gripper.state().error == 1:
                self.gripper.command(EndEffectorCommand.CMD_RESET, block=True, timeout=2.0)
            if not self.gripper.calibrated() and not self.gripper.calibrate():
                rospy.logerr(f"{rospy.get_name()}: no {self.name} action server: it did not calibrate")
                return
        self.server = actionlib.SimpleActionServer(
            f"/robot/end_effector/{self.name}/gripper_action",
            GripperCommandAction,
            execute_cb=self._execute,
            auto_start=False,
        )
        self.server.start()

    def _params(self) -> dict[str, float]:
        mine = rospy.get_param("~", {})
        out = {}
        for key, default in DEFAULTS.items():
            value = mine.get(f"{self.name}_{key}", default)
            try:
                out[key] = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"parameter ~{self.name}_{key} must be a number, got {value!r}") from None
        return out

    def _vacuum_sensor(self) -> float:
        try:
            return float(json.loads(self.gripper.state().state or "{}").get("vacuum sensor", 0.0))
        except (ValueError, AttributeError):
            return 0.0

    def _status(self, position: float, prm: dict[str, float]) -> GripperCommandFeedback:
        s = self.gripper.state()
        fb = GripperCommandFeedback(position=float(s.position))
        if self.kind == "electric":
            fb.effort = float(s.force)
            fb.stalled = s.gripping == 1 or s.force > prm["moving_force"]
            fb.reached_goal = abs(s.position - position) < prm["goal"]
        else:
            fb.effort = self._vacuum_sensor()
            fb.stalled = s.gripping == 1
            if position >= 100.0:
                fb.reached_goal = not self.gripper.sucking() and not self.gripper.blowing()
            else:
                fb.reached_goal = s.gripping == 1
        return fb

    def _execute(self, goal: Any) -> None:
        assert self.server is not None
        position, effort = float(goal.command.position), float(goal.command.max_effort)
        try:
            prm = self._params()
        except ValueError as e:
            self.server.set_aborted(GripperCommandResult(), str(e))
            return
        if not 0.0 <= position <= 100.0:
            why = f"command.position is a percentage (0 closed, 100 open), got {position}"
            self.server.set_aborted(GripperCommandResult(), why)
            return
        if effort == -1.0:
            effort = 100.0
        timeout = prm["timeout"]
        if self.kind == "electric":
            prm["moving_force"] = effort if abs(effort) > 1e-4 else prm["moving_force"]
            self.gripper.configure(
                velocity=prm["velocity"],
                moving_force=prm["moving_force"],
                holding_force=prm["holding_force"],
                dead_zone=prm["goal"],
            )
            self.gripper.command_position(position)
        else:
            threshold = effort if abs(effort) > 1e-4 else prm["vacuum_threshold"]
            self.gripper.configure(vacuum_sensor_threshold=threshold, blow_off_seconds=prm["blow_off"])
            if position >= 100.0:
                self.gripper.open()
            else:
                self.gripper.close(timeout=timeout if timeout >= 0 else 3600.0)
        start, rate = rospy.get_time(), rospy.Rate(FEEDBACK_RATE)
        while not rospy.is_shutdown() and (timeout < 0 or rospy.get_time() - start < timeout):
            fb = self._status(position, prm)
            if self.server.is_preempt_requested():
                self.gripper.command(EndEffectorCommand.CMD_STOP)
                self.server.set_preempted(_result(fb), "preempted")
                return
            self.server.publish_feedback(fb)
            if fb.reached_goal or (fb.stalled and position < 100.0):
                self.server.set_succeeded(_result(fb))
                return
            rate.sleep()
        self.gripper.command(EndEffectorCommand.CMD_STOP)
        why = f"the {self.name} did not reach {position:.0f} % within {timeout:.1f} s"
        rospy.logerr(f"{rospy.get_name()}: {why}")
        self.server.set_aborted(_result(self._status(position, prm)), why)


def _result(fb: GripperCommandFeedback) -> GripperCommandResult:
    return GripperCommandResult(
        position=fb.position, effort=fb.effort, stalled=fb.stalled, reached_goal=fb.reached_goal
    )


def serve(sides: list[str]) -> list[GripperActionServer]:
    """One server per side (after ``rospy.init_node``); sides whose gripper cannot serve are left out."""
    return [s for s in (GripperActionServer(side) for side in sides) if s.server is not None]
