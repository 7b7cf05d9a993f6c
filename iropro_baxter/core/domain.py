"""A domain (types, predicates, actions) and a problem (objects, initial state, goals)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from .actions.schema import ActionSchema
from .names import check_name
from .world import DEFAULT_PREDICATES, Literal, PredicateSig, State, TypeHierarchy, WorldError, check_atom


@dataclass(frozen=True)
class Domain:
    name: str
    types: TypeHierarchy = field(default_factory=TypeHierarchy)
    predicates: Mapping[str, PredicateSig] = field(default_factory=lambda: dict(DEFAULT_PREDICATES))
    actions: tuple[ActionSchema, ...] = ()

    def action(self, name: str) -> ActionSchema:
        for a in self.actions:
            if a.name.lower() == name.lower():
                return a
        raise WorldError(f"domain {self.name!r} has no action {name!r}; actions: {[a.name for a in self.actions]}")

    def validate(self) -> None:
        check_name(self.name, "domain name")
        names = [a.name.lower() for a in self.actions]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise WorldError(f"domain {self.name!r}: action name(s) {dup} used twice; rename one")
        for a in self.actions:
            a.validate(self.types, self.predicates)


@dataclass(frozen=True)
class Problem:
    name: str
    init: State
    goals: frozenset[Literal]

    def validate(self, domain: Domain) -> None:
        check_name(self.name, "problem name")
        for o, t in self.init.objects.items():
            check_name(o, f"objects[{o!r}]")
            domain.types.check(t, f"objects[{o!r}].type")
        for a in self.init.atoms:
            check_atom(a, self.init.objects, domain.types, domain.predicates, f"initial state {a}")
        if not self.goals:
            raise WorldError("goals: the problem has no goal; add at least one goal condition")
        for g in self.goals:
            check_atom(g.atom, self.init.objects, domain.types, domain.predicates, f"goal {g}")
