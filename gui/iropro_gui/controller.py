"""The GUI's state and every user action, with no viser import (unit-testable headless).

Why a controller: viser callbacks run on a thread pool and are hard to drive from tests. Panels
only translate clicks into one call here (or a job that calls here) and redraw from this state
when told a *topic* changed. The controller adds no domain logic: it calls the library, the
Teacher, the edits module, the planner and the simulation, and turns their errors into the
message of the area where the user acted (shown in place by the panel): an
:class:`~iropro_baxter.core.errors.IroproError` with its own message, anything else (a bug) as
"internal error: ..." with the traceback in the ``iropro_gui`` log.

Topics (what changed, for the panels to redraw): :class:`Topic`.
"""

from __future__ import annotations

import logging
import threading
from contextlib import contextmanager
from enum import StrEnum
from typing import Callable, Iterator, Optional

from iropro_baxter.api import Teacher, TeachingError
from iropro_baxter.core.actions.program import TaughtAction
from iropro_baxter.core.errors import IroproError, internal_error_text
from iropro_baxter.core.library.store import Library, LibraryError
from iropro_baxter.core.world import Perceived

from .jobs import note_refusal

log = logging.getLogger("iropro_gui")


class Topic(StrEnum):
    """What changed, as :meth:`Controller.emit` tells the panels (compares equal to its word)."""

    DOMAINS = "domains"  # the list of users or the selected one
    ACTIONS = "actions"  # the action list
    EDITOR = "editor"  # the open action
    DEMO = "demo"  # the demonstration in progress
    DETECTED = "detected"  # a new detection of the scene
    PROBLEMS = "problems"  # the problem list
    PROBLEM = "problem"  # the open problem's draft
    PLAN = "plan"  # the last plan result
    DEBUG = "debug"  # the diagnosis and the simulation
    EXECUTION = "execution"  # the plan execution's state and questions
    MESSAGES = "messages"  # an in-place message


#: The predicate choices of the row editor, as iRoPro words them ("is clear/thin/flat/on/stackable").
PREDICATE_LABELS: dict[str, str] = {
    "on": "is on",
    "clear": "is clear",
    "stackable": "is stackable on",
    "flat": "is flat",
    "thin": "is thin",
}


def next_name(prefix: str, existing: list[str]) -> str:
    """iRoPro's auto names: ``action1``, ``problem2``... (the first free number)."""
    taken = {n.lower() for n in existing}
    k = 1
    while f"{prefix}{k}".lower() in taken:
        k += 1
    return f"{prefix}{k}"


class Controller:
    """App state plus domain/action-list operations; editors live in :attr:`actions_ed` / :attr:`problems_ed`."""

    def __init__(
        self,
        library: Library,
        teacher: Teacher,
        planner: object = None,
        detect: Optional[Callable[[], Perceived]] = None,
    ) -> None:
        from .action_editor import ActionEditor
        from .problem_editor import ProblemEditor

        self.library, self.teacher, self.planner = library, teacher, planner
        self._detect = detect or teacher.world.detect
        self.lock = threading.RLock()
        self._listeners: list[Callable[[str], None]] = []
        self.messages: dict[str, str] = {}
        self.domain: Optional[str] = None
        self.detected: Optional[Perceived] = None
        self.actions_ed = ActionEditor(self)
        self.problems_ed = ProblemEditor(self)
        doms = self.library.domains()
        if doms:
            self.domain = doms[0]

    # ------------------------------------------------------------ events and messages
    def on_change(self, fn: Callable[[Topic], None]) -> None:
        self._listeners.append(fn)

    def emit(self, *topics: Topic | str) -> None:
        """Tell every panel what changed (a word that is not a :class:`Topic` raises ValueError)."""
        for t in map(Topic, topics):
            for fn in list(self._listeners):
                try:
                    fn(t)
                except Exception:  # a broken panel must not break the action
                    log.exception("gui: a panel failed to redraw %r", t)

    def say(self, area: str, text: str) -> None:
        """Set the message shown in place in ``area`` ('' clears it)."""
        self.messages[area] = text
        self.emit(Topic.MESSAGES)

    def message(self, area: str) -> str:
        return self.messages.get(area, "")

    @contextmanager
    def guard(self, area: str, locked: bool = True) -> Iterator[None]:
        """Run an operation; an error becomes ``area``'s message instead of an exception.

        An :class:`IroproError` shows its message (written for the user); any other exception
        is a bug: ``area`` says "internal error: <type>: <message> (details in the log)" and the
        traceback is logged. Either way the operation returns as refused and the GUI goes on.
        Quick edits hold the lock (two tabs clicking at once); robot and planner work in jobs
        passes ``locked=False`` so edits stay possible while the robot moves.
        """
        if locked:
            self.lock.acquire()
        try:
            yield
        except IroproError as e:
            self.say(area, str(e) or type(e).__name__)
            note_refusal(self.message(area))  # a job that ran this says why it failed
        except Exception as e:  # a bug, not the user's doing
            log.exception("gui: internal error in the %r area", area)
            self.say(area, internal_error_text(e))
            note_refusal(self.message(area))
        finally:
            if locked:
                self.lock.release()

    def need_domain(self) -> str:
        if self.domain is None:
            raise TeachingError("Choose or create a user first (Home tab)")
        return self.domain

    # ------------------------------------------------------------ perception
    def detect(self) -> Perceived:
        """Detect the world now (slow: call from a job); every panel showing objects updates."""
        p = self._detect()
        with self.lock:
            self.detected = p
        self.emit(Topic.DETECTED)
        return p

    # ------------------------------------------------------------ domains ("users")
    def domains(self) -> list[str]:
        return self.library.domains()

    def create_domain(self, name: str) -> bool:
        with self.guard("domains"):
            name = name.strip() or next_name("user", self.library.domains())
            self.library.create_domain(name)
            self.domain = name
            self.actions_ed.close()
            self.problems_ed.close()
            self.say("domains", f"Created user '{name}'")
            self.emit(Topic.DOMAINS, Topic.ACTIONS, Topic.PROBLEMS)
            return True
        return False

    def select_domain(self, name: str) -> bool:
        with self.guard("domains"):
            if name not in self.library.domains():
                raise LibraryError(f"no user named {name!r}; pick one of {self.library.domains()} or create it")
            if name != self.domain:
                self.domain = name
                self.actions_ed.close()
                self.problems_ed.close()
                self.say("domains", "")
                self.emit(Topic.DOMAINS, Topic.ACTIONS, Topic.PROBLEMS)
            return True
        return False

    def delete_question(self, name: str) -> str:
        return f"Are you sure you want to delete the selected user '{name}'?"

    def delete_domain(self, name: str) -> bool:
        """Deletes the user and every action and problem in it (after the panel's confirmation)."""
        with self.guard("domains"):
            self.library.delete_domain(name)
            if self.domain == name:
                rest = self.library.domains()
                self.domain = rest[0] if rest else None
                self.actions_ed.close()
                self.problems_ed.close()
            self.say("domains", f"Deleted user '{name}'")
            self.emit(Topic.DOMAINS, Topic.ACTIONS, Topic.PROBLEMS)
            return True
        return False

    # ------------------------------------------------------------ action list
    def actions(self) -> list[TaughtAction]:
        return self.library.actions(self.domain) if self.domain else []

    def action_rows(self) -> list[tuple[str, str]]:
        """(name, ``name(TYPE, ...)``) for the list; empty → the panel shows iRoPro's empty text."""
        return [(a.name, a.schema.signature()) for a in self.actions()]

    def copy_action(self, name: str) -> bool:
        with self.guard("actions"):
            new = self.library.copy_action(self.need_domain(), name)
            self.say("actions", f"Copied '{name}' to '{new.name}'")
            self.emit(Topic.ACTIONS)
            return True
        return False

    def delete_action_question(self, name: str) -> str:
        return f"Are you sure you want to delete Action '{name}'?"

    def delete_action(self, name: str) -> bool:
        with self.guard("actions"):
            self.library.delete_action(self.need_domain(), name)
            if self.actions_ed.name == name:
                self.actions_ed.close()
            self.say("actions", f"Deleted action '{name}'")
            self.emit(Topic.ACTIONS)
            return True
        return False

    # ------------------------------------------------------------ stop
    def stop(self) -> None:
        """The STOP button's part here: stop the robot's program, the planner and any wait."""
        self.problems_ed.release_waits()
        try:
            self.teacher.stop()
        except Exception:
            log.exception("gui: STOP could not stop the robot's program")
        cancel = getattr(self.planner, "cancel", None)
        if cancel is not None:
            try:
                cancel()
            except Exception:
                log.exception("gui: STOP could not cancel the planner")
