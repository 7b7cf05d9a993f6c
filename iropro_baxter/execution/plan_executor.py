"""Closed-loop plan execution: perceive, act, perceive again, compare with what the plan promised.

iRoPro executed a plan open loop (reference §D.3): it bound every step once, ran the programs in a
row, and an operator typed r/c/x on a terminal. Here every step is

1. *detect* the scene and bind the step's parameters to the landmarks perceived **now** (an object
   nudged since planning is grasped where it is), check its preconditions on that state;
2. optionally ask for *confirmation* (the paper's per-step confirmation, as a callback);
3. *run* the action's keyframe program;
4. *detect* again and check the step's effects (:func:`~iropro_baxter.core.planning.simulate.check_effects`).

The detection after a step that succeeded is also the next step's detection before it: nothing
moved in between (issue 18: it repeated a ~1 s perception call per step). After a pause (the
user decided, maybe after touching the scene) the next step detects afresh.

Any problem (precondition false, program error such as a missed grasp, effect not perceived,
perception failure) becomes a :class:`Failure` with a plain-language reason, and execution pauses
on the ``decide`` callback: retry the step, replan from the perceived state, skip it, or abort.
Two cases do not pause: a *lost robot* (its state topics fell silent: crash, kill -9, cable; the
error chain carries ``robot_lost = True``, see :class:`~iropro_baxter.robot.wait.RobotLost`) ends
the execution at once with kind ``robot`` and no further detection, since nothing can be retried
until it is back; and any error raised while :meth:`PlanExecutor.cancel` is pending counts as the
cancel (a halted arm interrupts its move with an error).
Everything the robot does goes through injected callables (``detect``, ``run_program``,
``plan``), so this module has no ROS dependency and is unit-tested with fakes.

Static facts (``stackable``, ``flat``, ``thin``) are not perceivable; they are carried over from
the problem's initial state into every perceived state used for checks and replanning.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from enum import Enum, StrEnum
from typing import Callable, Mapping, Optional, Sequence

from ..core.actions.program import Program
from ..core.actions.schema import GroundAction
from ..core.domain import Domain, Problem
from ..core.errors import IroproExecutionError
from ..core.pddl.plans import PlanStep
from ..core.planning.planner import PlanResult
from ..core.planning.simulate import EffectCheck, check_effects
from ..core.planning.validate import ground_step
from ..core.world import Landmark, Literal, Perceived, State, WorldError
from .program_executor import StepCancelled

#: Predicates perception cannot see; taken from the problem's initial state.
STATIC = ("stackable", "flat", "thin")

Detect = Callable[[], Perceived]
RunProgram = Callable[[Program, Mapping[str, Landmark], Mapping[str, str]], None]
PlanFn = Callable[[Domain, Problem], PlanResult]


class Decision(str, Enum):
    """What to do after a failure (the GUI's buttons)."""

    RETRY = "retry"
    REPLAN = "replan"
    SKIP = "skip"
    ABORT = "abort"


class FailureKind(StrEnum):
    """Which check of a step failed (:attr:`Failure.kind`)."""

    PERCEPTION = "perception"  # the scene could not be detected, before or after the step
    PRECONDITION = "precondition"  # the step cannot be bound to, or does not hold on, what is seen now
    EXECUTION = "execution"  # the program failed (missed grasp, no IK, ...) or there is none
    EFFECTS = "effects"  # the program ran but the perceived scene is not what the step promised
    ROBOT = "robot"  # the robot stopped answering: execution ends, nothing is retried


@dataclass(frozen=True)
class Failure:
    """Why a step did not work, for the user (``reason``) and for the policy (``kind``)."""

    step: int  # 1-based index in the plan being executed
    action: str  # the ground step, e.g. "(move-base base1 posA posB)"
    kind: FailureKind
    reason: str  # plain language, for the user
    check: Optional[EffectCheck] = None
    perceived: Optional[Perceived] = None

    def english(self) -> str:
        return f"step {self.step} {self.action}: {self.reason}"


@dataclass
class ExecutionReport:
    """The outcome of one :meth:`PlanExecutor.execute` call."""

    done: list[str] = field(default_factory=list)  # ground steps completed, in order
    skipped: list[str] = field(default_factory=list)
    failures: list[Failure] = field(default_factory=list)
    decisions: list[tuple[int, Decision]] = field(default_factory=list)
    replans: int = 0
    final: Optional[Perceived] = None
    goal_holds: bool = False
    unmet_goals: list[str] = field(default_factory=list)  # English
    cancelled: bool = False
    aborted: bool = False
    robot_lost: bool = False  # the robot stopped answering; nothing was detected afterwards
    message: str = ""

    @property
    def success(self) -> bool:
        return self.goal_holds and not self.cancelled and not self.aborted

    def english(self, words: Optional[Mapping[str, str]] = None) -> str:
        """The report as lines of text; ``words`` names steps (their PDDL text, as in ``done``)
        in words, e.g. the GUI's "action1: move obj2 from posB onto posC" (others stay as they are)."""
        say = (lambda s: words.get(s, s)) if words else (lambda s: s)
        done = f" ({', '.join(map(say, self.done))})" if self.done else ""
        lines = [self.message, f"steps done: {len(self.done)}{done}"]
        lines += [f"skipped: {say(s)}" for s in self.skipped]
        lines += [f"problem: {f.english()}" for f in self.failures]
        lines += [f"goal not reached: {g}" for g in self.unmet_goals]
        return "\n".join(lines)


class _Abort(IroproExecutionError):
    """Internal: leave the step loop with ``message``."""


def with_statics(perceived: State, init: State) -> State:
    """The perceived state plus the static facts of ``init`` about objects still present."""
    statics = {a for a in init.atoms if a.predicate in STATIC and all(x in perceived.objects for x in a.args)}
    return perceived.with_atoms(perceived.atoms | statics)


def effect_literals(g: GroundAction) -> frozenset[Literal]:
    """What a step must make true/false: add effects hold, delete effects (not re-added) do not."""
    pos = {Literal(a) for a in g.add_effects}
    neg = {Literal(a, False) for a in g.del_effects - g.add_effects}
    return frozenset(pos | neg)


def robot_lost(e: BaseException) -> bool:
    """True when ``e`` or an exception it was raised from says the robot is lost (``robot_lost``)."""
    seen: set[int] = set()
    cur: Optional[BaseException] = e
    while cur is not None and id(cur) not in seen:
        if getattr(cur, "robot_lost", False):
            return True
        seen.add(id(cur))
        cur = cur.__cause__ or cur.__context__
    return False


def _never(_: Failure) -> Decision:
    return Decision.ABORT


class PlanExecutor:
    """Executes plans step by step with re-detection; one plan at a time.

    ``programs`` maps action names (case-insensitive) to keyframe programs; ``run_program`` is
    usually :meth:`ProgramExecutor.run`; ``stop_robot`` is called on :meth:`cancel` (e.g.
    :meth:`ProgramExecutor.stop`, which makes the arm hold at the next motion boundary).
    """

    def __init__(
        self,
        domain: Domain,
        programs: Mapping[str, Program],
        detect: Detect,
        run_program: RunProgram,
        plan: Optional[PlanFn] = None,
        decide: Callable[[Failure], Decision] = _never,
        confirm: Optional[Callable[[int, int, str], bool]] = None,
        progress: Optional[Callable[[int, int, str], None]] = None,
        stop_robot: Callable[[], None] = lambda: None,
        max_attempts: int = 3,
        max_replans: int = 3,
        will_move: Optional[Callable[[str], bool]] = None,
    ) -> None:
        self.domain, self.detect, self.run_program = domain, detect, run_program
        self.programs = {k.lower(): v for k, v in programs.items()}
        self.plan, self.decide, self.confirm = plan, decide, confirm
        self.progress, self.stop_robot = progress, stop_robot
        self.max_attempts, self.max_replans = max_attempts, max_replans
        self._cancel = threading.Event()
        self._last: Optional[Perceived] = None  # the latest detection, if nothing moved since
        #: told each step's arm before its detection; True: the world source will move the other
        #: arm out of its way, so the step detects afresh (ClearViewWorld.will_move)
        self.will_move = will_move

    def cancel(self) -> None:
        """Stop: the running program halts at its next motion boundary (arms hold), no further step starts."""
        self._cancel.set()
        self.stop_robot()

    # ------------------------------------------------------------------ helpers
    def _say(self, i: int, n: int, msg: str) -> None:
        if self.progress:
            self.progress(i, n, msg)

    def _perceive(self, init: State, reuse: bool = False) -> tuple[Perceived, State]:
        """A detection now, or with ``reuse`` the latest one when nothing moved since it."""
        p = self._last if reuse and self._last is not None else self.detect()
        self._last = p
        return p, with_statics(p.state, init)

    def _replan(self, problem: Problem, state: State) -> list[PlanStep]:
        """A new plan from ``state``; raises :class:`_Abort` with the planner's reason when there is none."""
        if self.plan is None:
            raise _Abort("replanning is not available (no planner given)")
        res = self.plan(self.domain, Problem(problem.name, state, problem.goals))
        if not res.ok:
            why = res.diagnosis.english() if res.diagnosis is not None else res.message
            raise _Abort(f"replanning from the perceived state failed ({res.outcome.value}): {why}")
        return list(res.steps)

    # --------------------------------------------------------------- one step
    def _attempt(self, index: int, total: int, step: PlanStep, init: State) -> tuple[Optional[Failure], State]:
        """Detect, bind, (confirm,) run, detect, check. Returns (failure or None, perceived state after)."""
        label = str(step)
        program = self.programs.get(step.action.lower())
        try:  # (asking the world source reads the arms' poses: a robot error is a perception failure too)
            clear = program is not None and self.will_move is not None and self.will_move(program.arm)
            before, state = self._perceive(init, reuse=not clear)  # the last step's "after", if it succeeded
        except Exception as e:  # perception is a remote service: any error is a reason to pause
            if self._cancel.is_set():  # e.g. clearing the camera's view was halted
                raise StepCancelled(0, "stopped by the user") from e
            return Failure(index, label, FailureKind.PERCEPTION, f"the scene could not be detected: {e}"), init
        try:
            g = ground_step(self.domain, Problem("now", state, frozenset()), step)
        except WorldError as e:
            return Failure(
                index,
                label,
                FailureKind.PRECONDITION,
                f"cannot bind the step to what is seen now: {e}",
                perceived=before,
            ), state
        unmet = g.unmet(state)
        if unmet:
            return Failure(
                index,
                label,
                FailureKind.PRECONDITION,
                "cannot start: " + "; ".join(l.negate().english() for l in unmet) + " (as perceived now)",
                perceived=before,
            ), state
        if program is None:
            return Failure(
                index, label, FailureKind.EXECUTION, f"the action {step.action!r} has no taught program"
            ), state
        schema = self.domain.action(step.action)
        binding = {p.name: a for p, a in zip(schema.parameters, step.args)}
        if self.confirm is not None and not self.confirm(index, total, label):
            raise _Abort(f"step {index} {label} was not confirmed; execution stopped")
        if self._cancel.is_set():
            raise StepCancelled(0, "stopped by the user")
        self._say(index, total, f"executing {label}")
        self._last = None  # the robot moves: any earlier detection is stale
        try:
            self.run_program(program, before.landmarks, binding)
        except StepCancelled:
            raise
        except Exception as e:  # ExecutionError names the keyframe and the cause
            if self._cancel.is_set():  # a halted arm interrupts its move with an error
                raise StepCancelled(0, "stopped by the user") from e
            if robot_lost(e):
                return Failure(index, label, FailureKind.ROBOT, f"the robot was lost: {e}"), state
            after = self._safe_detect(init)
            return Failure(
                index,
                label,
                FailureKind.EXECUTION,
                f"the robot could not do it: {e}",
                perceived=after[0] if after else None,
            ), after[1] if after else state
        self._say(index, total, f"checking the effects of {label}")
        try:
            after_p, after = self._perceive(init)
        except Exception as e:
            if self._cancel.is_set():
                raise StepCancelled(0, "stopped by the user") from e
            return Failure(
                index, label, FailureKind.PERCEPTION, f"the scene could not be detected after the step: {e}"
            ), state
        chk = check_effects(g.apply(state), after, effect_literals(g))
        if not chk.ok:
            return Failure(
                index, label, FailureKind.EFFECTS, f"the step did not have its effect: {chk.text}", chk, after_p
            ), after
        return None, after

    def _safe_detect(self, init: State) -> Optional[tuple[Perceived, State]]:
        try:
            return self._perceive(init)
        except Exception:
            return None

    # ------------------------------------------------------------- whole plan
    def execute(
        self, problem: Problem, steps: Sequence[PlanStep], perceived: Optional[Perceived] = None
    ) -> ExecutionReport:
        """Execute ``steps`` (a plan for ``problem``) closed loop; never raises for robot failures.

        ``perceived``: the detection ``problem`` was made from, when nothing can have moved since
        (a script that plans and executes at once): the first step binds to it instead of
        detecting again (about 1 s of robot time). Leave it out whenever a person decided in
        between (the GUI's Execute button): then the first step detects afresh."""
        self._cancel.clear()
        self._last = perceived
        report = ExecutionReport()
        todo, init, i, attempts = list(steps), problem.init, 0, 0
        last_state = init
        try:
            while i < len(todo):
                if self._cancel.is_set():
                    raise StepCancelled(0, "stopped by the user")
                k = len(report.done) + len(report.skipped) + 1  # step number as the user sees it
                n = k + len(todo) - i - 1
                self._say(k, n, f"step {k} of {n}: {todo[i]}")
                failure, last_state = self._attempt(k, n, todo[i], init)
                if failure is None:
                    report.done.append(str(todo[i]))
                    i, attempts = i + 1, 0
                    continue
                report.failures.append(failure)
                if failure.kind is FailureKind.ROBOT:
                    report.robot_lost = True
                    raise _Abort(f"stopped: {failure.english()}; start a new execution when the robot is back")
                self._say(k, n, f"paused: {failure.english()}")
                decision = self.decide(failure)
                self._last = None  # the pause took time (the user may have changed the scene): detect afresh
                report.decisions.append((k, decision))
                if decision is Decision.RETRY:
                    attempts += 1
                    if attempts >= self.max_attempts:
                        raise _Abort(f"step {k} {todo[i]} failed {attempts} times; giving up")
                elif decision is Decision.SKIP:
                    report.skipped.append(str(todo[i]))
                    i, attempts = i + 1, 0
                elif decision is Decision.REPLAN:
                    if report.replans >= self.max_replans:
                        raise _Abort(f"replanned {report.replans} times already; giving up")
                    report.replans += 1
                    self._say(k, n, "replanning from the perceived state")
                    fresh = self._safe_detect(init)
                    todo, i, attempts = self._replan(problem, fresh[1] if fresh else last_state), 0, 0
                else:
                    raise _Abort(f"aborted after: {failure.english()}")
        except StepCancelled:
            report.cancelled, report.message = True, "cancelled by the user; the arms hold their position"
        except _Abort as e:
            report.aborted, report.message = True, str(e)
        self._finish(problem, report, last_state)
        return report

    def _finish(self, problem: Problem, report: ExecutionReport, fallback: State) -> None:
        """Detect the final scene and say whether the goal holds there."""
        if self._last is not None:
            final: Optional[tuple[Perceived, State]] = (self._last, with_statics(self._last.state, problem.init))
        else:  # a lost robot cannot be perceived; after a STOP nothing moves (detecting clears the view)
            final = None if report.robot_lost or report.cancelled else self._safe_detect(problem.init)
        state = final[1] if final else fallback
        report.final = final[0] if final else None
        unmet = sorted(g for g in problem.goals if not state.holds(g))
        report.goal_holds, report.unmet_goals = not unmet, [g.english() for g in unmet]
        if not report.message:
            report.message = "the goal holds" if not unmet else "all steps ran but the goal does not hold"
        elif not unmet:
            report.message += " (the goal holds anyway)"


def action_programs(actions: Sequence[object]) -> dict[str, Program]:
    """Name → program for :class:`~iropro_baxter.core.actions.program.TaughtAction` objects."""
    return {a.name: a.program for a in actions}  # type: ignore[attr-defined]


__all__ = [
    "PlanExecutor",
    "ExecutionReport",
    "Failure",
    "FailureKind",
    "Decision",
    "with_statics",
    "effect_literals",
    "action_programs",
    "robot_lost",
]
