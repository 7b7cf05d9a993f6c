"""Generalisation edits of a taught action, each one validated before it is accepted.

A demonstration shows one case (move *this BASE* from posA to posB); users generalise it by
changing a parameter's type up the hierarchy (BASE → OBJECT), adding or removing literals,
renaming and copying. Every edit returns a new :class:`TaughtAction` or raises
:class:`EditError` whose message says what is wrong and what to change. The rules include
iRoPro's (reference §A.2) with its wording, plus the checks iRoPro lacked (types against
predicate signatures, contradictory literals, add and delete of the same atom).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Iterable, Mapping, Optional, Sequence

from ..names import NameError_, check_name
from ..world import DEFAULT_PREDICATES, Atom, Literal, PredicateSig, TypeHierarchy, WorldError
from .program import TaughtAction
from .schema import ActionSchema, Parameter

WHERE = ("precondition", "effect")


class EditError(WorldError):
    """An edit was refused; the action is unchanged. The message says what to change."""


def _show(lit: Literal) -> str:
    return lit.english()


def check_literal_set(lits: Iterable[Literal], where: str, env: Mapping[str, str], types: TypeHierarchy) -> None:
    """iRoPro's rules (§A.2) over one set of literals (the preconditions, or the effects)."""
    lits = sorted(set(lits))
    pos = [l.atom for l in lits if l.positive]
    for a in pos:
        if a.predicate == "on":
            x, y = a.args
            if x in env and types.is_a(env[x], "position"):
                raise EditError(
                    f"A position can't be on something else: {x.lstrip('?')} is a position. "
                    f"Choose an object as the first element, or change the type of {x.lstrip('?')}"
                )
            if x == y:
                raise EditError(
                    f"An element can't be set on himself: {_show(Literal(a))}. Choose two different elements"
                )
    on = [a for a in pos if a.predicate == "on"]
    for i, a in enumerate(on):
        for b in on[i + 1 :]:
            if a.args[1] == b.args[1] and a.args[0] != b.args[0]:
                raise EditError(
                    f"You can't place two objects on one position, see : {_show(Literal(a))}, "
                    f"{_show(Literal(b))}. Remove one of them"
                )
            if a.args[0] == b.args[0] and a.args[1] != b.args[1]:
                raise EditError(
                    f"One object can't be on two positions, see : {_show(Literal(a))}, "
                    f"{_show(Literal(b))}. Remove one of them"
                )
    for c in (a for a in pos if a.predicate == "clear"):
        for a in on:
            if a.args[1] == c.args[0]:
                raise EditError(
                    "It is not possible to be clear and to have something on it at the same time, "
                    f"see : {_show(Literal(c))}, {_show(Literal(a))}. Remove one of them"
                )
    for l in lits:
        if l.positive and l.negate() in lits:
            raise EditError(
                f"'{_show(l)}' and '{_show(l.negate())}' are both {where}s and contradict each "
                "other. Remove one of them"
            )


def effect_literals(schema: ActionSchema) -> set[Literal]:
    """Effects as literals: add effects positive, delete effects negative."""
    return {Literal(a) for a in schema.add_effects} | {Literal(a, False) for a in schema.del_effects}


def validate_action(
    action: TaughtAction, types: TypeHierarchy, predicates: Mapping[str, PredicateSig] = DEFAULT_PREDICATES
) -> None:
    """Every rule over a whole action: the A.2 rules, then signatures, then program references."""
    s = action.schema
    env = {p.var: p.type for p in s.parameters}
    check_literal_set(s.preconditions, "precondition", env, types)
    check_literal_set(effect_literals(s), "effect", env, types)
    try:
        s.validate(types, predicates)
    except (WorldError, NameError_) as e:
        raise EditError(str(e)) from None
    names = {p.name for p in s.parameters}
    for r in action.program.references():
        if r not in names:
            raise EditError(
                f"the program moves relative to {r!r}, which is not a parameter; keep a parameter "
                f"named {r!r} or re-save that pose relative to one of {sorted(names)}"
            )
    try:
        action.program.validate()
    except ValueError as e:
        raise EditError(str(e)) from None


def _checked(new: TaughtAction, types: TypeHierarchy, predicates: Mapping[str, PredicateSig]) -> TaughtAction:
    validate_action(new, types, predicates)
    return new


def make_literal(
    predicate: str,
    args: Sequence[str],
    positive: bool,
    schema: ActionSchema,
    predicates: Mapping[str, PredicateSig] = DEFAULT_PREDICATES,
) -> Literal:
    """A literal over parameter names (with or without '?'), or EditError if incomplete/unknown."""
    sig = predicates.get(predicate)
    if sig is None:
        raise EditError(
            f"Complete your new predicate before adding it: {predicate!r} is not a predicate; "
            f"choose one of {sorted(predicates)}"
        )
    args = [a for a in args if a]
    if len(args) != sig.arity:
        raise EditError(
            f"Complete your new predicate before adding it: '{predicate}' needs {sig.arity} "
            f"element(s), {len(args)} given"
        )
    names = {p.name for p in schema.parameters}
    out = []
    for a in args:
        n = a.lstrip("?")
        if n not in names:
            raise EditError(
                f"{n!r} is not a parameter of {schema.name}; use one of {sorted(names)}{_naming_hint(names)}"
            )
        out.append("?" + n)
    return Literal(Atom(predicate, tuple(out)), positive)


def add_literal(
    action: TaughtAction,
    where: str,
    lit: Literal,
    types: TypeHierarchy,
    predicates: Mapping[str, PredicateSig] = DEFAULT_PREDICATES,
) -> TaughtAction:
    """Add a precondition, or an effect (positive → add effect, negative → delete effect)."""
    s = action.schema
    if where not in WHERE:
        raise EditError(f"where: {where!r}; use 'precondition' or 'effect'")
    if where == "precondition":
        if lit in s.preconditions:
            raise EditError(f"This precondition exists already: {_show(lit)}")
        s = replace(s, preconditions=s.preconditions | {lit})
    else:
        if lit in effect_literals(s):
            raise EditError(f"This effect exists already: {_show(lit)}")
        if lit.negate() in effect_literals(s):
            raise EditError(
                f"The effect '{_show(lit.negate())}' already says the opposite; remove it before adding '{_show(lit)}'"
            )
        s = (
            replace(s, add_effects=s.add_effects | {lit.atom})
            if lit.positive
            else replace(s, del_effects=s.del_effects | {lit.atom})
        )
    return _checked(replace(action, schema=s), types, predicates)


def remove_literal(
    action: TaughtAction,
    where: str,
    lit: Literal,
    types: TypeHierarchy,
    predicates: Mapping[str, PredicateSig] = DEFAULT_PREDICATES,
) -> TaughtAction:
    s = action.schema
    if where == "precondition":
        if lit not in s.preconditions:
            raise EditError(f"'{_show(lit)}' is not a precondition of {s.name}; nothing to remove")
        s = replace(s, preconditions=s.preconditions - {lit})
    elif where == "effect":
        if lit not in effect_literals(s):
            raise EditError(f"'{_show(lit)}' is not an effect of {s.name}; nothing to remove")
        s = (
            replace(s, add_effects=s.add_effects - {lit.atom})
            if lit.positive
            else replace(s, del_effects=s.del_effects - {lit.atom})
        )
    else:
        raise EditError(f"where: {where!r}; use 'precondition' or 'effect'")
    return _checked(replace(action, schema=s), types, predicates)


def _param(schema: ActionSchema, name: str) -> Parameter:
    for p in schema.parameters:
        if p.name.lower() == name.lstrip("?").lower():
            return p
    raise EditError(
        f"{name!r} is not a parameter of {schema.name}; use one of "
        f"{[p.name for p in schema.parameters]}{_naming_hint({p.name for p in schema.parameters})}"
    )


def _naming_hint(names: set[str]) -> str:
    """Why the parameters may not be the expected obj/from/to: said where a user meets it."""
    if "obj" in names:
        return ""
    return (
        " (no 'obj' parameter: inference could not tell which one object the demonstration moved, "
        "so it named every parameter after its type; was another object pushed, or the result not "
        "seen on its support? Demonstrate again, or use these names)"
    )


def change_type(
    action: TaughtAction,
    param: str,
    new_type: str,
    types: TypeHierarchy,
    predicates: Mapping[str, PredicateSig] = DEFAULT_PREDICATES,
) -> TaughtAction:
    """Generalise (or specialise) a parameter: e.g. BASE → OBJECT lets the action move any object."""
    p = _param(action.schema, param)
    if new_type not in types.parents:
        raise EditError(f"{new_type!r} is not a type; choose one of {sorted(types.parents)}")
    params = tuple(replace(q, type=new_type) if q == p else q for q in action.schema.parameters)
    new = replace(action, schema=replace(action.schema, parameters=params))
    try:
        return _checked(new, types, predicates)
    except EditError as e:
        raise EditError(f"{p.name} can't be a {new_type}: {e}") from None


def _rename_atom(a: Atom, old: str, new: str) -> Atom:
    return Atom(a.predicate, tuple("?" + new if x == "?" + old else x for x in a.args))


def rename_parameter(
    action: TaughtAction,
    old: str,
    new: str,
    types: TypeHierarchy,
    predicates: Mapping[str, PredicateSig] = DEFAULT_PREDICATES,
) -> TaughtAction:
    """Rename a parameter in the schema and in the program's landmark references."""
    p = _param(action.schema, old)
    try:
        check_name(new, "parameter name")
    except NameError_ as e:
        raise EditError(str(e)) from None
    if any(q.name.lower() == new.lower() and q != p for q in action.schema.parameters):
        raise EditError(f"{new} already exists. Please choose a different name.")
    s = action.schema
    s = replace(
        s,
        parameters=tuple(replace(q, name=new) if q == p else q for q in s.parameters),
        preconditions=frozenset(Literal(_rename_atom(l.atom, p.name, new), l.positive) for l in s.preconditions),
        add_effects=frozenset(_rename_atom(a, p.name, new) for a in s.add_effects),
        del_effects=frozenset(_rename_atom(a, p.name, new) for a in s.del_effects),
    )
    return _checked(TaughtAction(s, action.program.rename_references({p.name: new})), types, predicates)


def rename_action(action: TaughtAction, new: str, existing: Iterable[str]) -> TaughtAction:
    """Rename; ``existing`` are the other actions' names in the domain (compared case-insensitively)."""
    try:
        check_name(new, "action name")
    except NameError_ as e:
        raise EditError(str(e)) from None
    if new.lower() != action.name.lower() and new.lower() in {n.lower() for n in existing}:
        raise EditError(f"{new} already exists. Please choose a different name.")
    return replace(action, schema=replace(action.schema, name=new))


def copy_name(name: str, existing: Iterable[str]) -> str:
    """iRoPro's ``-copy`` suffix, numbered when that name is taken too."""
    taken = {n.lower() for n in existing}
    cand, k = f"{name}-copy", 2
    while cand.lower() in taken:
        cand, k = f"{name}-copy{k}", k + 1
    return check_name(cand[:48], "copy name")


def copy_action(action: TaughtAction, existing: Iterable[str], name: Optional[str] = None) -> TaughtAction:
    """A duplicate of the action and its program under a new name."""
    existing = list(existing)
    return rename_action(action, name or copy_name(action.name, existing), existing)
