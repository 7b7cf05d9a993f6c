"""The GUI's state and every user action, with no viser import (unit-testable headless).

Why a controller: viser callbacks run on a thread pool and are hard to drive from tests. Panels
only translate clicks into one call here (or a job that calls here) and redraw from this state
when told a *topic* changed. The controller adds no domain logic: it calls the library, the
Teacher, the edits module, the planner and the simulation, and turns their errors into the
user-facing message of the area where the user acted (shown in place by the panel).

Topics: ``domains``, ``actions``, ``editor``, ``demo``, ``detected``, ``problems``, ``problem``,
``plan``, ``debug``, ``execution``, ``messages``.
"""

from __future__ import annotations

import re
import threading
import traceback
from contextlib import contextmanager
from typing import Callable, Iterator, Optional

from iropro_baxter.api import ExecutionError, Teacher, TeachingError
from iropro_baxter.core.actions.edits import EditError
from iropro_baxter.core.actions.program import TaughtAction
from iropro_baxter.core.library.store import Library, LibraryError
from iropro_baxter.core.names import NameError_
from iropro_baxter.core.world import Atom, Literal, Perceived, WorldError

#: Errors whose message is written for the user (shown in place, never as a crash).
USER_ERRORS: tuple[type[BaseException], ...] = (EditError, WorldError, LibraryError, TeachingError, NameError_,
                                                ExecutionError, ValueError, RuntimeError, TimeoutError)

#: The predicate choices of the row editor, as iRoPro words them ("is clear/thin/flat/on/stackable").
PREDICATE_LABELS: dict[str, str] = {"on": "is on", "clear": "is clear", "stackable": "is stackable on",
                                    "flat": "is flat", "thin": "is thin"}


def parse_literal(text: str) -> Literal:
    """``(clear ?to)`` or ``(not (on a b))`` (the diagnosis' Fix.literal) as a Literal."""
    words = re.findall(r"[^\s()]+", text)
    positive = not (words and words[0].lower() == "not")
    if not positive:
        words = words[1:]
    if not words:
        raise ValueError(f"not a literal: {text!r}")
    return Literal(Atom(words[0], tuple(words[1:])), positive)


def next_name(prefix: str, existing: list[str]) -> str:
    """iRoPro's auto names: ``action1``, ``problem2``... (the first free number)."""
    taken = {n.lower() for n in existing}
    k = 1
    while f"{prefix}{k}".lower() in taken:
        k += 1
    return f"{prefix}{k}"


class Controller:
    """App state plus domain/action-list operations; editors live in :attr:`actions_ed` / :attr:`problems_ed`."""

    def __init__(self, library: Library, teacher: Teacher, planner: object = None,
                 detect: Optional[Callable[[], Perceived]] = None) -> None:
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
    def on_change(self, fn: Callable[[str], None]) -> None:
        self._listeners.append(fn)

    def emit(self, *topics: str) -> None:
        for t in topics:
            for fn in list(self._listeners):
                try:
                    fn(t)
                except Exception:  # a broken panel must not break the action
                    traceback.print_exc()

    def say(self, area: str, text: str) -> None:
        """Set the message shown in place in ``area`` ('' clears it)."""
        self.messages[area] = text
        self.emit("messages")

    def message(self, area: str) -> str:
        return self.messages.get(area, "")

    @contextmanager
    def guard(self, area: str, locked: bool = True) -> Iterator[None]:
        """Run an operation; a user error becomes ``area``'s message instead of an exception.

        Quick edits hold the lock (two tabs clicking at once); robot and planner work in jobs
        passes ``locked=False`` so edits stay possible while the robot moves.
        """
        if locked:
            self.lock.acquire()
        try:
            yield
        except USER_ERRORS as e:
            self.say(area, str(e) or type(e).__name__)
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
        self.emit("detected")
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
            self.emit("domains", "actions", "problems")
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
                self.emit("domains", "actions", "problems")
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
            self.emit("domains", "actions", "problems")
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
            self.emit("actions")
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
            self.emit("actions")
            return True
        return False

    # ------------------------------------------------------------ stop
    def stop(self) -> None:
        """The STOP button's part here: stop the robot's program, the planner and any wait."""
        self.problems_ed.release_waits()
        try:
            self.teacher.stop()
        except Exception:
            traceback.print_exc()
        cancel = getattr(self.planner, "cancel", None)
        if cancel is not None:
            try:
                cancel()
            except Exception:
                traceback.print_exc()
