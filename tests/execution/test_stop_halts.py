"""Stop during a long joint move halts the arm at once (not at the next motion boundary)."""

from __future__ import annotations

import threading
from typing import Mapping, Optional

from iropro_baxter.core.actions.program import JointKeyframe, Program
from iropro_baxter.execution.program_executor import ProgramExecutor, StepCancelled


class SlowArm:
    """A move lasts until it is halted (like a long move on the robot); halt raises in the mover."""

    def __init__(self) -> None:
        self.halted: list[str] = []
        self.resumed: list[str] = []
        self.moving = threading.Event()
        self._halt = threading.Event()
        self.block = True  # False: moves arrive at once

    def move_joints(self, arm: str, joints: Mapping[str, float], timeout: float, threshold: float) -> None:
        self.moving.set()
        if not self.block or not self._halt.wait(timeout=5.0):
            return
        raise TimeoutError("halted")  # Limb.move_to_joint_positions raises MotionHalted (a RobotTimeout)

    def follow_trajectory(self, arm: str, motion, timeout: float, threshold: float) -> None:  # type: ignore[no-untyped-def]
        """A streamed trajectory lasts until halted too (RosRobotIO checks the halt every tick)."""
        self.move_joints(arm, motion.final(), timeout, threshold)

    def halt(self, arm: str) -> None:
        self.halted.append(arm)
        self._halt.set()

    def resume(self, arm: str) -> None:
        self.resumed.append(arm)
        self._halt.clear()

    def hold(self, arm: str) -> None:
        pass

    def joint_angles(self, arm: str) -> dict[str, float]:
        return {}

    def solve_ik(self, arm: str, pose, seed) -> Optional[dict[str, float]]:  # type: ignore[no-untyped-def]
        return None


def test_stop_halts_a_move_in_progress_and_the_next_run_resumes() -> None:
    arm = SlowArm()
    ex = ProgramExecutor(arm)  # type: ignore[arg-type]
    prog = Program("right", (JointKeyframe({"right_s0": 0.5}),))
    errors: list[BaseException] = []

    def run() -> None:
        try:
            ex.run(prog, {})
        except BaseException as e:  # noqa: BLE001 - collected for the assert
            errors.append(e)

    t = threading.Thread(target=run)
    t.start()
    assert arm.moving.wait(5.0)
    ex.stop()
    t.join(5.0)
    assert not t.is_alive()
    assert arm.halted == ["right"]
    assert len(errors) == 1 and isinstance(errors[0], StepCancelled), errors
    assert "stopped by the user" in str(errors[0])
    arm.block = False
    ex.run(prog, {})  # the next run first lifts the halt, then moves normally
    assert arm.resumed == ["right", "right"]
