"""Why there is no plan, in plain English, with one-click fixes as data.

Why: iRoPro's debug menu was two static sentences; users taught actions by demonstration and
often missed a precondition or picked a too-narrow parameter type. Relaxed reachability (ignore
delete effects, ground every action over the scene's objects) tells which goal literals no
sequence of actions can make true; for each, we look at the actions that could add it and say
what blocks them: a parameter type that excludes the object, or a precondition that never holds
(a fact no action makes true, such as ``stackable``). Findings carry :class:`Fix` records the
GUI can apply.

Reach facts (:mod:`.reach_task`: a parameter binding the action's arm cannot execute is ruled out
by a static precondition of the generated task) are worded as what they mean, "posC is out of
reach of the right arm: move-suction cannot put anything there", never as a precondition to
remove: the user did not write them, and no click can bring a position into reach.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from itertools import product
from typing import Any, Iterable, Mapping, Sequence

from ..actions.schema import ActionSchema, GroundAction
from ..baxter import SIDES
from ..domain import Domain, Problem
from ..pddl.writer import distinct_pairs
from ..world import Atom, Literal, State, TypeHierarchy
from .reach import PICK, PUT, TAKE, ReachPredicate
from .validate import PlanCheck, physical_problems

MAX_GROUNDINGS = 200_000


class FixKind(StrEnum):
    """What a :class:`Fix` changes (the values are the ``kind`` words of ``diagnosis_json``)."""

    ADD_PRECONDITION = "add_precondition"  # add ``literal`` to the preconditions of ``action``
    REMOVE_PRECONDITION = "remove_precondition"  # remove ``literal`` from the preconditions of ``action``
    CHANGE_PARAMETER_TYPE = "change_parameter_type"  # ``parameter`` of ``action`` becomes ``new_type``
    ADD_FACT = "add_fact"  # add ``literal``'s atom to the initial state
    REMOVE_GOAL = "remove_goal"  # remove ``literal`` from the goals (no literal: the user picks one)
    TEACH_ACTION = "teach_action"  # a new demonstration is needed (no one-click change)


class FindingCode(StrEnum):
    """What a :class:`Finding` reports (the ``code`` words of ``diagnosis_json``)."""

    GOAL_CONTRADICTION = "goal_contradiction"  # a goal and its negation
    GOAL_IMPOSSIBLE = "goal_impossible"  # the goal scene is physically impossible
    UNREACHABLE_GOAL = "unreachable_goal"  # no action sequence makes a goal literal true
    NO_ACHIEVER = "no_achiever"  # no action has the goal's predicate in its effects
    STATIC_FALSE = "static_false"  # the goal needs a fact no action changes
    TYPE_MISMATCH = "type_mismatch"  # an achiever's parameter type excludes the goal's object
    BLOCKED_PRECONDITION = "blocked_precondition"  # an achiever needs something that never holds
    ACTION_UNUSABLE = "action_unusable"  # an action whose preconditions never hold
    OBJECT_NOT_ADMITTED = "object_not_admitted"  # no action parameter takes an object (or the scene's objects)
    GOALS_CONFLICT = "goals_conflict"  # each goal is reachable alone, not all together
    INVALID_PLAN = "invalid_plan"  # the planner's plan failed validation
    MISSING_PRECONDITION = "missing_precondition"  # an action lacks the precondition that would prevent that
    OUT_OF_REACH = "out_of_reach"  # a binding the action's arm cannot reach (ruled out before planning)


#: The codes that explain an unsolvable task by themselves (else :attr:`FindingCode.GOALS_CONFLICT` is added).
_EXPLAINING = frozenset(
    {
        FindingCode.UNREACHABLE_GOAL,
        FindingCode.NO_ACHIEVER,
        FindingCode.STATIC_FALSE,
        FindingCode.TYPE_MISMATCH,
        FindingCode.BLOCKED_PRECONDITION,
        FindingCode.GOAL_CONTRADICTION,
        FindingCode.GOAL_IMPOSSIBLE,
        FindingCode.OUT_OF_REACH,
    }
)


@dataclass(frozen=True)
class Fix:
    """A concrete change the GUI can offer as one click (see :class:`FixKind` for which fields
    each kind uses). ``literal`` is the condition itself, e.g. ``Literal(Atom("clear", ("?to",)))``:
    over the action's ``?parameters`` for a precondition fix, over object names for a fact or a goal."""

    kind: FixKind
    text: str
    action: str | None = None
    literal: Literal | None = None
    parameter: str | None = None
    new_type: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready, as ``diagnosis_json`` has it: the literal as PDDL text, e.g. ``"(clear ?to)"``."""
        return {
            "kind": self.kind,
            "text": self.text,
            "action": self.action,
            "literal": None if self.literal is None else str(self.literal),
            "parameter": self.parameter,
            "new_type": self.new_type,
        }


@dataclass(frozen=True)
class Finding:
    code: FindingCode
    text: str
    fixes: tuple[Fix, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {"code": self.code, "text": self.text, "fixes": [x.to_dict() for x in self.fixes]}


@dataclass(frozen=True)
class Diagnosis:
    summary: str
    findings: tuple[Finding, ...] = field(default_factory=tuple)

    def english(self) -> str:
        lines = [self.summary] + [
            f"- {f.text}" + "".join(f"\n    fix: {x.text}" for x in f.fixes) for f in self.findings
        ]
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``{"summary", "findings": [{"code", "text", "fixes": [...]}]}`` (str-valued enums)."""
        return {"summary": self.summary, "findings": [f.to_dict() for f in self.findings]}

    def codes(self) -> list[FindingCode]:
        return [f.code for f in self.findings]


def _bindings(
    schema: ActionSchema, objects: dict[str, str], types: TypeHierarchy, fixed: dict[str, str] | None = None
) -> Iterable[dict[str, str]]:
    fixed = fixed or {}
    pools = [
        [fixed[p.name]] if p.name in fixed else [o for o, t in objects.items() if types.is_a(t, p.type)]
        for p in schema.parameters
    ]
    pairs = distinct_pairs(schema, types)
    for combo in product(*pools):
        b = {p.name: o for p, o in zip(schema.parameters, combo)}
        if all(b[p] != b[q] for p, q in pairs):
            yield b


def ground_all(domain: Domain, state: State) -> list[GroundAction] | None:
    """Every type-correct grounding (None when there are too many to enumerate)."""
    out: list[GroundAction] = []
    objs = dict(state.objects)
    for a in domain.actions:
        for b in _bindings(a, objs, domain.types):
            out.append(a.ground(b))
            if len(out) > MAX_GROUNDINGS:
                return None
    return out


def relaxed_reachable(actions: list[GroundAction], init: State) -> tuple[set[Atom], set[Atom]]:
    """(atoms that can become true, atoms that can become false), ignoring interactions."""
    true = set(init.atoms)
    falsifiable: set[Atom] = set()
    fired = [False] * len(actions)
    changed = True
    while changed:
        changed = False
        for i, g in enumerate(actions):
            if fired[i]:
                continue
            if all(
                (l.atom in true) if l.positive else (l.atom not in init.atoms or l.atom in falsifiable)
                for l in g.preconditions
            ):
                fired[i] = changed = True
                true |= g.add_effects
                falsifiable |= g.del_effects
    return true, falsifiable


def _lca(types: TypeHierarchy, a: str, b: str) -> str:
    anc = types.ancestors(b)
    return next(t for t in types.ancestors(a) if t in anc)


def goal_problems(domain: Domain, problem: Problem) -> list[Finding]:
    """Goals that contradict each other or describe an impossible scene (found without search)."""
    out: list[Finding] = []
    pos = {g.atom for g in problem.goals if g.positive}
    for g in sorted(problem.goals):
        if not g.positive and g.atom in pos:
            out.append(
                Finding(
                    FindingCode.GOAL_CONTRADICTION,
                    f"the goal asks for both '{g.negate().english()}' and '{g.english()}'",
                    (Fix(FixKind.REMOVE_GOAL, f"remove the goal '{g.english()}'", literal=g),),
                )
            )
    for p in physical_problems(State(problem.init.objects, frozenset(pos))):
        out.append(
            Finding(
                FindingCode.GOAL_IMPOSSIBLE,
                f"the goal is physically impossible: {p}",
                (Fix(FixKind.REMOVE_GOAL, "remove one of the goals that causes this"),),
            )
        )
    return out


def diagnose(domain: Domain, problem: Problem) -> Diagnosis:
    """Explain why ``problem`` has no plan (or looks odd)."""
    findings = goal_problems(domain, problem)
    actions = ground_all(domain, problem.init)
    if actions is None:
        return Diagnosis("The problem is too large to analyse in detail.", tuple(findings))
    true, falsifiable = relaxed_reachable(actions, problem.init)
    static = {
        p
        for p in domain.predicates
        if not any(x.predicate == p for a in domain.actions for x in a.add_effects | a.del_effects)
    }
    for g in sorted(problem.goals):
        if g.positive and g.atom not in true:
            findings += _why_not_true(domain, problem, g.atom, true, static)
        elif not g.positive and g.atom in problem.init.atoms and g.atom not in falsifiable:
            findings.append(
                Finding(
                    FindingCode.UNREACHABLE_GOAL,
                    f"'{g.negate().english()}' holds at the start and no action makes it false",
                    (Fix(FixKind.REMOVE_GOAL, f"remove the goal '{g.english()}'", literal=g),),
                )
            )
    findings += _unusable_actions(domain, problem, actions, true, falsifiable)
    findings += _objects_not_admitted(domain, problem)
    out_of_reach = _out_of_reach(domain, problem, findings)
    if not any(f.code in _EXPLAINING for f in findings):
        findings.append(
            Finding(
                FindingCode.GOALS_CONFLICT,
                "each goal can be reached on its own, but not all of them "
                "together (e.g. they need the same free position, or an object is in the way "
                "and no action can move it)"
                + ("; some places are out of the arm's reach (below), which may be why" if out_of_reach else ""),
                (),
            )
        )
    return Diagnosis("No plan exists for this goal. Why:", tuple(_dedup(findings + out_of_reach)))


def _join(names: list[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def reach_text(sig: ReachPredicate, names: list[str] | None, types: TypeHierarchy, objects: Mapping[str, str]) -> str:
    """Reach facts that do not hold, in plain words: ``names`` (objects or positions of the
    problem; None: every candidate of the parameter) are out of reach of the action's arm, e.g.
    "posC is out of reach of the right arm: move-suction cannot put anything there"."""
    arm = f"the {sig.arm} arm" if sig.arm else "the arm"
    if not names:
        t = sig.arg_types[0].upper() if sig.arg_types else "thing"
        return f"{sig.action} can use no {t} as ?{sig.parameter}: every one is out of reach of {arm}" + (
            f" ({', '.join(sig.unreachable)})" if sig.unreachable else ""
        )
    one = len(names) == 1
    who, be, it = _join(names), "is" if one else "are", "it" if one else "them"
    places = all(n in objects and "position" in types.parents and types.is_a(objects[n], "position") for n in names)
    if sig.role == PICK:
        return f"{who} {be} out of reach of {arm} where {it} {be} now: {sig.action} cannot pick {it} up"
    if sig.role == PUT:
        what = "cannot put anything " + ("there" if places else f"on {it}")
    elif sig.role == TAKE:
        what = "cannot take anything " + ("from there" if places else f"off {it}")
    else:
        what = f"cannot use {it} as ?{sig.parameter}"
    return f"{who} {be} out of reach of {arm}: {sig.action} {what}"


def _reach_finding(
    sig: ReachPredicate, names: list[str] | None, types: TypeHierarchy, objects: Mapping[str, str], fix: bool = True
) -> Finding:
    other = [s for s in SIDES if s != sig.arm]
    fixes = (
        (Fix(FixKind.TEACH_ACTION, f"teach a similar action with the {other[0]} arm"),)
        if fix and len(other) == 1
        else ()
    )
    return Finding(FindingCode.OUT_OF_REACH, reach_text(sig, names, types, objects), fixes)


def _out_of_reach(domain: Domain, problem: Problem, said: list[Finding]) -> list[Finding]:
    """The bindings of the problem that reach facts rule out and ``said`` does not mention yet,
    one finding per action parameter (context for an unsolvable task)."""
    out = []
    objs, texts = problem.init.objects, {f.text for f in said}
    for sig in domain.predicates.values():
        if not isinstance(sig, ReachPredicate) or reach_text(sig, None, domain.types, objs) in texts:
            continue
        names = [o for o in sig.unreachable if o in objs and reach_text(sig, [o], domain.types, objs) not in texts]
        if names:
            out.append(_reach_finding(sig, names, domain.types, objs, fix=False))
    return out


def _dedup(fs: list[Finding]) -> list[Finding]:
    seen: set[str] = set()
    out = []
    for f in fs:
        if f.text not in seen:
            seen.add(f.text)
            out.append(f)
    return out


def _why_not_true(domain: Domain, problem: Problem, goal: Atom, true: set[Atom], static: set[str]) -> list[Finding]:
    lit = Literal(goal)
    objs, types = problem.init.objects, domain.types
    head = Finding(FindingCode.UNREACHABLE_GOAL, f"no sequence of actions can make '{lit.english()}' true")
    if goal.predicate in static:
        return [
            head,
            Finding(
                FindingCode.STATIC_FALSE,
                f"'{lit.english()}' is not true at the start, and no action "
                f"changes '{goal.predicate}' (it describes the objects, it is not something the robot "
                "does)",
                (
                    Fix(FixKind.ADD_FACT, f"add the fact {goal} if it should hold", literal=lit),
                    Fix(FixKind.REMOVE_GOAL, f"remove the goal '{lit.english()}'", literal=lit),
                ),
            ),
        ]
    out = [head]
    achievers = [(a, e) for a in domain.actions for e in a.add_effects if e.predicate == goal.predicate]
    if not achievers:
        return out + [
            Finding(
                FindingCode.NO_ACHIEVER,
                f"no taught action has '{goal.predicate}' in its effects",
                (Fix(FixKind.TEACH_ACTION, f"teach an action whose effect is '{lit.english()}'"),),
            )
        ]
    for a, e in achievers:
        fixed = {v.lstrip("?"): o for v, o in zip(e.args, goal.args)}
        params = {p.name: p for p in a.parameters}
        bad_type = [(params[n], o) for n, o in fixed.items() if n in params and not types.is_a(objs[o], params[n].type)]
        for p, o in bad_type:
            new = _lca(types, p.type, objs[o])
            out.append(
                Finding(
                    FindingCode.TYPE_MISMATCH,
                    f"{a.name} could make '{lit.english()}' true, but its "
                    f"?{p.name} must be a {p.type.upper()} and {o} is a {objs[o].upper()}",
                    (
                        Fix(
                            FixKind.CHANGE_PARAMETER_TYPE,
                            f"change ?{p.name} of {a.name} from {p.type.upper()} to {new.upper()}",
                            a.name,
                            parameter=p.name,
                            new_type=new,
                        ),
                    ),
                )
            )
        if bad_type:
            continue
        blocked = _blocked_preconditions(domain, problem, a, fixed, true)
        for pre in blocked:
            ground = Literal(
                Atom(pre.atom.predicate, tuple(fixed.get(x.lstrip("?"), x) for x in pre.atom.args)), pre.positive
            )
            sig = domain.predicates.get(pre.atom.predicate)
            if isinstance(sig, ReachPredicate):
                arg = ground.atom.args[0] if ground.atom.args else "?"
                out.append(_reach_finding(sig, None if arg.startswith("?") else [arg], types, objs))
                continue
            fixes = [
                Fix(
                    FixKind.REMOVE_PRECONDITION,
                    f"remove '{pre.english()}' from the preconditions of {a.name}",
                    a.name,
                    literal=pre,
                )
            ]
            if pre.atom.predicate in static and all(not x.startswith("?") for x in ground.atom.args):
                fixes.insert(
                    0,
                    Fix(
                        FixKind.ADD_FACT, f"add the fact {ground.atom} if it should hold", literal=Literal(ground.atom)
                    ),
                )
            out.append(
                Finding(
                    FindingCode.BLOCKED_PRECONDITION,
                    f"{a.name} could make '{lit.english()}' true, but it needs "
                    f"'{ground.english()}', which never holds"
                    + (
                        f" ('{pre.atom.predicate}' is never changed by any action)"
                        if pre.atom.predicate in static
                        else ""
                    ),
                    tuple(fixes),
                )
            )
    return out


def _blocked_preconditions(
    domain: Domain, problem: Problem, a: ActionSchema, fixed: dict[str, str], true: set[Atom]
) -> list[Literal]:
    """Positive preconditions that fail for every completion of the ``fixed`` binding."""
    out = []
    for pre in sorted(a.preconditions):
        if not pre.positive:
            continue
        ok = False
        for b in _bindings(a, dict(problem.init.objects), domain.types, fixed):
            if Atom(pre.atom.predicate, tuple(b.get(x.lstrip("?"), x) for x in pre.atom.args)) in true:
                ok = True
                break
        if not ok:
            out.append(pre)
    return out


def _unusable_actions(
    domain: Domain, problem: Problem, actions: list[GroundAction], true: set[Atom], falsifiable: set[Atom]
) -> list[Finding]:
    out = []
    init = problem.init.atoms
    for a in domain.actions:
        mine = [g for g in actions if g.name == a.name]
        if not mine:
            out.append(
                Finding(
                    FindingCode.OBJECT_NOT_ADMITTED,
                    f"{a.name} can never be used here: no objects of the "
                    f"scene fit its parameter types ({a.signature()})",
                )
            )
            continue

        def holds(l: Literal) -> bool:
            return (l.atom in true) if l.positive else (l.atom not in init or l.atom in falsifiable)

        if any(all(holds(l) for l in g.preconditions) for g in mine):
            continue
        for pre in sorted(a.preconditions):
            idx = [p.var for p in a.parameters]
            if all(
                not holds(
                    next(
                        l
                        for l in g.preconditions
                        if l.atom.predicate == pre.atom.predicate
                        and l.positive == pre.positive
                        and l.atom.args == tuple(g.args[idx.index(x)] if x in idx else x for x in pre.atom.args)
                    )
                )
                for g in mine
            ):
                sig = domain.predicates.get(pre.atom.predicate)
                if isinstance(sig, ReachPredicate):
                    out.append(_reach_finding(sig, None, domain.types, problem.init.objects))
                    break
                out.append(
                    Finding(
                        FindingCode.ACTION_UNUSABLE,
                        f"{a.name} can never be done: its precondition '{pre.english()}' never holds",
                        (
                            Fix(
                                FixKind.REMOVE_PRECONDITION,
                                f"remove '{pre.english()}' from the preconditions of {a.name}",
                                a.name,
                                literal=pre,
                            ),
                        ),
                    )
                )
                break
    return out


def _objects_not_admitted(domain: Domain, problem: Problem) -> list[Finding]:
    """Objects named in the goals that no action parameter can take."""
    out = []
    types, objs = domain.types, problem.init.objects
    named = sorted({x for g in problem.goals for x in g.atom.args})
    for o in named:
        if not any(types.is_a(objs[o], p.type) for a in domain.actions for p in a.parameters):
            out.append(
                Finding(
                    FindingCode.OBJECT_NOT_ADMITTED,
                    f"no action can handle {o}: it is a {objs[o].upper()} and no action parameter accepts that type",
                    (Fix(FixKind.TEACH_ACTION, f"teach an action that uses a {objs[o].upper()}"),),
                )
            )
    return out


def diagnose_invalid_plan(domain: Domain, problem: Problem, check: PlanCheck, step_action: str | None) -> Diagnosis:
    """Explain a plan that failed validation and suggest the missing precondition."""
    findings = [Finding(FindingCode.INVALID_PLAN, p) for p in check.problems]
    if step_action is not None:
        a = domain.action(step_action)
        for text in check.problems:
            if "objects are on" in text or "on itself" in text or "circle" in text:
                for e in sorted(a.add_effects):
                    if e.predicate == "on" and Literal(Atom("clear", (e.args[1],))) not in a.preconditions:
                        lit = Literal(Atom("clear", (e.args[1],)))
                        findings.append(
                            Finding(
                                FindingCode.MISSING_PRECONDITION,
                                f"{a.name} puts an object on {e.args[1]} without checking that it is free",
                                (
                                    Fix(
                                        FixKind.ADD_PRECONDITION,
                                        f"add '{e.args[1].lstrip('?')} is clear' to the preconditions of {a.name}",
                                        a.name,
                                        literal=lit,
                                    ),
                                ),
                            )
                        )
                break
        findings += _taken_off_nothing(a, check.problems)
    return Diagnosis("The planner's plan is not safe to execute:", tuple(_dedup(findings)))


def _taken_off_nothing(action: ActionSchema, problems: Sequence[str]) -> list[Finding]:
    """An action taught on an object that stood on nothing (no ``on ?obj ?from`` precondition)
    applied to an object that stands on something: it does not delete that ``on`` fact, so the
    object ends up "on 2 things at once" (README, "Objects off the marked positions"). No
    precondition can say "on nothing" in this domain; a second demonstration from a position can."""
    if not any("things at once" in t for t in problems):
        return []
    moved = [e.args[0] for e in sorted(action.add_effects) if e.predicate == "on"]
    from_pre = {lit.atom.args[0] for lit in action.preconditions if lit.atom.predicate == "on" and lit.positive}
    out = []
    for obj in moved:
        if obj in from_pre:
            continue
        name = obj.lstrip("?")
        out.append(
            Finding(
                FindingCode.MISSING_PRECONDITION,
                f"{action.name} was taught on an object that stood on nothing, so it does not know to take "
                f"its {name} off what it stands on",
                (
                    Fix(
                        FixKind.TEACH_ACTION,
                        "demonstrate the same move once more on an object that stands on a position, as a "
                        "second action: the planner then uses that one for objects on a position",
                        action.name,
                    ),
                ),
            )
        )
    return out
