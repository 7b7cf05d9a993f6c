"""Named codes of the planning protocol: Fast Downward's exit codes and the worker's status words.

Why names: the worker decided "unsolvable" from ``code in {10, 11}`` and "timeout" from
``{21, 23, 24}``, and the client compared status strings such as ``"hung"`` that only the
code's comments explained. Both are str/int valued enums, so the JSON lines between the worker
and its client stay as they were (``"status": "plan"``) and a raw exit code compares equal to
its member.
"""

from __future__ import annotations

from enum import IntEnum, StrEnum


class FDExitCode(IntEnum):
    """Exit codes of Fast Downward (the ``downward`` search binary and the driver), with the
    upstream names of ``driver/returncodes.py`` (aibasel/downward; documented on
    fast-downward.org under "Exit codes"). 0-9: a plan was found; 10-19: no plan, and the
    component says why; 20-29: out of resources without a plan; 30-39: errors."""

    SUCCESS = 0
    SEARCH_PLAN_FOUND_AND_OUT_OF_MEMORY = 1
    SEARCH_PLAN_FOUND_AND_OUT_OF_TIME = 2
    SEARCH_PLAN_FOUND_AND_OUT_OF_MEMORY_AND_TIME = 3
    TRANSLATE_UNSOLVABLE = 10  # the translator proved there is no plan
    SEARCH_UNSOLVABLE = 11  # a complete search exhausted the state space
    SEARCH_UNSOLVED_INCOMPLETE = 12  # an incomplete search (EHC) gave up: nothing is proven
    SEARCH_UNSOLVABLE_WITHIN_BOUND = 13  # no plan within the given cost bound (we set none)
    TRANSLATE_OUT_OF_MEMORY = 20
    TRANSLATE_OUT_OF_TIME = 21
    SEARCH_OUT_OF_MEMORY = 22
    SEARCH_OUT_OF_TIME = 23
    SEARCH_OUT_OF_MEMORY_AND_TIME = 24
    TRANSLATE_CRITICAL_ERROR = 30
    TRANSLATE_INPUT_ERROR = 31
    SEARCH_CRITICAL_ERROR = 32
    SEARCH_INPUT_ERROR = 33
    SEARCH_UNSUPPORTED = 34
    DRIVER_CRITICAL_ERROR = 35
    DRIVER_INPUT_ERROR = 36
    DRIVER_UNSUPPORTED = 37


#: Exit codes that prove the task has no plan.
UNSOLVABLE_CODES = frozenset({FDExitCode.TRANSLATE_UNSOLVABLE, FDExitCode.SEARCH_UNSOLVABLE})
#: Exit codes of a search that ran out of time (out of memory *and* time counts as time: a
#: longer timeout or another search may still succeed).
TIMEOUT_CODES = frozenset(
    {FDExitCode.TRANSLATE_OUT_OF_TIME, FDExitCode.SEARCH_OUT_OF_TIME, FDExitCode.SEARCH_OUT_OF_MEMORY_AND_TIME}
)
#: Exit codes of a search that ran out of memory (our RLIMIT_AS cap).
MEMORY_CODES = frozenset({FDExitCode.TRANSLATE_OUT_OF_MEMORY, FDExitCode.SEARCH_OUT_OF_MEMORY})


class WorkerStatus(StrEnum):
    """The ``status`` of a planner worker answer (and of one search phase in it), and of the
    client's :class:`~iropro_baxter.core.planning.backends.RawResult`."""

    READY = "ready"  # the worker's first line: the translator is imported
    ALIVE = "alive"  # heartbeat while a request is being worked on (not an answer)
    PLAN = "plan"
    UNSOLVABLE = "unsolvable"  # proven: no plan exists
    TIMEOUT = "timeout"
    INCOMPLETE = "incomplete"  # phase only: an incomplete search gave up; the next phase runs
    BUDGET = "budget"  # phase only: the search used up its work budget (evaluations); the next phase runs
    MEMORY = "memory"  # out of memory
    PDDL_ERROR = "pddl_error"  # the translator refused the PDDL text
    ERROR = "error"
    CANCELLED = "cancelled"  # client only: the request was cancelled and the worker killed
    HUNG = "hung"  # client only: the worker sent no heartbeat for too long and was killed


__all__ = ["FDExitCode", "UNSOLVABLE_CODES", "TIMEOUT_CODES", "MEMORY_CODES", "WorkerStatus"]
