"""Why there is no plan, in plain English, with one-click fixes as data.

Why: iRoPro's debug menu was two static sentences; users taught actions by demonstration and
often missed a precondition or picked a too-narrow parameter type. Relaxed reachability (ignore
delete effects, ground every action over the scene's objects) tells which goal literals no
sequence of actions can make true; for each, we look at the actions that could add it and say
what blocks them: a parameter type that excludes the object, or a precondition that never holds
(a fact no action makes true, such as ``stackable``). Findings carry :class:`Fix` records the
GUI can apply.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from itertools import product
from typing import Any, Iterable

from ..actions.schema import ActionSchema, GroundAction
from ..domain import Domain, Problem
from ..pddl.writer import distinct_pairs
from ..world import Atom, Literal, State, TypeHierarchy
from .validate import PlanCheck, physical_problems

MAX_GROUNDINGS = 200_000


@dataclass(frozen=True)
class Fix:
    """A concrete change the GUI can offer as one click. ``kind``: add_precondition |
    remove_precondition | change_parameter_type | add_fact | teach_action | remove_goal."""

    kind: str
    text: str
    action: str | None = None
    literal: str | None = None  # e.g. "(clear ?to)"
    parameter: str | None = None
    new_type: str | None = None


@dataclass(frozen=True)
class Finding:
    code: str  # goal_contradiction | goal_impossible | unreachable_goal | no_achiever | static_false |
    #            type_mismatch | blocked_precondition | action_unusable | object_not_admitted | ...
    text: str
    fixes: tuple[Fix, ...] = ()


@dataclass(frozen=True)
class Diagnosis:
    summary: str
    findings: tuple[Finding, ...] = field(default_factory=tuple)

    def english(self) -> str:
        lines = [self.summary] + [f"- {f.text}" + "".join(f"\n    fix: {x.text}" for x in f.fixes)
                                  for f in self.findings]
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def codes(self) -> list[str]:
        return [f.code for f in self.findings]


def _bindings(schema: ActionSchema, objects: dict[str, str], types: TypeHierarchy,
              fixed: dict[str, str] | None = None) -> Iterable[dict[str, str]]:
    fixed = fixed or {}
    pools = [[fixed[p.name]] if p.name in fixed else [o for o, t in objects.items() if types.is_a(t, p.type)]
             for p in schema.parameters]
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
            if all((l.atom in true) if l.positive else (l.atom not in init.atoms or l.atom in falsifiable)
                   for l in g.preconditions):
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
            out.append(Finding("goal_contradiction", f"the goal asks for both '{g.negate().english()}' and "
                               f"'{g.english()}'", (Fix("remove_goal", f"remove the goal '{g.english()}'",
                                                         literal=str(g)),)))
    for p in physical_problems(State(problem.init.objects, frozenset(pos))):
        out.append(Finding("goal_impossible", f"the goal is physically impossible: {p}",
                           (Fix("remove_goal", "remove one of the goals that causes this"),)))
    return out


def diagnose(domain: Domain, problem: Problem) -> Diagnosis:
    """Explain why ``problem`` has no plan (or looks odd)."""
    findings = goal_problems(domain, problem)
    actions = ground_all(domain, problem.init)
    if actions is None:
        return Diagnosis("The problem is too large to analyse in detail.", tuple(findings))
    true, falsifiable = relaxed_reachable(actions, problem.init)
    static = {p for p in domain.predicates if not any(x.predicate == p for a in domain.actions
                                                      for x in a.add_effects | a.del_effects)}
    for g in sorted(problem.goals):
        if g.positive and g.atom not in true:
            findings += _why_not_true(domain, problem, g.atom, true, static)
        elif not g.positive and g.atom in problem.init.atoms and g.atom not in falsifiable:
            findings.append(Finding("unreachable_goal", f"'{g.negate().english()}' holds at the start and no "
                                    f"action makes it false", (Fix("remove_goal", f"remove the goal '{g.english()}'",
                                                                   literal=str(g)),)))
    findings += _unusable_actions(domain, problem, actions, true, falsifiable)
    findings += _objects_not_admitted(domain, problem)
    if not any(f.code in ("unreachable_goal", "no_achiever", "static_false", "type_mismatch",
                          "blocked_precondition", "goal_contradiction", "goal_impossible") for f in findings):
        findings.append(Finding("goals_conflict", "each goal can be reached on its own, but not all of them "
                                "together (e.g. they need the same free position, or an object is in the way "
                                "and no action can move it)", ()))
    return Diagnosis("No plan exists for this goal. Why:", tuple(_dedup(findings)))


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
    head = Finding("unreachable_goal", f"no sequence of actions can make '{lit.english()}' true")
    if goal.predicate in static:
        return [head, Finding("static_false", f"'{lit.english()}' is not true at the start, and no action changes "
                              f"'{goal.predicate}' (it describes the objects, it is not something the robot does)",
                              (Fix("add_fact", f"add the fact {goal} if it should hold", literal=str(goal)),
                               Fix("remove_goal", f"remove the goal '{lit.english()}'", literal=str(goal))))]
    out = [head]
    achievers = [(a, e) for a in domain.actions for e in a.add_effects if e.predicate == goal.predicate]
    if not achievers:
        return out + [Finding("no_achiever", f"no taught action has '{goal.predicate}' in its effects",
                              (Fix("teach_action", f"teach an action whose effect is '{lit.english()}'"),))]
    for a, e in achievers:
        fixed = {v.lstrip("?"): o for v, o in zip(e.args, goal.args)}
        params = {p.name: p for p in a.parameters}
        bad_type = [(params[n], o) for n, o in fixed.items() if n in params and not types.is_a(objs[o], params[n].type)]
        for p, o in bad_type:
            new = _lca(types, p.type, objs[o])
            out.append(Finding("type_mismatch", f"{a.name} could make '{lit.english()}' true, but its ?{p.name} "
                               f"must be a {p.type.upper()} and {o} is a {objs[o].upper()}",
                               (Fix("change_parameter_type", f"change ?{p.name} of {a.name} from {p.type.upper()} "
                                    f"to {new.upper()}", a.name, parameter=p.name, new_type=new),)))
        if bad_type:
            continue
        blocked = _blocked_preconditions(domain, problem, a, fixed, true)
        for pre in blocked:
            ground = Literal(Atom(pre.atom.predicate, tuple(fixed.get(x.lstrip("?"), x) for x in pre.atom.args)),
                             pre.positive)
            fixes = [Fix("remove_precondition", f"remove '{pre.english()}' from the preconditions of {a.name}",
                         a.name, literal=str(pre))]
            if pre.atom.predicate in static and all(not x.startswith("?") for x in ground.atom.args):
                fixes.insert(0, Fix("add_fact", f"add the fact {ground.atom} if it should hold",
                                    literal=str(ground.atom)))
            out.append(Finding("blocked_precondition", f"{a.name} could make '{lit.english()}' true, but it needs "
                               f"'{ground.english()}', which never holds" +
                               (f" ('{pre.atom.predicate}' is never changed by any action)"
                                if pre.atom.predicate in static else ""), tuple(fixes)))
    return out


def _blocked_preconditions(domain: Domain, problem: Problem, a: ActionSchema, fixed: dict[str, str],
                           true: set[Atom]) -> list[Literal]:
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


def _unusable_actions(domain: Domain, problem: Problem, actions: list[GroundAction], true: set[Atom],
                      falsifiable: set[Atom]) -> list[Finding]:
    out = []
    init = problem.init.atoms
    for a in domain.actions:
        mine = [g for g in actions if g.name == a.name]
        if not mine:
            out.append(Finding("object_not_admitted", f"{a.name} can never be used here: no objects of the "
                               f"scene fit its parameter types ({a.signature()})"))
            continue

        def holds(l: Literal) -> bool:
            return (l.atom in true) if l.positive else (l.atom not in init or l.atom in falsifiable)

        if any(all(holds(l) for l in g.preconditions) for g in mine):
            continue
        for pre in sorted(a.preconditions):
            idx = [p.var for p in a.parameters]
            if all(not holds(next(l for l in g.preconditions
                                  if l.atom.predicate == pre.atom.predicate and l.positive == pre.positive
                                  and l.atom.args == tuple(g.args[idx.index(x)] if x in idx else x
                                                           for x in pre.atom.args)))
                   for g in mine):
                out.append(Finding("action_unusable", f"{a.name} can never be done: its precondition "
                                   f"'{pre.english()}' never holds",
                                   (Fix("remove_precondition", f"remove '{pre.english()}' from the preconditions "
                                        f"of {a.name}", a.name, literal=str(pre)),)))
                break
    return out


def _objects_not_admitted(domain: Domain, problem: Problem) -> list[Finding]:
    """Objects named in the goals that no action parameter can take."""
    out = []
    types, objs = domain.types, problem.init.objects
    named = sorted({x for g in problem.goals for x in g.atom.args})
    for o in named:
        if not any(types.is_a(objs[o], p.type) for a in domain.actions for p in a.parameters):
            out.append(Finding("object_not_admitted", f"no action can handle {o}: it is a {objs[o].upper()} and "
                               "no action parameter accepts that type",
                               (Fix("teach_action", f"teach an action that uses a {objs[o].upper()}"),)))
    return out


def diagnose_invalid_plan(domain: Domain, problem: Problem, check: PlanCheck, step_action: str | None) -> Diagnosis:
    """Explain a plan that failed validation and suggest the missing precondition."""
    findings = [Finding("invalid_plan", p) for p in check.problems]
    if step_action is not None:
        a = domain.action(step_action)
        for text in check.problems:
            if "objects are on" in text or "on itself" in text or "circle" in text:
                for e in sorted(a.add_effects):
                    if e.predicate == "on" and Literal(Atom("clear", (e.args[1],))) not in a.preconditions:
                        lit = f"(clear {e.args[1]})"
                        findings.append(Finding("missing_precondition", f"{a.name} puts an object on "
                                                f"{e.args[1]} without checking that it is free",
                                                (Fix("add_precondition", f"add '{e.args[1].lstrip('?')} is clear' "
                                                     f"to the preconditions of {a.name}", a.name, literal=lit),)))
                break
    return Diagnosis("The planner's plan is not safe to execute:", tuple(_dedup(findings)))
