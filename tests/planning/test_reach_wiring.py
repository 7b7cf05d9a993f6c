"""Reach-aware planning where plans are made for execution: the composition root's stack (the
GUI's solve, the test bed's solve and the plan executor's replan all use its planner), and the
GUI's Debug view showing an out-of-reach position. The fake robot's IK fails beyond x = 0.7 m, so
posB (x = 0.76) is out of reach of both arms."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent.parent / "actions"))

from teachkit_fakes import FakeRobotWorld  # noqa: E402

from iropro_baxter import compose  # noqa: E402
from iropro_baxter.core.domain import Problem  # noqa: E402
from iropro_baxter.core.geometry import top_down  # noqa: E402
from iropro_baxter.core.planning import FindingCode, Outcome  # noqa: E402
from iropro_baxter.core.planning.reach_task import ReachAwarePlanner, RememberingWorld  # noqa: E402
from iropro_baxter.core.world import parse_literal  # noqa: E402
from iropro_gui.controller import Controller  # noqa: E402
from iropro_gui.library_proxy import ThreadLocalLibrary  # noqa: E402
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS  # noqa: E402

POS_B = "posB is out of reach of the right arm: action1 cannot put anything there"
Q = top_down()


def _teach(ctl: Controller, src: str = "posA", dst: str = "posM") -> None:
    """A right-arm demonstration through the GUI's editor: base1 from ``src`` to ``dst``."""
    ed = ctl.actions_ed
    assert ed.start_demo(ed.new_name(), "right"), ctl.message("demo")
    assert ed.gripper(False)
    x, y = DEFAULT_POSITIONS[src]
    assert ed.teleop((x, y, -0.10), Q) and ed.teleop((x, y, -0.18), Q) and ed.save_pose()
    assert ed.gripper(True), ctl.message("demo")
    ed.teleop((x, y, -0.05), Q)
    x, y = DEFAULT_POSITIONS[dst]
    ed.teleop((x, y, -0.175), Q)
    assert ed.save_pose("nearest landmark")
    ed.gripper(False)
    ed.teleop((x, y, 0.0), Q)
    assert ed.finish_demo(), ctl.message("demo")


def _stack(tmp_path: Path, planner: object, reach: bool = True):  # type: ignore[no-untyped-def]
    world = FakeRobotWorld({"base1": ("base", DEFAULT_POSITIONS["posA"])}, reach=0.7)
    tmp_path.mkdir(parents=True, exist_ok=True)
    lib = ThreadLocalLibrary(tmp_path / "library.db")
    return world, lib, compose.build_stack(lib, world, world, planner, reach=reach)  # type: ignore[arg-type]


def test_the_stack_plans_reach_aware_for_solve_and_replan_and_can_plan_without(tmp_path: Path, planner) -> None:  # type: ignore[no-untyped-def]
    world, lib, stack = _stack(tmp_path, planner)
    assert isinstance(stack.planner, ReachAwarePlanner) and isinstance(stack.world, RememberingWorld)
    assert stack.teacher.world is stack.world
    ctl = Controller(lib, stack.teacher, stack.planner)
    ctl.create_domain("house")
    _teach(ctl)  # base1 now on posM
    domain = lib.domain("house")
    now = stack.detect()
    to_b = Problem("p", now.state, frozenset({parse_literal("on base1 posB")}))
    res = stack.planner.plan(domain, to_b, "ff", 20.0)  # the GUI's and the test bed's solve
    assert res.outcome is Outcome.UNSOLVABLE and POS_B in [f.text for f in res.diagnosis.findings]
    ex = stack.plan_executor(domain, lib.actions("house"), mode="ff", timeout=20.0)
    assert ex.plan(domain, to_b).outcome is Outcome.UNSOLVABLE  # the executor's replan: the same planner
    to_a = Problem("p", now.state, frozenset({parse_literal("on base1 posA")}))
    assert [s.args for s in stack.planner.plan(domain, to_a, "ff", 20.0).steps] == [("base1", "posM", "posA")]
    lib.close()
    _, lib2, plain = _stack(tmp_path / "plain", planner, reach=False)  # the planner node's way: no robot
    assert plain.planner is planner
    assert planner.plan(domain, to_b, "ff", 20.0).outcome is Outcome.PLAN  # what was planned before
    lib2.close()


def test_the_debug_view_says_which_position_is_out_of_reach(tmp_path: Path, planner) -> None:  # type: ignore[no-untyped-def]
    from iropro_gui.app import GuiApp, GuiConfig, attach_panels

    _, lib, stack = _stack(tmp_path, planner)
    ctl = Controller(lib, stack.teacher, stack.planner)
    ctl.create_domain("house")
    _teach(ctl)
    pe = ctl.problems_ed
    pe.new()
    assert pe.detect() and pe.add_goal("base1", False, "on", "posB")
    assert not pe.solve("ff") and "See the Debug tab" in ctl.message("plan")
    found = [f for f in pe.diagnosis().findings if f.code is FindingCode.OUT_OF_REACH]
    assert [f.text for f in found] == [POS_B] and "left arm" in found[0].fixes[0].text
    app = GuiApp(GuiConfig(port=0), with_robot_model=False)
    try:
        debug = attach_panels(app, ctl)["debug"]
        shown: list[str] = []
        add = debug.gui.add_markdown  # type: ignore[attr-defined]
        debug.gui.add_markdown = lambda text, *a, **k: (shown.append(text), add(text, *a, **k))[1]  # type: ignore[attr-defined]
        debug.diag.refresh()  # type: ignore[attr-defined]
        lines = [line for text in shown for line in text.splitlines()]  # the reasons come as one list
        assert f"- {POS_B}" in lines and not any("reachable" in t for t in shown)
    finally:
        app.close()
    lib.close()
