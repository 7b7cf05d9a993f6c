"""Bad-input catalogue, GUI controller and Teacher API rows (headless, kinematic fake robot).

GUI rows drive the controller the way panels do (one call per click); a refused input must
return False, put a message naming the field and the fix in the area where the user acted, and
leave the library as it was. Teacher rows call :class:`iropro_baxter.api.Teacher` directly.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any, Callable, Iterator

import badkit as K
import pytest

sys.path.insert(0, str(Path(__file__).parent.parent / "actions"))

from teachkit_fakes import FakeRobotWorld  # noqa: E402

from iropro_baxter.api import ExecutionError, Teacher, TeachingError  # noqa: E402
from iropro_baxter.core.geometry import top_down  # noqa: E402
from iropro_baxter.core.library import Library, LibraryError  # noqa: E402
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS  # noqa: E402

Q = top_down()


@pytest.fixture
def world() -> FakeRobotWorld:
    return FakeRobotWorld({"base1": ("base", DEFAULT_POSITIONS["posA"]), "cube1": ("cube", DEFAULT_POSITIONS["posC"])})


@pytest.fixture
def ctl(tmp_path: Path, world: FakeRobotWorld) -> Iterator[Any]:
    """A controller on a library holding the taught move-base, the house user selected."""
    from iropro_gui.controller import Controller
    from iropro_gui.library_proxy import ThreadLocalLibrary

    lib = ThreadLocalLibrary(tmp_path / "library.db")
    K.fill(lib)
    c = Controller(lib, Teacher(lib, world, world), planner=None)  # no row here reaches the planner
    yield c
    lib.close()


def opened(c: Any) -> None:
    assert c.actions_ed.open("move-base")


def opened_two(c: Any) -> None:
    assert c.copy_action("move-base")
    opened(c)


def demo(c: Any) -> None:
    assert c.actions_ed.start_demo("pick", "right"), c.message("demo")


def problem(c: Any) -> None:
    pe = c.problems_ed
    pe.new()
    assert pe.detect() and pe.add_goal("base1", False, "on", "posB"), c.message("goals")


def nothing(c: Any) -> None:
    pass


A, P = (lambda c: c.actions_ed), (lambda c: c.problems_ed)
GUI_ROWS = [
    pytest.param(
        nothing,
        lambda c: c.create_domain("alice/bob"),
        "domains",
        ["domain name", "'/'", "use only"],
        id="gui-user-name-path-separator",
    ),
    pytest.param(
        nothing,
        lambda c: c.create_domain("not"),
        "domains",
        ["reserved pddl word", "choose another"],
        id="gui-user-name-reserved",
    ),
    pytest.param(
        nothing,
        lambda c: c.create_domain("House"),
        "domains",
        ["already exists", "different name"],
        id="gui-user-name-duplicate",
    ),
    pytest.param(
        nothing,
        lambda c: c.select_domain("nobody"),
        "domains",
        ["no user named 'nobody'", "pick one of"],
        id="gui-select-unknown-user",
    ),
    pytest.param(
        nothing,
        lambda c: A(c).start_demo("pick (up)", "right"),
        "demo",
        ["action name", "' '", "use only"],
        id="gui-demo-name-pddl-syntax",
    ),
    pytest.param(
        nothing,
        lambda c: A(c).start_demo("pick", "middle"),
        "demo",
        ["arm", "'middle'", "'left' or 'right'"],
        id="gui-demo-unknown-arm",
    ),
    pytest.param(
        nothing,
        lambda c: A(c).start_demo("MOVE-BASE", "right"),
        "demo",
        ["already exists", "different name"],
        id="gui-demo-duplicate-name",
    ),
    pytest.param(
        nothing,
        lambda c: A(c).save_pose(),
        "demo",
        ["no demonstration in progress", "begin_demonstration"],
        id="gui-save-pose-no-demo",
    ),
    pytest.param(
        demo,
        lambda c: A(c).save_pose("shelf"),
        "demo",
        ["reference 'shelf'", "choose 'base' or one of"],
        id="gui-save-pose-unknown-landmark",
    ),
    pytest.param(
        demo,
        lambda c: A(c).teleop((3.0, 0.0, 0.0), Q),
        "demo",
        ["no ik solution", "out of reach", "closer to the robot"],
        id="gui-teleop-unreachable-pose",
    ),
    pytest.param(
        demo,
        lambda c: A(c).teleop((math.nan, 0.0, 0.0), Q),
        "demo",
        ["finite numbers", "gizmo"],
        id="gui-teleop-nan-pose",
    ),
    pytest.param(
        demo,
        lambda c: A(c).teleop((0.6, math.inf, 0.0), Q),
        "demo",
        ["finite numbers", "gizmo"],
        id="gui-teleop-inf-pose",
    ),
    pytest.param(
        demo, lambda c: A(c).finish_demo(), "demo", ["no saved pose", "save pose"], id="gui-finish-demo-without-pose"
    ),
    pytest.param(
        nothing,
        lambda c: A(c).add_condition("precondition", "obj", False, "clear"),
        "conditions",
        ["open an action first"],
        id="gui-edit-without-open-action",
    ),
    pytest.param(
        opened,
        lambda c: A(c).add_condition("precondition", "obj", False, "above", "to"),
        "conditions",
        ["'above' is not a predicate", "choose one of"],
        id="gui-condition-unknown-predicate",
    ),
    pytest.param(
        opened,
        lambda c: A(c).add_condition("precondition", "ghost", False, "clear"),
        "conditions",
        ["'ghost' is not a parameter", "use one of"],
        id="gui-condition-unknown-element",
    ),
    pytest.param(
        opened,
        lambda c: A(c).add_condition("precondition", "obj", True, "clear"),
        "conditions",
        ["contradict", "remove one of them"],
        id="gui-condition-contradiction",
    ),
    pytest.param(
        opened,
        lambda c: A(c).add_condition("effect", "obj", False, "on", "from"),
        "conditions",
        ["already says the opposite", "remove it"],
        id="gui-effect-contradiction",
    ),
    pytest.param(
        opened,
        lambda c: A(c).remove_condition("precondition", 7),
        "conditions",
        ["there is no precondition 8"],
        id="gui-remove-condition-out-of-range",
    ),
    pytest.param(
        opened_two,
        lambda c: A(c).rename("MOVE-BASE-COPY"),
        "editor",
        ["already exists", "different name"],
        id="gui-rename-action-duplicate",
    ),
    pytest.param(
        opened,
        lambda c: A(c).rename("move;base"),
        "editor",
        ["action name", "';'", "use only"],
        id="gui-rename-action-bad-character",
    ),
    pytest.param(
        opened,
        lambda c: A(c).rename_parameter("obj", "from"),
        "editor",
        ["already exists", "different name"],
        id="gui-rename-parameter-duplicate",
    ),
    pytest.param(
        opened,
        lambda c: A(c).change_type("obj", "cylinder"),
        "editor",
        ["'cylinder' is not a type", "choose one of"],
        id="gui-change-type-unknown-type",
    ),
    pytest.param(opened, lambda c: A(c).undo(), "editor", ["nothing to undo"], id="gui-undo-nothing"),
    pytest.param(
        opened,
        lambda c: A(c).replay({"obj": "ghost", "from": "posA", "to": "posB"}),
        "demo",
        ["landmark missing", "'ghost'", "detect again"],
        id="gui-replay-missing-landmark",
    ),
    pytest.param(
        opened,
        lambda c: A(c).replay({"obj": "base1", "from": "posA"}),
        "demo",
        ["no object given for parameter", "'to'"],
        id="gui-replay-unbound-parameter",
    ),
    pytest.param(
        nothing, lambda c: P(c).solve(), "plan", ["create or open a problem first"], id="gui-solve-without-problem"
    ),
    pytest.param(
        problem,
        lambda c: P(c).add_goal("ghost", False, "on", "posM"),
        "goals",
        ["goal", "'ghost' is not a known object", "known:"],
        id="gui-goal-unknown-object",
    ),
    pytest.param(
        problem,
        lambda c: P(c).add_goal("base1", True, "on", "posB"),
        "goals",
        ["contradict", "remove one of them"],
        id="gui-goal-contradiction",
    ),
    pytest.param(
        problem,
        lambda c: P(c).add_goal("base1", False, "on", ""),
        "goals",
        ["complete your new predicate"],
        id="gui-goal-incomplete",
    ),
    pytest.param(
        problem,
        lambda c: P(c).remove_goal(0),
        "goals",
        ["needs at least one goal", "add another goal"],
        id="gui-remove-last-goal",
    ),
    pytest.param(
        problem,
        lambda c: P(c).add_fact("cube1", True, "thin"),
        "initial",
        ["initial state", "untick 'not'"],
        id="gui-negated-initial-fact",
    ),
    pytest.param(
        problem,
        lambda c: P(c).set_object_type("base1", "cylinder"),
        "problem",
        ["type of base1", "'cylinder' is not a type", "use one of"],
        id="gui-object-unknown-type",
    ),
    pytest.param(
        problem,
        lambda c: P(c).apply_fix(0, 0),
        "debug",
        ["no diagnosis", "press solve problem", "first"],
        id="gui-apply-fix-without-diagnosis",
    ),
]


@pytest.mark.parametrize("setup,op,area,words", GUI_ROWS)
def test_bad_gui_input(
    ctl: Any, setup: Callable[[Any], None], op: Callable[[Any], bool], area: str, words: list[str]
) -> None:
    setup(ctl)
    before = K.snapshot(ctl.library)
    assert op(ctl) is False
    K.assert_says(ctl.message(area), *words)
    assert K.snapshot(ctl.library) == before


@pytest.fixture
def teacher(tmp_path: Path, world: FakeRobotWorld) -> Iterator[Teacher]:
    with Library(tmp_path / "lib.db") as lib:
        K.fill(lib)
        yield Teacher(lib, world, world)


def _vanish(t: Teacher) -> Any:
    t.world.objects.pop("base1")  # type: ignore[attr-defined]
    return t.execute_action("house", "move-base", {"obj": "base1", "from": "posA", "to": "posB"})


API_ROWS = [
    pytest.param(
        lambda t: t.begin_demonstration("garden", "pick", "right"),
        LibraryError,
        ["no domain 'garden'", "domains: ['house']"],
        id="api-demo-unknown-domain",
    ),
    pytest.param(
        lambda t: t.begin_demonstration("house", "", "right"),
        TeachingError,
        ["action name", "empty", "type a name"],
        id="api-demo-empty-name",
    ),
    pytest.param(
        lambda t: (t.world.objects.clear(), t.begin_demonstration("house", "pick", "right")),
        TeachingError,
        ["no objects detected", "put the objects on the table"],
        id="api-demo-empty-table",
    ),
    pytest.param(
        lambda t: t.finish(),
        TeachingError,
        ["no demonstration in progress", "begin_demonstration"],
        id="api-finish-without-demo",
    ),
    pytest.param(
        _vanish,
        ExecutionError,
        ["landmark missing", "'base1'", "put the object back"],
        id="api-execute-missing-landmark",
    ),
    pytest.param(
        lambda t: t.execute_action("house", "move-base", {"obj": "base1", "from": "posB", "to": "posM"}),
        ExecutionError,
        ["cannot run now", "base1 is on posB", "detect the scene again"],
        id="api-execute-preconditions-unmet",
    ),
    pytest.param(
        lambda t: t.execute_action("house", "fly", {}),
        ExecutionError,
        ["no action 'fly'", "actions: ['move-base']"],
        id="api-execute-unknown-action",
    ),
]


@pytest.mark.parametrize("call,exc,words", API_ROWS)
def test_bad_teacher_request(
    teacher: Teacher, world: FakeRobotWorld, call: Callable[[Teacher], Any], exc: type[BaseException], words: list[str]
) -> None:
    before, moves = K.snapshot(teacher.library), list(world.moves)
    K.raises_saying(exc, lambda: call(teacher), *words)
    assert K.snapshot(teacher.library) == before and world.moves == moves  # the robot did not move
    assert teacher.demo is None
