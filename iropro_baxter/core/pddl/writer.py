"""Domain/Problem → PDDL text (``:strips :typing``, plus ``:negative-preconditions`` and
``:equality`` only when used, so the text stays readable by as many planners as possible).

Why these choices:

* Every user name passes :func:`iropro_baxter.core.names.check_name` (through ``validate()``)
  before it is written; names are compared case-insensitively because planners lower- or
  upper-case them, so two objects ``A`` and ``a`` are refused here rather than confused later.
* iRoPro's type ``object`` is PDDL's built-in root type, so "object is an element" would be a
  cycle. It is written as ``item`` (or ``item1``… if the user has a type called item) and the
  hierarchy's root is declared ``- object``. :class:`PddlTask` keeps the mapping back.
* Two parameters whose types overlap (one is a subtype of the other) get
  ``(not (= ?a ?b))``: a demonstration involves distinct landmarks, and without it a planner may
  put an object on itself (``move c4 pd c4``), which PDDL validators accept but a robot cannot do
  (planners.md §5).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import combinations
from typing import Iterable, Mapping

from ..actions.schema import ActionSchema
from ..domain import Domain, Problem
from ..world import Atom, Literal, TypeHierarchy, WorldError

PDDL_ROOT = "object"


def pddl_type_names(types: TypeHierarchy) -> dict[str, str]:
    """Our type name → the name written in PDDL (lower case; ``object`` renamed)."""
    taken = {t.lower() for t in types.parents}
    out: dict[str, str] = {}
    for t in types.parents:
        if t.lower() == PDDL_ROOT:
            alias, i = "item", 0
            while alias in taken:
                i += 1
                alias = f"item{i}"
            out[t] = alias
        else:
            out[t] = t.lower()
    return out


def distinct_pairs(schema: ActionSchema, types: TypeHierarchy) -> list[tuple[str, str]]:
    """Parameter pairs (names without '?') that must be bound to different objects: those whose
    types overlap. Disjoint types can never be bound to the same object anyway."""
    out: list[tuple[str, str]] = []
    for p, q in combinations(schema.parameters, 2):
        if types.is_a(p.type, q.type) or types.is_a(q.type, p.type):
            out.append((p.name, q.name))
    return out


def _atom(a: Atom) -> str:
    return "(" + " ".join([a.predicate.lower()] + [x.lower() for x in a.args]) + ")"


def _lit(lit: Literal) -> str:
    return _atom(lit.atom) if lit.positive else f"(not {_atom(lit.atom)})"


def _conj(parts: list[str], indent: str) -> str:
    if not parts:
        return "(and)"
    if len(parts) == 1:
        return parts[0]
    return "(and " + f"\n{indent}     ".join(parts) + ")"


def _uses_negation(domain: Domain, goals: Iterable[Literal] = ()) -> bool:
    return any(not l.positive for a in domain.actions for l in a.preconditions) or any(not g.positive for g in goals)


def _types_block(types: TypeHierarchy, names: Mapping[str, str]) -> str:
    by_parent: dict[str, list[str]] = {}
    for t, p in types.parents.items():
        by_parent.setdefault(names[p] if p is not None else PDDL_ROOT, []).append(names[t])
    groups = [
        " ".join(sorted(kids)) + f" - {parent}" for parent, kids in sorted(by_parent.items()) if parent != PDDL_ROOT
    ]
    groups.append(" ".join(sorted(by_parent.get(PDDL_ROOT, []))) + f" - {PDDL_ROOT}")
    return "\n    ".join(groups)


def _check_unique(names: Iterable[str], what: str) -> None:
    seen: dict[str, str] = {}
    for n in names:
        if n.lower() in seen and seen[n.lower()] != n:
            raise WorldError(
                f"{what}: {seen[n.lower()]!r} and {n!r} differ only in upper/lower case; "
                "planners treat them as the same name, rename one"
            )
        seen[n.lower()] = n


def write_domain(domain: Domain, negative: bool | None = None) -> str:
    """The PDDL domain text. ``negative`` forces ``:negative-preconditions`` (needed when only
    the problem's goals are negative); by default it is added when an action uses negation."""
    domain.validate()
    names = pddl_type_names(domain.types)
    _check_unique(domain.types.parents, "types")
    _check_unique(domain.predicates, "predicates")
    need_neg = _uses_negation(domain) if negative is None else negative
    pairs = {a.name: distinct_pairs(a, domain.types) for a in domain.actions}
    req = (
        [":strips", ":typing"]
        + ([":negative-preconditions"] if need_neg else [])
        + ([":equality"] if any(pairs.values()) else [])
    )
    preds = []
    for sig in domain.predicates.values():
        args = " ".join(f"?a{i + 1} - {names[t]}" for i, t in enumerate(sig.arg_types))
        preds.append(f"({sig.name.lower()}{' ' + args if args else ''})")
    out = [
        f"(define (domain {domain.name.lower()})",
        f"  (:requirements {' '.join(req)})",
        f"  (:types {_types_block(domain.types, names)})",
        "  (:predicates " + "\n    ".join(preds) + ")",
    ]
    for a in domain.actions:
        _check_unique([p.name for p in a.parameters], f"{a.name} parameters")
        params = " ".join(f"?{p.name.lower()} - {names[p.type]}" for p in a.parameters)
        pre = [_lit(l) for l in sorted(a.preconditions)]
        pre += [f"(not (= ?{p.lower()} ?{q.lower()}))" for p, q in pairs[a.name]]
        eff = [f"(not {_atom(d)})" for d in sorted(a.del_effects - a.add_effects)]
        eff += [_atom(x) for x in sorted(a.add_effects)]
        out += [
            f"  (:action {a.name.lower()}",
            f"    :parameters ({params})",
            f"    :precondition {_conj(pre, '    ')}",
            f"    :effect {_conj(eff, '    ')})",
        ]
    return "\n".join(out) + ")\n"


def write_problem(problem: Problem, domain: Domain) -> str:
    """The PDDL problem text (closed world: only true atoms in ``:init``)."""
    problem.validate(domain)
    names = pddl_type_names(domain.types)
    _check_unique(problem.init.objects, "objects")
    by_type: dict[str, list[str]] = {}
    for o, t in sorted(problem.init.objects.items()):
        by_type.setdefault(names[t], []).append(o.lower())
    objs = "\n    ".join(" ".join(v) + f" - {k}" for k, v in sorted(by_type.items()))
    init = "\n    ".join(_atom(a) for a in sorted(problem.init.atoms))
    goal = _conj([_lit(g) for g in sorted(problem.goals)], "  ")
    return (
        f"(define (problem {problem.name.lower()})\n  (:domain {domain.name.lower()})\n"
        f"  (:objects {objs})\n  (:init {init})\n  (:goal {goal}))\n"
    )


@dataclass(frozen=True)
class PddlTask:
    """Domain and problem text plus the way back from PDDL names to ours."""

    domain_text: str
    problem_text: str
    actions: Mapping[str, str] = field(default_factory=dict)  # lower-case → our name
    objects: Mapping[str, str] = field(default_factory=dict)


def to_pddl(domain: Domain, problem: Problem) -> PddlTask:
    """Both texts for one planning call (negative goals switch on negative preconditions)."""
    neg = _uses_negation(domain, problem.goals)
    return PddlTask(
        write_domain(domain, negative=neg),
        write_problem(problem, domain),
        {a.name.lower(): a.name for a in domain.actions},
        {o.lower(): o for o in problem.init.objects},
    )
