"""The problem editor's state: detected objects, initial state, goals, plan, debug and execution.

Why a draft: iRoPro's problem must have a goal before it can be stored (``Problem.validate``),
but the user builds it in steps (detect, then add goals). The draft lives here and is written
to the library whenever it is valid, so a reload or a second browser tab sees the same problem.
Solving, the plan simulation and execution call the planner, ``simulate`` and the Teacher.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING, Any, Optional

from iropro_baxter.core.actions import edits
from iropro_baxter.core.domain import Problem
from iropro_baxter.core.errors import IroproInputError
from iropro_baxter.core.planning.diagnosis import Fix, FixKind
from iropro_baxter.core.planning.simulate import Simulation, describe_state, simulate
from iropro_baxter.core.world import Atom, Literal, State, check_atom

from . import wording
from .controller import Topic, next_name
from .execution import Pause
from .jobs import note_refusal

if TYPE_CHECKING:
    from .controller import Controller

NO_PLAN = "Baxter couldn't find a way to achieve the goal with the existing actions and their conditions."
PLAN_HEAD = "Baxter has found the following plan to reach your goal:"
UNDO_DEPTH = 20


class ExecState(StrEnum):
    """The plan execution as the Problems tab shows it."""

    IDLE = "idle"
    RUNNING = "running"
    DONE = "done"
    FAILED = "failed"


@dataclass
class Draft:
    name: str
    objects: dict[str, str] = field(default_factory=dict)
    atoms: set[Atom] = field(default_factory=set)
    goals: set[Literal] = field(default_factory=set)

    def problem(self) -> Problem:
        return Problem(self.name, State(dict(self.objects), frozenset(self.atoms)), frozenset(self.goals))

    def copy(self) -> Draft:
        return Draft(self.name, dict(self.objects), set(self.atoms), set(self.goals))


class ProblemEditor:
    """The open problem, its last plan result and simulation, and the execution state."""

    def __init__(self, ctl: Controller) -> None:
        self.ctl = ctl
        self.draft: Optional[Draft] = None
        self.undo_stack: list[Draft] = []
        self.result: Any = None  # PlanResult
        self.simulation: Optional[Simulation] = None
        self.sim_index = 0
        self.exec_state = ExecState.IDLE
        self.exec_step = 0
        self.pause = Pause()
        self.executor: Any = None  # the PlanExecutor while a plan runs
        self.report: Any = None  # its last ExecutionReport
        self.fix_undo: list[tuple[str, str, Any]] = []  # (fix text, action name or '', the action before)

    # ------------------------------------------------------------ list
    def names(self) -> list[str]:
        return [p.name for p in self.ctl.library.problems(self.ctl.domain)] if self.ctl.domain else []

    def problem_rows(self) -> list[tuple[str, str]]:
        """(name, its goals in words) for the list: "problem1" alone tells the user nothing."""
        probs = self.ctl.library.problems(self.ctl.domain) if self.ctl.domain else []
        return [(p.name, wording.goals_text(p.goals)) for p in probs]

    def default_pair(self) -> tuple[str, str]:
        """The goal form's first (element 1, element 2): an object and a free position."""
        d = self.draft
        return wording.default_goal_pair(d.objects, d.atoms) if d is not None else ("", "")

    def new(self) -> None:
        with self.ctl.lock:
            self._set(Draft(next_name("problem", self.names())))
            self.ctl.say("problem", "New problem: press 'Detect world objects' to read the initial state")

    def open(self, name: str) -> bool:
        with self.ctl.guard("problems"):
            p = self.ctl.library.problem(self.ctl.need_domain(), name)
            self._set(Draft(p.name, dict(p.init.objects), set(p.init.atoms), set(p.goals)))
            return True
        return False

    def delete(self, name: str) -> bool:
        with self.ctl.guard("problems"):
            self.ctl.library.delete_problem(self.ctl.need_domain(), name)
            if self.draft is not None and self.draft.name == name:
                self.close()
            self.ctl.emit(Topic.PROBLEMS)
            return True
        return False

    def close(self) -> None:
        self.draft, self.undo_stack, self.result, self.simulation = None, [], None, None
        self.ctl.emit(Topic.PROBLEM, Topic.PLAN, Topic.DEBUG)

    def _set(self, draft: Draft) -> None:
        self.draft, self.undo_stack, self.result, self.simulation = draft, [], None, None
        self.ctl.emit(Topic.PROBLEMS, Topic.PROBLEM, Topic.PLAN, Topic.DEBUG)

    def _need(self) -> Draft:
        if self.draft is None:
            raise IroproInputError("Create or open a problem first (+ new problem)")
        return self.draft

    def _store(self) -> None:
        """Write the draft to the library when it is complete (it has a goal)."""
        d = self._need()
        if d.goals:
            self.ctl.library.save_problem(self.ctl.need_domain(), d.problem())
            self.ctl.emit(Topic.PROBLEMS)

    def _change(self, area: str, fn: Any, done: str) -> bool:
        """Apply ``fn(draft_copy)`` (raises on invalid), keep the old draft for undo, store."""
        with self.ctl.guard(area):
            old = self._need()
            new = old.copy()
            fn(new)
            self.draft = new
            try:
                self._store()
            except Exception:
                self.draft = old
                raise
            self.undo_stack = (self.undo_stack + [old])[-UNDO_DEPTH:]
            self.ctl.say(area, done)
            self.ctl.emit(Topic.PROBLEM)
            return True
        return False

    # ------------------------------------------------------------ initial state
    def detect(self) -> bool:
        """Detect world objects (a job): objects and initial state; goals on vanished objects go."""
        with self.ctl.guard("problem", locked=False):
            self._need()
            p = self.ctl.detect()

            def fill(d: Draft) -> None:
                d.objects, d.atoms = dict(p.state.objects), set(p.state.atoms)
                d.goals = {g for g in d.goals if all(a in d.objects for a in g.atom.args)}

            return self._change("problem", fill, f"Detected {len(p.state.objects)} elements")
        return False

    def set_object_type(self, obj: str, new_type: str) -> bool:
        def fn(d: Draft) -> None:
            types = self.ctl.library.domain(self.ctl.need_domain()).types
            types.check(new_type, f"type of {obj}")
            d.objects[obj] = new_type
            self._validate(d)

        return self._change("problem", fn, f"{obj} is now a {new_type.upper()}")

    def _validate(self, d: Draft) -> None:
        dom = self.ctl.library.domain(self.ctl.need_domain())
        edits.check_literal_set({Literal(a) for a in d.atoms}, "initial_state", d.objects, dom.types)
        edits.check_literal_set(d.goals, "goal_state", d.objects, dom.types)
        for a in sorted(d.atoms):
            check_atom(a, d.objects, dom.types, dom.predicates, f"initial state '{Literal(a).english()}'")
        for g in sorted(d.goals):
            check_atom(g.atom, d.objects, dom.types, dom.predicates, f"goal '{g.english()}'")

    def _literal(self, element1: str, negated: bool, predicate: str, element2: str) -> Literal:
        dom = self.ctl.library.domain(self.ctl.need_domain())
        sig = dom.predicates.get(predicate)
        args = [a for a in [element1] + ([element2] if sig is not None and sig.arity == 2 else []) if a]
        if sig is None or len(args) != sig.arity:
            raise edits.EditError("Complete your new predicate before adding it")
        return Literal(Atom(predicate, tuple(args)), not negated)

    def add_fact(self, element1: str, negated: bool, predicate: str, element2: str = "") -> bool:
        def fn(d: Draft) -> None:
            lit = self._literal(element1, negated, predicate, element2)
            if not lit.positive:
                raise edits.EditError(
                    "The initial state lists what is true: untick 'not' (what is not listed is false)"
                )
            if lit.atom in d.atoms:
                raise edits.EditError(f"This initial_state exists already: {lit.english()}")
            d.atoms.add(lit.atom)
            self._validate(d)

        return self._change("initial", fn, "Added to the initial state")

    def remove_fact(self, index: int) -> bool:
        def fn(d: Draft) -> None:
            d.atoms.discard(self.facts()[index])

        return self._change("initial", fn, "Removed from the initial state")

    def facts(self) -> list[Atom]:
        return sorted(self.draft.atoms, key=lambda a: (a.predicate != "on", Literal(a).english())) if self.draft else []

    # ------------------------------------------------------------ goals
    def add_goal(self, element1: str, negated: bool, predicate: str, element2: str = "") -> bool:
        def fn(d: Draft) -> None:
            lit = self._literal(element1, negated, predicate, element2)
            if lit in d.goals:
                raise edits.EditError(f"This goal_state exists already: {lit.english()}")
            d.goals.add(lit)
            self._validate(d)

        return self._change("goals", fn, "Goal added")

    def remove_goal(self, index: int) -> bool:
        def fn(d: Draft) -> None:
            d.goals.discard(self.goals()[index])
            if not d.goals:
                raise edits.EditError("A problem needs at least one goal; add another goal before removing this one")

        return self._change("goals", fn, "Goal removed")

    def goals(self) -> list[Literal]:
        return sorted(self.draft.goals, key=lambda l: l.english()) if self.draft else []

    def undo(self) -> bool:
        with self.ctl.guard("problem"):
            if not self.undo_stack:
                raise IroproInputError("Nothing to undo: this problem has no change since it was opened")
            self.draft = self.undo_stack.pop()
            self._store()
            self.ctl.say("problem", "Undone")
            self.ctl.emit(Topic.PROBLEM)
            return True
        return False

    # ------------------------------------------------------------ solve and debug
    def solve(self, mode: str = "ff", timeout: float = 20.0) -> bool:
        """Plan (a job). A failure opens the debug view with the diagnosis."""
        with self.ctl.guard("plan", locked=False):
            d = self._need()
            if not d.goals:
                raise edits.EditError("Add a goal first (2. Goal State)")
            domain = self.ctl.library.domain(self.ctl.need_domain())
            self.ctl.say("plan", "Solving…")
            res = self.ctl.planner.plan(domain, d.problem(), mode=mode, timeout=timeout)  # type: ignore[attr-defined]
            self.result, self.simulation, self.sim_index = res, None, 0
            if res.ok:
                self.ctl.library.add_plan(self.ctl.domain, d.name, [str(s) for s in res.steps])  # type: ignore[arg-type]
                self.simulation = simulate(domain, d.problem(), list(res.steps))
                self.ctl.say("plan", f"{PLAN_HEAD}" if res.steps else "The goal is already true: nothing to do.")
                n = len(res.steps)
                self.ctl.say("goals", f"Solved: a plan of {n} step{'s' if n != 1 else ''} (see 3. Generated Plan)")
            else:
                self.ctl.say("plan", f"{NO_PLAN} ({res.message}) See the Debug tab.")
                self.ctl.say("goals", "No plan found: the Debug tab says why and offers fixes")
                note_refusal(f"{NO_PLAN} Open the Debug tab: it says why and offers fixes.")
            self.ctl.emit(Topic.PLAN, Topic.DEBUG)
            return bool(res.ok)
        return False

    def plan_lines(self) -> list[str]:
        """``Action i: move(obj1, posA, posB)`` as iRoPro lists the plan."""
        if self.result is None or not self.result.ok:
            return []
        return [f"Action {i}: {s.action}({', '.join(s.args)})" for i, s in enumerate(self.result.steps, 1)]

    def no_plan_text(self) -> str:
        """What the plan box says with no plan: before a solve, how to get one; after a solve
        that found none, where the reason is (it said "add goals and press Solve" then too)."""
        if self.result is not None and not self.result.ok:
            return "No plan: the Debug tab says why and offers fixes"
        return "No plan yet: add goals and press Solve (2. Goal State)"

    def plan_sentences(self) -> list[str]:
        """The plan in words ("action1: move base1 from posB onto posM"), one per step."""
        if self.result is None or not self.result.ok:
            return []
        return wording.plan_sentences(list(self.result.steps), self.ctl.actions())

    def diagnosis(self) -> Any:
        return None if self.result is None else self.result.diagnosis

    def apply_fix(self, finding: int, fix: int, solving: bool = False) -> bool:
        """One click on a diagnosis fix: change the action or the problem as the fix says;
        ``solving``: the caller solves again at once (the Debug panel), so the message does not
        ask the user to."""
        with self.ctl.guard("debug"):
            diag = self.diagnosis()
            if diag is None:
                raise IroproInputError("No diagnosis yet: press Solve problem (2. Goal State) first")
            f: Fix = diag.findings[finding].fixes[fix]
            dom = self.ctl.library.domain(self.ctl.need_domain())
            lit = f.literal
            if f.kind is FixKind.CHANGE_PARAMETER_TYPE and f.action and f.parameter and f.new_type:
                param, new_type = f.parameter, f.new_type
                self._edit_action(
                    f.action, lambda a: edits.change_type(a, param, new_type, dom.types, dom.predicates), f.text
                )
            elif f.kind in (FixKind.ADD_PRECONDITION, FixKind.REMOVE_PRECONDITION) and f.action and lit is not None:
                op = edits.add_literal if f.kind is FixKind.ADD_PRECONDITION else edits.remove_literal
                self._edit_action(f.action, lambda a: op(a, "precondition", lit, dom.types, dom.predicates), f.text)
            elif f.kind is FixKind.ADD_FACT and lit is not None:
                if not self._change("debug", lambda d: d.atoms.add(lit.atom), ""):
                    return False
                self.fix_undo.append((f.text, "", None))
            elif f.kind is FixKind.REMOVE_GOAL and lit is not None:
                if not self._change("debug", lambda d: d.goals.difference_update({lit, Literal(lit.atom)}), ""):
                    return False
                self.fix_undo.append((f.text, "", None))
            elif f.kind is FixKind.REMOVE_GOAL:  # no literal: the user picks which goal
                raise IroproInputError(f"{f.text}: delete it in the goal list (2. Goal State)")
            else:  # teach_action
                raise IroproInputError(f"{f.text}: do this in the Actions tab (+ new action)")
            self.ctl.say("debug", f"Done: {f.text}." + (" Solved again with it." if solving else " Press Solve again."))
            return True
        return False

    def _edit_action(self, name: str, fn: Any, text: str = "") -> None:
        before = self.ctl.library.action(self.ctl.need_domain(), name)
        self.ctl.library.edit_action(self.ctl.need_domain(), name, fn)
        self.fix_undo.append((text, name, before))
        self.ctl.emit(Topic.ACTIONS, Topic.EDITOR)

    def undo_fix(self) -> bool:
        """Undo the last Debug fix: the action as it was, or the problem's last change."""
        with self.ctl.guard("debug"):
            if not self.fix_undo:
                raise IroproInputError("No fix to undo: the Debug fixes you apply can be undone here")
            text, action, before = self.fix_undo[-1]
            if action:
                self.ctl.library.edit_action(self.ctl.need_domain(), action, lambda a: before)
                self.ctl.emit(Topic.ACTIONS, Topic.EDITOR)
            elif not self.undo():
                return False
            self.fix_undo.pop()
            self.ctl.say("debug", f"Undone: {wording.plain(text)}. Solving again shows the plan without it.")
            return True
        return False

    def sim_move(self, delta: int) -> None:
        if self.simulation is not None and self.simulation.steps:
            self.sim_index = max(0, min(len(self.simulation.steps) - 1, self.sim_index + delta))
            self.ctl.emit(Topic.DEBUG)

    def sim_text(self) -> str:
        """The current simulation step and the state after it, in English."""
        sim = self.simulation
        if sim is None:
            return "Solve a problem to simulate its plan step by step."
        if not sim.steps:
            return "The plan is empty: the goal already holds."
        s = sim.steps[self.sim_index]
        after = describe_state(s.state_after) if s.state_after is not None else []
        goals = "\n".join(f"{'✔' if ok else '✘'} {t}" for t, ok in sim.goals)
        sentence = wording.step_sentence(s.step, next((a for a in self.ctl.actions() if a.name == s.step.action), None))
        detail = s.english().split("\n", 1)  # the step in PDDL, then its conditions and effects
        head = f"Step {self.sim_index + 1} of {len(sim.steps)}: {sentence}" + ("" if s.possible else "  (NOT POSSIBLE)")
        return (
            head
            + (f"\n{detail[1]}" if len(detail) > 1 else "")
            + "\n\nAfter this step:\n"
            + "\n".join(f"  {t}" for t in after)
            + (f"\n\nGoals at the end:\n{goals}" if self.sim_index == len(sim.steps) - 1 else "")
        )

    # ------------------------------------------------------------ execution
    def release_waits(self) -> None:
        """STOP: a waiting confirmation or failure question is answered 'Abort', the robot holds."""
        self.pause.release()
        if self.executor is not None:
            self.executor.cancel()

    def answer(self, choice: str) -> None:
        """A click on one of the execution pause buttons (Run this step / Retry / Replan / Skip / Abort)."""
        self.pause.answer(choice)

    def execute(self, job: Any, confirm: bool, mode: str = "ff") -> bool:
        """Run the plan closed loop (a job); ``confirm`` asks before each step."""
        from .execution import run_plan

        with self.ctl.guard("execution", locked=False):
            return run_plan(self, job, confirm, mode)
        self.set_exec(ExecState.FAILED, self.exec_step)
        return False

    def set_exec(self, state: ExecState | str, step: int = 0) -> None:
        self.exec_state, self.exec_step = ExecState(state), step
        self.ctl.emit(Topic.EXECUTION)
