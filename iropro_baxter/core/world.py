"""World state shared by perception, action inference, PDDL generation and execution.

A :class:`State` is the typed objects of a scene plus the ground atoms that hold (closed world:
what is not listed is false). Types form a tree (:class:`TypeHierarchy`; default iRoPro's
element > position, object > base | cube | roof). Predicates have typed signatures
(:data:`DEFAULT_PREDICATES`). Everything is immutable and hashable so states can be compared,
diffed (action inference) and used as planner search keys.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Iterable, Mapping

from .errors import IroproInputError
from .names import RESERVED, check_name, check_type_name

ROOT_TYPE = "element"
DEFAULT_TYPES: dict[str, str | None] = {
    "element": None,
    "position": "element",
    "object": "element",
    "base": "object",
    "cube": "object",
    "roof": "object",
}


class WorldError(IroproInputError, ValueError):
    """Invalid types, predicates, atoms or literals; the message names the field and the fix."""


@dataclass(frozen=True)
class TypeHierarchy:
    """A tree of types: ``parents[t]`` is t's parent, None for the root."""

    parents: Mapping[str, str | None] = field(default_factory=lambda: dict(DEFAULT_TYPES))

    def __post_init__(self) -> None:
        roots = [t for t, p in self.parents.items() if p is None]
        if len(roots) != 1:
            raise WorldError(f"types: need exactly one root type, got {roots}")
        for t, p in self.parents.items():
            check_type_name(t, f"types[{t!r}]")
            if p is not None and p not in self.parents:
                raise WorldError(
                    f"types[{t!r}]: parent {p!r} is not a type; add it or use one of {sorted(self.parents)}"
                )
        for start in self.parents:  # no cycles
            seen: set[str] = set()
            cur: str | None = start
            while cur is not None:
                if cur in seen:
                    raise WorldError(f"types: cycle through {cur!r}")
                seen.add(cur)
                cur = self.parents[cur]

    @property
    def root(self) -> str:
        return next(t for t, p in self.parents.items() if p is None)

    def ancestors(self, t: str) -> list[str]:
        """``t`` and every type above it, nearest first."""
        self.check(t, "type")
        out: list[str] = []
        cur: str | None = t
        while cur is not None:
            out.append(cur)
            cur = self.parents[cur]
        return out

    def is_a(self, t: str, ancestor: str) -> bool:
        return ancestor in self.ancestors(t)

    def children(self, t: str) -> list[str]:
        return sorted(c for c, p in self.parents.items() if p == t)

    def check(self, t: str, field_name: str) -> str:
        if t not in self.parents:
            raise WorldError(f"{field_name}: {t!r} is not a type; use one of {sorted(self.parents)}")
        return t


@dataclass(frozen=True)
class PredicateSig:
    """A predicate and the types of its arguments."""

    name: str
    arg_types: tuple[str, ...]

    @property
    def arity(self) -> int:
        return len(self.arg_types)


DEFAULT_PREDICATES: dict[str, PredicateSig] = {
    "clear": PredicateSig("clear", ("element",)),
    "on": PredicateSig("on", ("object", "element")),
    "stackable": PredicateSig("stackable", ("object", "element")),
    "flat": PredicateSig("flat", ("element",)),
    "thin": PredicateSig("thin", ("element",)),
}

#: Plain-language templates for each predicate (GUI and diagnosis).
ENGLISH: dict[str, tuple[str, str]] = {
    "clear": ("{0} is clear", "{0} is not clear"),
    "on": ("{0} is on {1}", "{0} is not on {1}"),
    "stackable": ("{0} can be stacked on {1}", "{0} cannot be stacked on {1}"),
    "flat": ("{0} is flat", "{0} is not flat"),
    "thin": ("{0} is thin", "{0} is not thin"),
}


@dataclass(frozen=True, order=True)
class Atom:
    """A predicate applied to arguments (object names, or ``?variables`` in action schemas)."""

    predicate: str
    args: tuple[str, ...]

    def __str__(self) -> str:
        return f"({' '.join((self.predicate,) + self.args)})"


@dataclass(frozen=True, order=True)
class Literal:
    """An atom or its negation."""

    atom: Atom
    positive: bool = True

    def negate(self) -> Literal:
        return Literal(self.atom, not self.positive)

    def __str__(self) -> str:
        return str(self.atom) if self.positive else f"(not {self.atom})"

    def english(self) -> str:
        pos, neg = ENGLISH.get(self.atom.predicate, ("{p}({a})", "not {p}({a})"))
        tmpl = pos if self.positive else neg
        args = [a.lstrip("?") for a in self.atom.args]
        return tmpl.format(*args, p=self.atom.predicate, a=", ".join(args))


#: A predicate name, and an argument (an object name or a ``?variable``), as a literal's text writes them.
_PREDICATE_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")
_ARGUMENT_RE = re.compile(r"^\??[A-Za-z][A-Za-z0-9_-]*$")


def _literal_words(tokens: list[str]) -> tuple[bool, list[str]] | None:
    """(positive, [predicate, args...]) of a tokenised literal, or None when it is malformed."""
    positive = True
    if tokens[:2] == ["(", "not"]:  # (not (p a b))
        if tokens[-1:] != [")"]:
            return None
        positive, tokens = False, tokens[2:-1]
        if tokens[:1] != ["("]:
            return None
    elif tokens[:1] == ["not"]:  # not p a b
        positive, tokens = False, tokens[1:]
    if tokens[:1] == ["("]:  # (p a b)
        if tokens[-1:] != [")"]:
            return None
        tokens = tokens[1:-1]
    if not tokens or "(" in tokens or ")" in tokens:
        return None
    return positive, tokens


def parse_literal(
    text: object, field_name: str = "literal", predicates: Mapping[str, PredicateSig] | None = None
) -> Literal:
    """The one reader of a literal written as text, for every place that takes one (scenario
    files, ROS goals, tests): ``on c2 c1``, ``not clear ?to``, or PDDL's ``(on c2 c1)`` and
    ``(not (clear ?to))``.

    Why one: three hand-written readers had three sets of rules and messages. Arguments are
    object names or ``?variables`` (checked as names). With ``predicates`` the predicate and its
    arity are checked too; argument *types* need the objects and are checked by
    :func:`check_atom`. Raises :class:`WorldError` (or :class:`~iropro_baxter.core.names.NameError_`
    for a bad argument name) whose message starts with ``field_name`` and says how to write it.
    """
    example = (
        "write 'PREDICATE ARG [ARG]' with 'not ' in front for a negation, e.g. 'on obj1 posA' or "
        "'not clear posB', or in PDDL: (on obj1 posA), (not (clear posB))"
    )
    if not isinstance(text, str):
        raise WorldError(f"{field_name}: write a condition as text, got {type(text).__name__}; {example}")
    parsed = _literal_words(text.replace("(", " ( ").replace(")", " ) ").split())
    if (
        parsed is None
        or not _PREDICATE_RE.match(parsed[1][0])
        or parsed[1][0].lower() in RESERVED
        or not all(_ARGUMENT_RE.match(a) for a in parsed[1][1:])
    ):
        raise WorldError(f"{field_name}: {text!r} is not a condition; {example}")
    positive, (predicate, *args) = parsed
    if predicates is not None:
        sig = predicates.get(predicate)
        if sig is None:
            raise WorldError(f"{field_name}: unknown predicate {predicate!r}; use one of {sorted(predicates)}")
        if len(args) != sig.arity:
            raise WorldError(f"{field_name}: {predicate} takes {sig.arity} argument(s), got {len(args)} in {text!r}")
    for i, a in enumerate(args):
        check_name(a[1:] if a.startswith("?") else a, f"{field_name} argument {i + 1}")
    return Literal(Atom(predicate, tuple(args)), positive)


@dataclass(frozen=True)
class State:
    """Typed objects and the atoms that hold. Closed world: absent atoms are false."""

    objects: Mapping[str, str]
    atoms: frozenset[Atom] = frozenset()

    def holds(self, lit: Literal) -> bool:
        return (lit.atom in self.atoms) == lit.positive

    def with_atoms(self, atoms: Iterable[Atom]) -> State:
        return State(dict(self.objects), frozenset(atoms))

    def of_type(self, t: str, types: TypeHierarchy) -> list[str]:
        return sorted(o for o, ot in self.objects.items() if types.is_a(ot, t))

    def literals(self) -> set[Literal]:
        return {Literal(a) for a in self.atoms}


def check_atom(
    atom: Atom,
    objects: Mapping[str, str],
    types: TypeHierarchy,
    predicates: Mapping[str, PredicateSig] = DEFAULT_PREDICATES,
    field_name: str = "atom",
) -> Atom:
    """Validate an atom over ``objects`` (name → type): known predicate, arity, argument types."""
    sig = predicates.get(atom.predicate)
    if sig is None:
        raise WorldError(f"{field_name}: unknown predicate {atom.predicate!r}; use one of {sorted(predicates)}")
    if len(atom.args) != sig.arity:
        raise WorldError(f"{field_name}: {atom.predicate} takes {sig.arity} argument(s), got {len(atom.args)}")
    for i, (arg, want) in enumerate(zip(atom.args, sig.arg_types)):
        if arg not in objects:
            raise WorldError(f"{field_name}: argument {i + 1} {arg!r} is not a known object; known: {sorted(objects)}")
        if not types.is_a(objects[arg], want):
            raise WorldError(
                f"{field_name}: {atom.predicate} needs argument {i + 1} to be a {want}, but {arg!r} is a {objects[arg]}"
            )
    return atom


@dataclass(frozen=True)
class Landmark:
    """A perceived object or a marked table position: its type, pose in ``base`` and box size.

    ``orientation`` is a quaternion xyzw (see :mod:`iropro_baxter.core.geometry`).
    """

    name: str
    type: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    dims: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Perceived:
    """One detection: the symbolic state and the landmarks it was computed from."""

    state: State
    landmarks: Mapping[str, Landmark]
    stamp: float = 0.0
