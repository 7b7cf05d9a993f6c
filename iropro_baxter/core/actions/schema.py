"""The high-level half of an action: a STRIPS schema with typed parameters.

Literals in a schema use ``?name`` arguments (parameters). :meth:`ActionSchema.ground` binds them
to objects; :meth:`GroundAction.applicable` / :meth:`GroundAction.apply` give the STRIPS
semantics that plan validation, the step-by-step plan simulation and execution checks share:
delete effects first, then add effects (so an atom both deleted and added ends up true).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from ..names import check_name
from ..world import DEFAULT_PREDICATES, Atom, Literal, PredicateSig, State, TypeHierarchy, WorldError


@dataclass(frozen=True)
class Parameter:
    name: str  # without the leading '?'
    type: str

    @property
    def var(self) -> str:
        return "?" + self.name


@dataclass(frozen=True)
class ActionSchema:
    """name(parameters): preconditions → add effects, delete effects."""

    name: str
    parameters: tuple[Parameter, ...]
    preconditions: frozenset[Literal] = frozenset()
    add_effects: frozenset[Atom] = frozenset()
    del_effects: frozenset[Atom] = frozenset()

    def signature(self) -> str:
        """``name(TYPE, ...)`` as the GUI lists actions."""
        return f"{self.name}({', '.join(p.type.upper() for p in self.parameters)})"

    def validate(self, types: TypeHierarchy, predicates: Mapping[str, PredicateSig] = DEFAULT_PREDICATES) -> None:
        """Structural checks: names, parameter types, literal arity/types, variables bound."""
        check_name(self.name, "action name")
        seen: set[str] = set()
        for i, p in enumerate(self.parameters):
            check_name(p.name, f"parameters[{i}].name")
            types.check(p.type, f"parameters[{i}].type")
            if p.name.lower() in seen:
                raise WorldError(f"parameters[{i}]: {p.name!r} appears twice; give each parameter its own name")
            seen.add(p.name.lower())
        env = {p.var: p.type for p in self.parameters}
        from ..world import check_atom

        for where, atoms in (
            ("precondition", [l.atom for l in self.preconditions]),
            ("add effect", list(self.add_effects)),
            ("delete effect", list(self.del_effects)),
        ):
            for a in atoms:
                check_atom(a, env, types, predicates, f"{self.name} {where} {a}")

    def ground(self, binding: Mapping[str, str]) -> GroundAction:
        """Bind parameters (by name, without '?') to objects."""
        missing = [p.name for p in self.parameters if p.name not in binding]
        if missing:
            raise WorldError(f"{self.name}: no object given for parameter(s) {missing}")
        sub = {p.var: binding[p.name] for p in self.parameters}

        def g(a: Atom) -> Atom:
            return Atom(a.predicate, tuple(sub.get(x, x) for x in a.args))

        return GroundAction(
            self.name,
            tuple(binding[p.name] for p in self.parameters),
            frozenset(Literal(g(l.atom), l.positive) for l in self.preconditions),
            frozenset(g(a) for a in self.add_effects),
            frozenset(g(a) for a in self.del_effects),
        )


@dataclass(frozen=True)
class GroundAction:
    name: str
    args: tuple[str, ...]
    preconditions: frozenset[Literal]
    add_effects: frozenset[Atom]
    del_effects: frozenset[Atom]

    def __str__(self) -> str:
        return f"({' '.join((self.name,) + self.args)})"

    def unmet(self, state: State) -> list[Literal]:
        """Preconditions that do not hold in ``state`` (empty when applicable)."""
        return sorted(l for l in self.preconditions if not state.holds(l))

    def applicable(self, state: State) -> bool:
        return not self.unmet(state)

    def apply(self, state: State) -> State:
        return state.with_atoms((state.atoms - self.del_effects) | self.add_effects)
