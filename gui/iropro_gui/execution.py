"""Plan execution for the GUI: the closed-loop PlanExecutor wired to buttons instead of a terminal.

Why a separate module: the executor calls back (``confirm`` before a step, ``decide`` after a
failure) from the job thread and expects an answer; the answer comes from a button click on
another thread. :class:`Pause` is that hand-over: the job thread publishes the question (the
panel shows it with its buttons) and waits, checking for STOP, until a click answers it.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING, Any, Optional

from iropro_baxter import compose
from iropro_baxter.execution.plan_executor import Decision, ExecutionReport, Failure

from .jobs import note_refusal

if TYPE_CHECKING:
    from .problem_editor import ProblemEditor

CONFIRM_CHOICES = ("Run this step", "Abort")
FAILURE_CHOICES = ("Retry", "Replan", "Skip", "Abort")


class Pause:
    """A question the running job waits on: ``choices`` for the panel, :meth:`answer` from a click."""

    def __init__(self) -> None:
        self.question = ""
        self.choices: tuple[str, ...] = ()
        self._answer: Optional[str] = None
        self._event = threading.Event()

    def ask(self, question: str, choices: tuple[str, ...], job: Any, on_change: Any) -> str:
        self.question, self.choices, self._answer = question, choices, None
        self._event.clear()
        on_change()
        try:
            while not self._event.wait(0.1):
                if job.cancelled:
                    return "Abort"
            return self._answer or "Abort"
        finally:
            self.question, self.choices = "", ()
            on_change()

    def answer(self, choice: str) -> None:
        if choice in self.choices:
            self._answer = choice
            self._event.set()

    def release(self) -> None:
        """STOP: whoever waits gets 'Abort'."""
        self._answer = "Abort"
        self._event.set()


def run_plan(ed: ProblemEditor, job: Any, confirm: bool, mode: str = "ff") -> bool:
    """Execute the editor's current plan closed loop; the report becomes the 'execution' message."""
    ctl = ed.ctl
    res, draft = ed.result, ed.draft
    if draft is None or res is None or not res.ok:
        text = (
            "There is no plan to execute: no plan reaches this goal; open the Debug tab to see why"
            if res is not None
            else "There is no plan to execute yet: press Solve problem (2. Goal State) first"
        )
        ctl.say("execution", text)
        note_refusal(text)  # the status line says it too (not "press Detect world objects ...")
        return False
    domain_name = ctl.need_domain()
    domain = ctl.library.domain(domain_name)
    programs = ctl.library.actions(domain_name)
    teacher = ctl.teacher
    changed = lambda: ctl.emit("execution")  # noqa: E731

    def progress(k: int, n: int, msg: str) -> None:
        ed.exec_step = k
        job.report((k - 1) / max(n, 1), f"Step {k} of {n}: {msg}")
        ctl.say("execution", f"Step {k} of {n}: {msg}")
        if job.cancelled:
            executor.cancel()

    def ask_confirm(k: int, n: int, label: str) -> bool:
        return ed.pause.ask(f"Next: step {k} of {n} {label}", CONFIRM_CHOICES, job, changed) == CONFIRM_CHOICES[0]

    def decide(f: Failure) -> Decision:
        ch = ed.pause.ask(f"Paused at {f.english()}. What now?", FAILURE_CHOICES, job, changed)
        return {"Retry": Decision.RETRY, "Replan": Decision.REPLAN, "Skip": Decision.SKIP}.get(ch, Decision.ABORT)

    executor = compose.plan_executor(
        domain,
        programs,
        detect=ctl.detect,
        runner=teacher.executor,
        planner=ctl.planner,
        mode=mode,
        timeout=20.0,  # type: ignore[arg-type]
        decide=decide,
        confirm=ask_confirm if confirm else None,
        progress=progress,
        stop_robot=teacher.stop,
    )
    ed.executor = executor
    ed.set_exec("running", 1)
    try:
        report: ExecutionReport = executor.execute(draft.problem(), list(res.steps))
    finally:
        ed.executor = None
    ed.report = report
    # the steps in the plan's words ("action1: move obj2 from posB onto posC"), not as PDDL
    words = dict(zip(map(str, res.steps), ed.plan_sentences()))
    text = ("Done: " if report.success else "") + report.english(words)  # english() starts "the goal holds"
    ctl.say("execution", text.strip())
    if not report.success:
        note_refusal(text.strip())  # the job's failure says why
    ed.set_exec("done" if report.success else "failed", ed.exec_step)
    return report.success
