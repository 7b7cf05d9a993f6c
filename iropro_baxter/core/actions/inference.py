"""Infer an action's PDDL schema from the world before (O1) and after (O2) one demonstration.

iRoPro (reference §B.6) kept only the literals that changed and generated *add* effects only: its
delete-effect helper built the literals and never stored them, and ``clear(from)`` was never
produced, so users hand-added ``clear`` literals. Here:

* preconditions = O1 − O2, plus the implied ones: the moved object must be clear and the
  destination must be clear (unless O1 shows something on them);
* add effects = O2 − O1, plus ``clear(from)`` for the place the object left;
* delete effects = O1 − O2, plus ``clear(to)``;
* parameters = the objects of pre ∪ eff and of every landmark the program refers to (landmark
  constants become parameters), typed by perception, with friendly names: ``obj``, ``from``,
  ``to`` for a single move, ``<type>N`` otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping, Optional

from ..names import check_name
from ..world import Atom, Literal, State, TypeHierarchy, WorldError
from .program import Program, TaughtAction
from .schema import ActionSchema, Parameter


class InferenceError(WorldError):
    """Nothing (or nothing consistent) can be inferred; the message says what to do."""


@dataclass(frozen=True)
class Move:
    """One object that changed support during the demonstration."""

    obj: str
    source: Optional[str]
    dest: Optional[str]


def _support(state: State, obj: str) -> Optional[str]:
    for a in state.atoms:
        if a.predicate == "on" and a.args[0] == obj:
            return a.args[1]
    return None


def _has_on_top(state: State, x: str) -> bool:
    return any(a.predicate == "on" and a.args[1] == x for a in state.atoms)


def moves(before: State, after: State) -> list[Move]:
    """Objects whose ``on`` support differs between the two states, sorted by name."""
    out = []
    for o in sorted(set(before.objects) | set(after.objects)):
        s, d = _support(before, o), _support(after, o)
        if s != d:
            out.append(Move(o, s, d))
    return out


def diff(before: State, after: State) -> tuple[set[Literal], set[Atom], set[Atom]]:
    """(preconditions, add effects, delete effects) over object names, implied ones included."""
    lost, gained = set(before.atoms - after.atoms), set(after.atoms - before.atoms)
    pre = {Literal(a) for a in lost}
    add, dele = set(gained), set(lost)
    for m in moves(before, after):
        if not _has_on_top(before, m.obj):
            pre.add(Literal(Atom("clear", (m.obj,))))  # you can only pick up what is clear
        if m.dest is not None:
            if not _has_on_top(before, m.dest):
                pre.add(Literal(Atom("clear", (m.dest,))))
            dele.add(Atom("clear", (m.dest,)))
            add.discard(Atom("clear", (m.dest,)))
        if m.source is not None and not any(a.predicate == "on" and a.args[1] == m.source for a in after.atoms):
            add.add(Atom("clear", (m.source,)))
    return pre, add, dele


def _order(
    pre: Iterable[Literal], add: Iterable[Atom], dele: Iterable[Atom], extra: Iterable[str], mv: list[Move]
) -> list[str]:
    """Parameters in a stable, readable order: moved object, from, to, then the rest."""
    order: list[str] = []

    def push(x: Optional[str]) -> None:
        if x is not None and x not in order:
            order.append(x)

    for m in mv:
        for x in (m.obj, m.source, m.dest):
            push(x)
    for atoms in (sorted(l.atom for l in pre), sorted(add), sorted(dele)):
        for a in atoms:
            for x in a.args:
                push(x)
    for x in extra:
        push(x)
    return order


def friendly_names(objects: list[str], types: Mapping[str, str], mv: list[Move]) -> dict[str, str]:
    """Object name → parameter name. A single move gets iRoPro's intended aliases obj/from/to."""
    names: dict[str, str] = {}
    if len(mv) == 1:
        m = mv[0]
        for obj, alias in ((m.obj, "obj"), (m.source, "from"), (m.dest, "to")):
            if obj is not None:
                names[obj] = alias
    counts: dict[str, int] = {}
    for o in objects:
        if o in names:
            continue
        t = types[o]
        while True:
            counts[t] = counts.get(t, 0) + 1
            cand = f"{t}{counts[t]}"
            if cand not in names.values():
                break
        names[o] = cand
    for n in names.values():
        check_name(n, "parameter name")
    return names


def infer_schema(
    name: str, before: State, after: State, types: TypeHierarchy, program: Optional[Program] = None
) -> tuple[ActionSchema, dict[str, str]]:
    """The schema of a demonstration, and the mapping object name → parameter name.

    Raises :class:`InferenceError` when the two states are identical (nothing was shown).
    """
    check_name(name, "action name")
    pre, add, dele = diff(before, after)
    if not add and not dele:
        raise InferenceError(
            "the world looks the same before and after the demonstration: no effect "
            "was detected. Check that the object really moved (at least 7 cm onto "
            "another position), or add the effects by hand"
        )
    mv = moves(before, after)
    refs = program.references() if program else []
    objtypes = {**after.objects, **before.objects}
    unknown = [r for r in refs if r not in objtypes]
    if unknown:
        raise InferenceError(
            f"the program refers to landmark(s) {unknown} that perception did not report; "
            "re-save those poses relative to a detected landmark or the robot base"
        )
    order = _order(pre, add, dele, refs, mv)
    for o in order:
        types.check(objtypes[o], f"type of {o}")
    alias = friendly_names(order, objtypes, mv)

    def v(a: Atom) -> Atom:
        return Atom(a.predicate, tuple("?" + alias[x] for x in a.args))

    schema = ActionSchema(
        name,
        tuple(Parameter(alias[o], objtypes[o]) for o in order),
        frozenset(Literal(v(l.atom), l.positive) for l in pre),
        frozenset(v(a) for a in add),
        frozenset(v(a) for a in dele),
    )
    return schema, alias


def infer_action(name: str, before: State, after: State, types: TypeHierarchy, program: Program) -> TaughtAction:
    """Schema plus the program with its landmark names turned into parameter names."""
    schema, alias = infer_schema(name, before, after, types, program)
    return TaughtAction(schema, program.rename_references(alias))
