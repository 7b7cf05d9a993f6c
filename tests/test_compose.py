"""The composition root (iropro_baxter/compose.py): how the parts are wired, and that it is the only
place in the product that builds a planner or a plan executor."""

from __future__ import annotations

import ast
import sys
from pathlib import Path
from typing import Any

import pytest

sys.path[:0] = [str(Path(__file__).parent / "actions"), str(Path(__file__).parent / "execution")]

from exec_fakes import DOMAIN, PROGRAM, FakeWorld  # noqa: E402
from teachkit_fakes import FakeRobotWorld  # noqa: E402

from iropro_baxter import compose  # noqa: E402
from iropro_baxter.core.actions.program import TaughtAction  # noqa: E402
from iropro_baxter.core.domain import Problem  # noqa: E402
from iropro_baxter.core.library import Library  # noqa: E402
from iropro_baxter.core.pddl.plans import PlanStep  # noqa: E402
from iropro_baxter.core.planning.planner import Outcome, PlanResult  # noqa: E402
from iropro_baxter.core.world import Atom, Literal  # noqa: E402
from iropro_baxter.execution.plan_executor import Decision  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


class RecordingPlanner:
    """A TaskPlanner that answers a fixed one-step plan and records every call."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, float]] = []
        self.cancelled = self.closed = 0

    def plan(self, domain: Any, problem: Any, mode: str = "auto", timeout: float = 10.0) -> PlanResult:
        self.calls.append((mode, timeout))
        return PlanResult(Outcome.PLAN, [PlanStep("move", ("a", "posA", "posB"))])

    def cancel(self) -> None:
        self.cancelled += 1

    def close(self) -> None:
        self.closed += 1


@pytest.fixture
def stack(tmp_path: Path):  # type: ignore[no-untyped-def]
    world = FakeRobotWorld({})
    lib = compose.open_library(tmp_path / "sub" / "library.db")  # the folder is created
    s = compose.build_stack(lib, world, world, RecordingPlanner())
    yield s
    lib.close()


def test_one_program_executor_serves_the_teacher_and_plan_execution(stack) -> None:  # type: ignore[no-untyped-def]
    assert stack.teacher.executor is stack.programs and stack.teacher.io is stack.io
    assert stack.teacher.world is stack.world and isinstance(stack.library, Library)
    ex = stack.plan_executor(DOMAIN, {"move": PROGRAM}, mode="ff", timeout=3.0)
    assert ex.run_program == stack.programs.run and ex.stop_robot == stack.programs.stop
    assert ex.detect == stack.world.detect
    ex.plan(DOMAIN, None)  # type: ignore[arg-type]
    assert stack.planner.calls == [("ff", 3.0)]  # replans use the stack's planner with the caller's mode
    stack.stop()
    stack.close()
    assert stack.planner.cancelled == 1 and stack.planner.closed == 1
    assert stack.programs._stop.is_set()


def test_a_plan_executor_runs_taught_actions_closed_loop_with_the_callbacks_given() -> None:
    world = FakeWorld({"a": "posA"})
    world.no_effect = 1  # the first run does nothing: the executor pauses on decide
    decided: list[str] = []

    class Runner:
        run = staticmethod(world.run)

        def stop(self) -> None:
            pass

    def decide(f: Any) -> Decision:
        decided.append(f.kind)
        return Decision.RETRY

    ex = compose.plan_executor(
        DOMAIN,
        [TaughtAction(DOMAIN.actions[0], PROGRAM)],
        detect=world.detect,
        runner=Runner(),
        planner=None,
        decide=decide,
    )  # type: ignore[arg-type]
    assert ex.plan is None  # no planner: no replanning
    goal = frozenset({Literal(Atom("on", ("a", "posB")))})
    report = ex.execute(Problem("p", world.detect().state, goal), [PlanStep("move", ("a", "posA", "posB"))])
    assert report.success and decided == ["effects"] and len(world.runs) == 2


def _constructions(path: Path, names: tuple[str, ...]) -> list[str]:
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else ""
            if name in names:
                out.append(f"{path.relative_to(ROOT)}:{node.lineno} calls {name}(...)")
    return out


def test_only_the_composition_root_builds_planners_and_plan_executors() -> None:
    """One Fast Downward worker per stack and one wiring of execution: a new ``Planner()`` or
    ``PlanExecutor(...)`` elsewhere in the product would bring back a second of either."""
    bad: list[str] = []
    for where in ("iropro_baxter", "gui/iropro_gui", "iropro_testbed"):
        for f in sorted((ROOT / where).rglob("*.py")):
            if f.name != "compose.py":
                bad += _constructions(f, ("Planner", "PlanExecutor"))
    assert not bad, "build these through iropro_baxter/compose.py:\n" + "\n".join(bad)
    assert _constructions(ROOT / "iropro_baxter" / "compose.py", ("Planner", "PlanExecutor"))  # the check sees calls


def test_the_motion_port_serves_the_executor_and_sees_the_stack_worlds_latest_detection(tmp_path: Path) -> None:
    from iropro_baxter.core.moves import UncheckedMotion
    from iropro_baxter.core.planning.reach_task import RememberingWorld

    class Port(UncheckedMotion):
        latest = None

        def collides(self, arm: str, joints: Any) -> None:
            return None

    world, port = FakeRobotWorld({"c1": ("cube", (0.6, 0.0))}), Port()
    lib = compose.open_library(tmp_path / "library.db")
    s = compose.build_stack(lib, world, world, RecordingPlanner(), motion=port)
    try:
        assert s.motion is port and s.programs.motion is port and isinstance(s.world, RememberingWorld)
        assert port.latest() is None  # nothing detected yet
        seen = s.detect()
        assert port.latest() is seen  # the scene is planned at the stack world's latest detection
        assert s.planner.checker.collides == port.collides  # reach checks use the motion checker
    finally:
        lib.close()


@pytest.mark.parametrize("env, keeps", [(None, True), ("1", True), ("0", False)])
def test_the_world_source_keeps_the_arms_by_default(
    env: str | None, keeps: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Arms stay where they are unless in the way (the shipped scenarios' 10-seed table passed
    with it); IROPRO_KEEP_ARMS=0 parks every arm over the table before every detection."""
    if env is None:
        monkeypatch.delenv(compose.KEEP_ARMS_ENV, raising=False)
    else:
        monkeypatch.setenv(compose.KEEP_ARMS_ENV, env)
    world = compose.perception_world(FakeRobotWorld({}), detect=lambda: None)  # type: ignore[arg-type,return-value]
    assert (world._view_of is not None) is keeps  # type: ignore[attr-defined]
    assert compose.perception_world(FakeRobotWorld({}), detect=lambda: None, keep_arms=False)._view_of is None  # type: ignore[arg-type,return-value,attr-defined]


def test_the_arm_about_to_move_reaches_the_world_source_from_teacher_and_executor(tmp_path: Path) -> None:
    """The clear-view world must hear which arm a demonstration or a plan step will use (h9):
    through the stack's remembering wrapper, from the Teacher and from the plan executor."""
    world = FakeRobotWorld({"cube1": ("cube", (0.6, 0.0))})
    told: list[str] = []
    world.will_move = lambda arm: told.append(arm) or False  # type: ignore[attr-defined]
    lib = compose.open_library(tmp_path / "library.db")
    try:
        s = compose.build_stack(lib, world, world, RecordingPlanner())
        lib.create_domain("blocks")
        s.teacher.begin_demonstration("blocks", "move", "right")
        s.teacher.cancel()
        ex = s.plan_executor(DOMAIN, {"move": PROGRAM})
        assert ex.will_move is not None and ex.will_move("left") is False
        assert told == ["right", "left"]
    finally:
        lib.close()


def test_the_program_executor_asks_the_clear_view_worlds_rule_where_a_program_ends(tmp_path: Path) -> None:
    """The world's ``hides`` (ClearViewWorld's occlusion rule) reaches the program executor, so
    programs end out of the camera's way; a world without one leaves it unset."""
    io = FakeRobotWorld({})
    world = compose.perception_world(io, detect=lambda: None, keep_arms=False)  # type: ignore[arg-type,return-value]
    lib = compose.open_library(tmp_path / "library.db")
    try:
        s = compose.build_stack(lib, io, world, RecordingPlanner(), reach=False)
        assert s.programs.hides == world.hides  # type: ignore[attr-defined]
        assert not s.programs.hides("left", io.joint_angles("left"), [])  # no view of the arms: never
        plain = compose.build_stack(lib, io, io, RecordingPlanner(), reach=False)
        assert plain.programs.hides is None
    finally:
        lib.close()
