"""PDDL text → Domain/Problem, for the STRIPS subset our planner serves.

Why: clients of the jsk ``pddl_planner`` action (iRoPro among them) send PDDL fragments, and
every plan we return is validated and diagnosed on our structures, not on text. The subset is
what iRoPro generates: typing, conjunctions of literals, negative preconditions and
``(not (= ?a ?b))``. Anything else is refused with a message naming the construct. Negative
literals in ``:init`` (iRoPro writes ``(not(clear posA))``) are dropped: the state is closed-world.

Types: the iRoPro hierarchy may arrive literally (``object - element``); then ``object`` is the
user's type, and top-level types hang under a single root (``element``). Otherwise PDDL's own
root ``object`` becomes the root of our hierarchy.
"""

from __future__ import annotations

import re
from typing import Union

from ..actions.schema import ActionSchema, Parameter
from ..domain import Domain, Problem
from ..errors import IroproInputError
from ..names import NameError_, check_name, check_type_name
from ..world import Atom, Literal, PredicateSig, State, TypeHierarchy, WorldError

SExpr = Union[str, list["SExpr"]]
UNSUPPORTED = {"or", "imply", "exists", "forall", "when", "either", "increase", "decrease"}
#: Deepest parenthesis nesting read. iRoPro's PDDL is at most 6 deep ``(define (:action :effect
#: (and (not (on ...))))``; the reader's formula walk recurses, so 5,000 nested ``(not`` raised
#: RecursionError instead of an answer.
MAX_DEPTH = 64


class PddlReadError(IroproInputError, ValueError):
    """The PDDL text is malformed or outside the supported subset; the message says where."""


def _show(x: SExpr, limit: int = 80) -> str:
    """A piece of the parsed text for a message: as PDDL, on one line, cut short."""
    if isinstance(x, str):
        text = x
    else:
        text = "(" + " ".join(_show(y, limit) for y in x[:12]) + (" ..." if len(x) > 12 else "") + ")"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def parse_sexpr(text: str) -> SExpr:
    """One S-expression (comments stripped). Raises on unbalanced parentheses and on nesting
    deeper than :data:`MAX_DEPTH`, so that nothing after this recurses without bound."""
    if not isinstance(text, str):
        raise PddlReadError(f"expected PDDL text, got {type(text).__name__}")
    tokens = re.findall(r"\(|\)|[^\s()]+", re.sub(r";[^\n]*", "", text))
    stack: list[list[SExpr]] = [[]]
    for tok in tokens:
        if tok == "(":
            if len(stack) > MAX_DEPTH:
                raise PddlReadError(
                    f"parentheses nested more than {MAX_DEPTH} deep; write formulas at most "
                    f"{MAX_DEPTH} levels deep (iRoPro's PDDL needs 6)"
                )
            stack.append([])
        elif tok == ")":
            if len(stack) == 1:
                raise PddlReadError("unbalanced ')'")
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(tok)
    if len(stack) != 1:
        raise PddlReadError(f"{len(stack) - 1} unclosed '('")
    if len(stack[0]) != 1 or not isinstance(stack[0][0], list):
        raise PddlReadError("expected exactly one (define ...) form")
    return stack[0][0]


def typed_list(items: list[SExpr], default: str = "object") -> list[tuple[str, str]]:
    """``a b - t c`` → [(a, t), (b, t), (c, default)]."""
    out: list[tuple[str, str]] = []
    pending: list[str] = []
    i = 0
    while i < len(items):
        x = items[i]
        if not isinstance(x, str):
            raise PddlReadError(f"unexpected list {_show(x)} in a typed list (only single types are supported)")
        if x == "-":
            if i + 1 >= len(items) or not isinstance(items[i + 1], str):
                raise PddlReadError("'-' must be followed by a type name")
            out += [(p, str(items[i + 1]).lower()) for p in pending]
            pending = []
            i += 2
            continue
        pending.append(x)
        i += 1
    return out + [(p, default) for p in pending]


def _sections(form: list[SExpr], kind: str) -> tuple[str, dict[str, list[SExpr]], list[list[SExpr]]]:
    if (
        not form
        or form[0] != "define"
        or len(form) < 2
        or not isinstance(form[1], list)
        or len(form[1]) != 2
        or str(form[1][0]).lower() != kind
    ):
        raise PddlReadError(f"expected (define ({kind} NAME) ...)")
    secs: dict[str, list[SExpr]] = {}
    actions: list[list[SExpr]] = []
    for s in form[2:]:
        if not isinstance(s, list) or not s or not isinstance(s[0], str) or not s[0].startswith(":"):
            raise PddlReadError(f"unexpected {_show(s)} in the {kind}")
        key = s[0].lower()
        if key == ":action":
            actions.append(s)
        elif key in (":durative-action", ":derived", ":functions"):
            raise PddlReadError(f"{key} is not supported (STRIPS with typing only)")
        else:
            secs[key] = s[1:]
    return str(form[1][1]), secs, actions


def _hierarchy(decls: list[tuple[str, str]], used: set[str]) -> TypeHierarchy:
    parents: dict[str, str | None] = {}
    for t, p in decls:
        parents[t] = None if p == t else p  # jsk joins "element" "position - element": element - element
    user_object = "object" in parents  # the iRoPro literal hierarchy
    for t in list(parents):
        parent = parents[t]
        if parent == "object" and (not user_object or t in _ancestors(parents, "object")):
            parents[t] = None
        elif parent is not None and parent not in parents:
            parents[parent] = None
    for t in used:
        parents.setdefault(t, None)
    tops = [t for t, p in parents.items() if p is None]
    if len(tops) > 1:
        if user_object:
            raise PddlReadError(f"types: several top-level types {tops}; declare one root type")
        for t in tops:
            parents[t] = "object"
        parents["object"] = None
    if not parents:
        parents["object"] = None
    try:
        return TypeHierarchy(parents)
    except (WorldError, NameError_) as e:
        raise PddlReadError(str(e)) from e


def _ancestors(parents: dict[str, str | None], t: str) -> set[str]:
    out: set[str] = set()
    cur = parents.get(t)
    while cur is not None and cur not in out:
        out.add(cur)
        cur = parents.get(cur)
    return out


def _literals(f: SExpr, where: str, allow_eq: bool) -> list[Literal]:
    if f == [] or f == ["and"]:
        return []
    if not isinstance(f, list) or not f:
        raise PddlReadError(f"{where}: expected a literal or (and ...), got {_show(f)}")
    head = str(f[0]).lower()
    if head == "and":
        return [l for g in f[1:] for l in _literals(g, where, allow_eq)]
    if head in UNSUPPORTED:
        raise PddlReadError(f"{where}: '{head}' is not supported; use a conjunction of literals")
    if head == "not":
        if len(f) != 2:
            raise PddlReadError(f"{where}: (not ...) takes one literal")
        inner = _literals(f[1], where, allow_eq)
        if len(inner) != 1:
            raise PddlReadError(f"{where}: (not ...) of a conjunction is not supported")
        return [inner[0].negate()]
    if not all(isinstance(x, str) for x in f):
        raise PddlReadError(f"{where}: nested formula {_show(f)} is not supported")
    if head == "=" and not allow_eq:
        raise PddlReadError(f"{where}: equality is only supported in action preconditions")
    args = tuple(str(x).lower() if str(x).startswith("?") else str(x) for x in f[1:])
    return [Literal(Atom(head, args))]


def read_domain(text: str) -> Domain:
    """Parse a domain. ``(not (= ?a ?b))`` is accepted and dropped: the writer re-adds it for
    every pair of overlapping parameter types, and validation checks it."""
    name, secs, actions = _sections(_as_list(parse_sexpr(text)), "domain")
    if secs.get(":constants"):
        raise PddlReadError(":constants are not supported; declare them as problem objects")
    used: set[str] = set()
    raw_preds: list[tuple[str, list[tuple[str, str]]]] = []
    for p in secs.get(":predicates", []):
        if not isinstance(p, list) or not p or not isinstance(p[0], str):
            raise PddlReadError(f"predicates: bad declaration {_show(p)}")
        args = typed_list(p[1:])
        used |= {t for _, t in args}
        raw_preds.append((p[0].lower(), args))
    raw_actions = [_raw_action(a) for a in actions]
    for _, params, _, _ in raw_actions:
        used |= {t for _, t in params}
    types = _hierarchy(typed_list(secs.get(":types", [])), used)
    preds = {n: PredicateSig(n, tuple(t for _, t in args)) for n, args in raw_preds}
    try:
        schemas = tuple(_schema(*r) for r in raw_actions)
        dom = Domain(check_name(name, "domain name"), types, preds, schemas)
        dom.validate()
    except (WorldError, NameError_) as e:
        raise PddlReadError(str(e)) from e
    return dom


def _as_list(x: SExpr) -> list[SExpr]:
    assert isinstance(x, list)
    return x


def _raw_action(a: list[SExpr]) -> tuple[str, list[tuple[str, str]], SExpr, SExpr]:
    if len(a) < 2 or not isinstance(a[1], str):
        raise PddlReadError("(:action NAME ...) needs a name")
    keys = {str(a[i]).lower(): a[i + 1] for i in range(2, len(a) - 1, 2)}
    params = keys.get(":parameters", [])
    if not isinstance(params, list):
        raise PddlReadError(f"action {a[1]}: :parameters must be a list")
    return (
        a[1],
        [(v.lstrip("?").lower(), t) for v, t in typed_list(params)],
        keys.get(":precondition", []),
        keys.get(":effect", []),
    )


def _schema(name: str, params: list[tuple[str, str]], pre: SExpr, eff: SExpr) -> ActionSchema:
    pres = [l for l in _literals(pre, f"{name} precondition", True) if l.atom.predicate != "="]
    if any(l.atom.predicate == "=" for l in _literals(pre, name, True) if l.positive):
        raise PddlReadError(f"{name} precondition: (= ?a ?b) is not supported; use one parameter")
    effs = _literals(eff, f"{name} effect", False)
    return ActionSchema(
        name,
        tuple(Parameter(v, t) for v, t in params),
        frozenset(pres),
        frozenset(l.atom for l in effs if l.positive),
        frozenset(l.atom for l in effs if not l.positive),
    )


def read_problem(text: str, domain: Domain) -> Problem:
    """Parse a problem against ``domain`` (objects typed by the domain's hierarchy)."""
    name, secs, _ = _sections(_as_list(parse_sexpr(text)), "problem")
    objects: dict[str, str] = {}
    for o, t in typed_list(secs.get(":objects", [])):
        objects[o] = "object" if t == "object" and "object" not in domain.types.parents else t
        if objects[o] == "object" and "object" not in domain.types.parents:
            objects[o] = domain.types.root
    canon = {o.lower(): o for o in objects}

    def fix(l: Literal) -> Literal:
        return Literal(Atom(l.atom.predicate, tuple(canon.get(a.lower(), a) for a in l.atom.args)), l.positive)

    atoms = [fix(l).atom for l in _literals(["and", *secs.get(":init", [])], "init", False) if l.positive]
    goal = secs.get(":goal", [])
    goals = [fix(l) for l in _literals(goal[0] if goal else [], "goal", False)]
    try:
        for o, t in objects.items():
            check_name(o, f"objects[{o!r}]")
            check_type_name(t, f"objects[{o!r}].type")
        prob = Problem(check_name(name, "problem name"), State(objects, frozenset(atoms)), frozenset(goals))
        prob.validate(domain)
    except (WorldError, NameError_) as e:
        raise PddlReadError(str(e)) from e
    return prob
