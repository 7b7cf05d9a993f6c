"""Export and import of a whole domain: JSON (lossless, schema-checked) and PDDL text (for planners).

Import is all-or-nothing: the document is size-limited, parsed, checked field by field, every
action validated with the same rules as an edit, and only then written in one transaction, so a
bad file never leaves a half-imported domain behind.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Optional

from ..domain import Domain
from . import serialize as S

if TYPE_CHECKING:
    from .store import Library


def export_domain(lib: Library, name: str) -> dict[str, Any]:
    d = lib.domain(name)
    return {
        "format": S.FORMAT,
        "version": S.FORMAT_VERSION,
        "name": d.name,
        "types": S.types_json(d.types),
        "predicates": S.predicates_json(d.predicates),
        "actions": [S.action_json(a) for a in lib.actions(name)],
        "problems": [S.problem_json(p) for p in lib.problems(name)],
    }


def parse_domain_document(doc: Any) -> dict[str, Any]:
    """Check an exported document's shape; returns the parsed parts. Raises FormatError."""
    if isinstance(doc, (str, bytes)):
        doc = S.loads_limited(doc, "domain file")
    fmt = S._get(doc, "format", str, "")
    if fmt != S.FORMAT:
        raise S.FormatError(f"format: {fmt!r} is not an exported iRoPro domain (expected {S.FORMAT!r})")
    version = S._get(doc, "version", int, "")
    if version > S.FORMAT_VERSION:
        raise S.FormatError(
            f"version: {version} is newer than this program reads ({S.FORMAT_VERSION}); upgrade iropro_baxter"
        )
    return {
        "name": S._get(doc, "name", str, ""),
        "types": S.types_from(S._get(doc, "types", dict, ""), "types"),
        "predicates": S.predicates_from(S._get(doc, "predicates", dict, ""), "predicates"),
        "actions": S._list(doc, "actions", "", S.action_from),
        "problems": S._list(doc, "problems", "", S.problem_from) if "problems" in doc else [],
    }


def import_domain(lib: Library, doc: Any, name: Optional[str] = None) -> str:
    """Create a domain from an exported document (optionally under another name); returns its name."""
    from ..names import NameError_
    from ..world import WorldError
    from .store import LibraryError

    try:
        parts = parse_domain_document(doc)
    except (S.FormatError, WorldError, NameError_) as e:
        raise LibraryError(f"import refused, nothing was changed: {e}") from None
    target = name or parts["name"]
    with lib.transaction():
        try:
            lib.create_domain(target, parts["types"], parts["predicates"])
        except (WorldError, ValueError, LibraryError) as e:
            raise LibraryError(f"import refused, nothing was changed: {e}") from None
        for i, a in enumerate(parts["actions"]):
            try:
                lib.save_action(target, a)
            except (WorldError, ValueError) as e:
                raise LibraryError(f"import refused, nothing was changed: actions[{i}] ({a.name}): {e}") from None
        for i, p in enumerate(parts["problems"]):
            try:
                lib.save_problem(target, p)
            except (WorldError, ValueError) as e:
                raise LibraryError(f"import refused, nothing was changed: problems[{i}] ({p.name}): {e}") from None
    return target


# --------------------------------------------------------------------------- PDDL
def domain_pddl(d: Domain) -> str:
    """PDDL domain text, written by the planning package's writer (one PDDL dialect everywhere)."""
    from ..pddl.writer import write_domain

    return write_domain(d)
