"""One error family: every error class of the product, the GUI and the test bed is an IroproError.

Why read every module: the GUI shows an IroproError's message as it is and anything else as an
internal error, so an error class that forgets the root turns a message written for the user
into "internal error: ..." (and a bug class that claims the root would hide a bug).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import pytest

import iropro_baxter
import iropro_gui
import iropro_testbed
from iropro_baxter.core import errors
from iropro_baxter.core.errors import Cancelled, IroproError


def _error_classes() -> list[type[BaseException]]:
    out: list[type[BaseException]] = []
    for pkg in (iropro_baxter, iropro_gui, iropro_testbed):
        for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
            mod = importlib.import_module(info.name)
            out += [
                c
                for c in vars(mod).values()
                if inspect.isclass(c) and issubclass(c, BaseException) and c.__module__ == mod.__name__
            ]
    return out


def test_every_project_error_class_derives_from_iropro_error() -> None:
    classes = _error_classes()
    assert len(classes) >= 20, [c.__name__ for c in classes]  # the scan found the project's errors
    # a private class (``_Deadline``) is control flow inside one module: it never reaches a user
    outside = [
        f"{c.__module__}.{c.__qualname__}"
        for c in classes
        if not issubclass(c, IroproError) and not c.__name__.startswith("_")
    ]
    assert not outside, f"derive these from iropro_baxter.core.errors.IroproError (or a subclass): {outside}"


@pytest.mark.parametrize(
    "path,builtin,family",
    [
        ("iropro_baxter.core.world.WorldError", ValueError, errors.IroproInputError),
        ("iropro_baxter.core.actions.edits.EditError", ValueError, errors.IroproInputError),
        ("iropro_baxter.core.names.NameError_", ValueError, errors.IroproInputError),
        ("iropro_baxter.core.pddl.reader.PddlReadError", ValueError, errors.IroproInputError),
        ("iropro_baxter.core.library.store.LibraryError", RuntimeError, errors.IroproInputError),
        ("iropro_baxter.api.TeachingError", RuntimeError, errors.IroproInputError),
        ("iropro_baxter.core.planning.backends.PlannerUnavailable", RuntimeError, errors.IroproPlanningError),
        ("iropro_baxter.core.perception.cloud.PerceptionError", ValueError, errors.IroproPerceptionError),
        ("iropro_baxter.robot.perception.PerceptionFailed", RuntimeError, errors.IroproPerceptionError),
        ("iropro_baxter.robot.wait.RobotLost", TimeoutError, errors.IroproRobotError),
        ("iropro_baxter.robot.motion.NoIKSolution", RuntimeError, errors.IroproRobotError),
        ("iropro_baxter.execution.program_executor.ExecutionError", RuntimeError, errors.IroproExecutionError),
        ("iropro_testbed.scenario.format.ScenarioError", ValueError, errors.IroproInputError),
    ],
)
def test_errors_keep_their_builtin_base_and_say_their_family(path: str, builtin: type, family: type) -> None:
    """``except ValueError`` (etc.) sites that catch these on purpose keep working."""
    mod, name = path.rsplit(".", 1)
    cls = getattr(importlib.import_module(mod), name)
    assert issubclass(cls, builtin) and issubclass(cls, family)


def test_one_cancelled() -> None:
    """A user stop is core Cancelled everywhere: the GUI's job check raises it, and the program
    executor's stop (which also names the keyframe) is one, so a job runner catches both."""
    from iropro_baxter.execution import program_executor
    from iropro_gui import jobs

    assert jobs.Cancelled is Cancelled
    stop = program_executor.StepCancelled(3, "stopped by the user; the arm holds its position")
    assert isinstance(stop, Cancelled) and isinstance(stop, program_executor.ExecutionError)
    assert str(stop) == "keyframe 3: stopped by the user; the arm holds its position"


def test_user_message_tells_a_bug_from_a_user_error() -> None:
    assert errors.user_message(errors.IroproInputError("name: 'a b' contains ' '")) == "name: 'a b' contains ' '"
    assert errors.user_message(KeyError("obj")) == "internal error: KeyError: 'obj' (details in the log)"
    assert errors.user_message(ValueError("bad")) == "internal error: ValueError: bad (details in the log)"
