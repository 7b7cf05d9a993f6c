"""Long work off the GUI's callback threads: one worker runs jobs in order, with progress.

GUI callbacks must return at once (viser runs them on a thread pool; a blocked callback freezes
nothing else but two clicks would race). They call :meth:`JobRunner.submit` and return; the job
runs on the worker thread, reports progress through the ``Job`` it receives, and may be
cancelled (the stop button). Listeners (the status panel) are told about every change.

A job that fails with an :class:`~iropro_baxter.core.errors.IroproError` shows that error's
message (it is written for the user); any other exception is a bug: the job shows
"internal error: <type>: <message> (details in the log)" and the traceback goes to the
``iropro_gui`` logger (Python logging: stderr, or the node's log when rospy configured logging).

A job that returns ``False`` was refused (the controller's ``guard`` turned an error into the
message of its area and returned ``False``): it is *failed*, with that message as its error
(:func:`note_refusal`), so the status never says "done" for work that did not happen. A job the
user stopped (STOP while it ran) is *cancelled* however it returned.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Callable, Optional

from iropro_baxter.core.errors import Cancelled, IroproError, internal_error_text

log = logging.getLogger("iropro_gui")
_refusal = threading.local()  # the last refusal said on this thread (the job worker's)


def note_refusal(text: str) -> None:
    """Record why the work running on this thread was refused (the job reports it as its error)."""
    _refusal.text = text


class JobState(StrEnum):
    """Where a :class:`Job` is in its life (compares equal to the old state words)."""

    QUEUED = "queued"
    RUNNING = "running"
    DONE = "done"
    FAILED = "failed"
    CANCELLED = "cancelled"

    @property
    def active(self) -> bool:
        """Queued or running: the progress bar shows."""
        return self in (JobState.QUEUED, JobState.RUNNING)


@dataclass
class Job:
    """A unit of long work and its observable status."""

    title: str
    fn: Callable[[Job], object]
    progress: float = 0.0  # 0..1
    message: str = ""
    state: JobState = JobState.QUEUED
    result: object = None
    error: str = ""  # what the user sees when the job failed or was cancelled
    started: float = 0.0
    finished: float = 0.0
    _cancel: threading.Event = field(default_factory=threading.Event, repr=False)
    _notify: Callable[[Job], None] = field(default=lambda j: None, repr=False)
    done_event: threading.Event = field(default_factory=threading.Event, repr=False)

    def report(self, progress: float, message: str = "") -> None:
        """Update progress (0..1) and the line shown under the progress bar."""
        self.progress = min(max(progress, 0.0), 1.0)
        if message:
            self.message = message
        self._notify(self)

    def check(self) -> None:
        """Raise :class:`Cancelled` if the user asked to stop (call between motions/steps)."""
        if self._cancel.is_set():
            raise Cancelled(f"{self.title}: stopped by the user")

    @property
    def cancelled(self) -> bool:
        return self._cancel.is_set()

    def wait(self, timeout: float | None = None) -> bool:
        return self.done_event.wait(timeout)


class JobRunner:
    """Runs submitted jobs one at a time on a daemon worker thread."""

    def __init__(self) -> None:
        self._queue: queue.Queue[Optional[Job]] = queue.Queue()
        self._listeners: list[Callable[[Job], None]] = []
        self.current: Job | None = None
        self.history: list[Job] = []
        self._thread = threading.Thread(target=self._run, name="gui-jobs", daemon=True)
        self._thread.start()

    def on_change(self, fn: Callable[[Job], None]) -> None:
        self._listeners.append(fn)

    def _emit(self, job: Job) -> None:
        for fn in list(self._listeners):
            try:
                fn(job)
            except Exception:
                log.exception("gui: a job listener failed")

    def submit(self, title: str, fn: Callable[[Job], object]) -> Job:
        """Queue ``fn(job)``; returns at once."""
        job = Job(title, fn, _notify=self._emit)
        self._queue.put(job)
        self._emit(job)
        return job

    def busy(self) -> bool:
        return self.current is not None or not self._queue.empty()

    def cancel_all(self) -> None:
        """Stop the running job (at its next check) and drop queued ones."""
        while True:
            try:
                job = self._queue.get_nowait()
            except queue.Empty:
                break
            if job is not None:
                job.state = JobState.CANCELLED
                job.done_event.set()
                self._emit(job)
        if self.current is not None:
            self.current._cancel.set()

    def _run(self) -> None:
        while True:
            job = self._queue.get()
            if job is None:
                return
            self.current = job
            job.state, job.started = JobState.RUNNING, time.monotonic()
            self._emit(job)
            self._execute(job)
            job.finished = time.monotonic()
            self.current = None
            self.history = (self.history + [job])[-50:]
            job.done_event.set()
            self._emit(job)

    @staticmethod
    def _execute(job: Job) -> None:
        """Run the job; an error becomes its state and its user-facing text, never a crash."""
        _refusal.text = ""
        try:
            job.result = job.fn(job)
            if job.cancelled:
                job.state, job.error = JobState.CANCELLED, f"{job.title}: stopped by the user"
            elif job.result is False:
                job.state = JobState.FAILED
                job.error = getattr(_refusal, "text", "") or f"{job.title}: not done (see the message in the panel)"
            else:
                job.state = JobState.DONE
                job.progress = 1.0
        except Cancelled as e:
            job.state, job.error = JobState.CANCELLED, str(e) or "stopped by the user"
        except IroproError as e:  # written for the user
            job.state, job.error = JobState.FAILED, str(e) or type(e).__name__
        except Exception as e:  # a bug: say so, and keep the traceback for the developer
            log.exception("gui: job %r failed with an internal error", job.title)
            job.state, job.error = JobState.FAILED, internal_error_text(e)

    def shutdown(self) -> None:
        self.cancel_all()
        self._queue.put(None)
