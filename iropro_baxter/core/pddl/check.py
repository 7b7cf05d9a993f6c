"""Re-parse generated PDDL with the maintained ``pddl`` parser (PyPI ``pddl``), used by tests
and by ``--check`` tooling.

Why a second parser: our writer and our reader agree with each other by construction; an
independent parser catches text that only we can read (e.g. the literal ``object - element``
hierarchy, which ``pddl`` rejects, planners.md §1). Imported lazily: it is a test dependency.
"""

from __future__ import annotations

from typing import Any

from ..errors import IroproInputError


class CheckError(IroproInputError, ValueError):
    """The independent parser rejected the text; the message is its own."""


def reparse(domain_text: str, problem_text: str | None = None) -> tuple[Any, Any]:
    """Parse with ``pddl``; returns its (Domain, Problem or None) objects."""
    from pddl.parser.domain import DomainParser  # type: ignore[import-untyped]
    from pddl.parser.problem import ProblemParser  # type: ignore[import-untyped]

    try:
        dom = DomainParser()(domain_text)
        prob = ProblemParser()(problem_text) if problem_text is not None else None
    except Exception as e:  # the library raises several parser-specific types
        raise CheckError(f"pddl parser: {e}") from e
    return dom, prob


def summary(domain_text: str, problem_text: str) -> dict[str, object]:
    """Names the independent parser saw (for comparing with what we meant to write)."""
    dom, prob = reparse(domain_text, problem_text)
    return {
        "actions": sorted(a.name for a in dom.actions),
        "predicates": sorted(p.name for p in dom.predicates),
        "requirements": sorted(str(r) for r in dom.requirements),
        "objects": sorted(o.name for o in prob.objects),
    }
