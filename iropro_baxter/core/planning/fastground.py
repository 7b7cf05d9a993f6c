"""A faster PDDL → SAS translation for plain STRIPS tasks (the tasks our writer produces), run in
the planner worker next to Fast Downward's translator (it reuses its parser, invariant synthesis,
fact groups, SAS classes and variable ordering; only grounding and operator translation are ours).

Why: FD's translator grounds through a Datalog model and translates each operator through its
general machinery (conditional effects, axioms, DNF conditions). On 4-position towers that is
0.7 s at 15 CUBEs and ≈5 s at 26 CUBEs, where the move action alone has n·(n+3)·(n+2) ground
instances; for conjunctive preconditions, (in)equalities and unconditional effects a direct join
over the reachable facts and a one-pass operator translation do the same job several times faster.

Same answer as FD's translator for this fragment: relaxed reachability from the initial state
(static facts are looked up, never grounded as variables), FD's own mutex groups and variable
encoding, FD's operator semantics (an add wins over a delete of the same fact; a deleted fact of
a multi-valued variable leaves "none of those"; operators violating a mutex are dropped), FD's
variable order. Not done: FD's pruning of unreachable values (``--keep-unreachable-facts``: the
search is unaffected). Anything outside the fragment (negative preconditions other than
inequality, conditional or quantified effects, axioms, non-conjunctive goals, action costs)
returns None and FD's translator runs as before. Operators are sorted by name (deterministic).
"""

from __future__ import annotations

from collections import defaultdict
from operator import itemgetter
from typing import IO, Any, Callable, Iterator

Fact = tuple[str, tuple[str, ...]]


def _conjuncts(cond: Any, pddl: Any) -> list[Any] | None:
    if isinstance(cond, pddl.Truth):
        return []
    if isinstance(cond, pddl.Literal):
        return [cond]
    if isinstance(cond, pddl.Conjunction) and all(isinstance(p, pddl.Literal) for p in cond.parts):
        return list(cond.parts)
    return None


class _Schema:
    """One action, split into what grounding needs (None from :func:`_schema`: not plain STRIPS)."""

    def __init__(self, action: Any, pos: list[Any], neq: list[tuple[str, str]], adds: list[Any], dels: list[Any]):
        self.action, self.pos, self.neq, self.adds, self.dels = action, pos, neq, adds, dels
        self.params = [p.name for p in action.parameters]


def _schema(action: Any, pddl: Any) -> _Schema | None:
    parts = _conjuncts(action.precondition, pddl)
    if parts is None or action.cost is not None:
        return None
    pos, neq = [], []
    for lit in parts:
        if lit.predicate == "=":
            if not lit.negated:
                return None
            neq.append((lit.args[0], lit.args[1]))
        elif lit.negated:
            return None
        else:
            pos.append(lit)
    adds: list[Any] = []
    dels: list[Any] = []
    for eff in action.effects:
        if eff.parameters or not isinstance(eff.condition, pddl.Truth):
            return None
        (dels if eff.literal.negated else adds).append(eff.literal)
    return _Schema(action, pos, neq, adds, dels)


def _bindings(
    s: _Schema,
    facts: dict[str, list[tuple[str, ...]]],
    objs: dict[str, set[str]],
    delta: dict[str, list[tuple[str, ...]]] | None = None,
) -> Iterator[dict[str, str]]:
    """Every binding of ``s``'s parameters whose positive preconditions are in ``facts`` (a join,
    most-bound atom first) and whose inequalities hold; with ``delta`` (the facts new since the
    last round) only those using at least one of them (semi-naive evaluation: a fixpoint round
    does not redo the joins of the previous one; repeats are possible, the caller drops them)."""
    types = {p.name: objs.get(p.type_name, set()) for p in s.action.parameters}

    def ok(b: dict[str, str]) -> bool:
        return all(b.get(x, x) != b.get(y, y) for x, y in s.neq if (x in b or x[0] != "?") and (y in b or y[0] != "?"))

    def rec(b: dict[str, str], todo: list[Any], pick: int | None = None) -> Iterator[dict[str, str]]:
        if not todo:
            free = [p for p in s.params if p not in b]
            yield from _free(b, free)
            return
        i = (
            pick
            if pick is not None
            else max(range(len(todo)), key=lambda k: sum(a in b or a[0] != "?" for a in todo[k].args))
        )
        atom, rest = todo[i], todo[:i] + todo[i + 1 :]
        source = facts if pick is None or delta is None else delta
        for args in source.get(atom.predicate, ()):
            nb = dict(b)
            for a, v in zip(atom.args, args):
                if a[0] != "?":
                    if a != v:
                        break
                elif a in nb:
                    if nb[a] != v:
                        break
                elif v in types.get(a, ()):
                    nb[a] = v
                else:
                    break
            else:
                if ok(nb):
                    yield from rec(nb, rest)

    def _free(b: dict[str, str], free: list[str]) -> Iterator[dict[str, str]]:
        if not free:
            yield b
            return
        for v in sorted(types[free[0]]):
            nb = dict(b, **{free[0]: v})
            if ok(nb):
                yield from _free(nb, free[1:])

    if delta is None or not s.pos:
        yield from rec({}, list(s.pos))
        return
    for j, atom in enumerate(s.pos):  # atom j takes a new fact, the others any fact
        if atom.predicate in delta:
            yield from rec({}, list(s.pos), j)


def _compile(lit: Any, params: list[str]) -> Callable[[tuple[str, ...]], Fact]:
    """A function from a parameter tuple (in ``params`` order) to ``lit``'s ground fact."""
    pred, args = lit.predicate, list(lit.args)
    if not args:
        return lambda key: (pred, ())
    if all(a in params for a in args):
        get = itemgetter(*(params.index(a) for a in args))
        if len(args) == 1:
            return lambda key: (pred, (get(key),))
        return lambda key: (pred, get(key))
    spec = [(params.index(a), "") if a in params else (-1, a) for a in args]
    return lambda key: (pred, tuple([key[i] if i >= 0 else c for i, c in spec]))


def ground(
    task: Any,
) -> tuple[set[Fact], list[tuple[str, list[Fact], list[Fact], list[Fact]]], dict[Any, list[Any]]] | None:
    """Relaxed reachability: (reachable fluent facts, ground operators (name, fluent preconditions,
    adds, deletes), reachable parameter tuples per action), or None outside the fragment."""
    from fast_downward.translate import instantiate, pddl

    if task.axioms:
        return None
    schemas = [_schema(a, pddl) for a in task.actions]
    if any(s is None for s in schemas):
        return None
    plain = [s for s in schemas if s is not None]
    fluent = {lit.predicate for s in plain for lit in s.adds + s.dels}
    objs = {t: set(v) for t, v in instantiate.get_objects_by_type(task.objects, task.types).items()}
    facts: dict[str, list[tuple[str, ...]]] = defaultdict(list)
    seen: set[Fact] = set()
    for atom in task.init:
        if not isinstance(atom, pddl.Atom) or atom.predicate == "=":
            continue
        f = (atom.predicate, tuple(atom.args))
        if f not in seen:
            seen.add(f)
            facts[f[0]].append(f[1])
    found: dict[int, set[tuple[str, ...]]] = defaultdict(set)
    adds_of = [[_compile(a, s.params) for a in s.adds] for s in plain]
    delta: dict[str, list[tuple[str, ...]]] | None = None
    while True:  # a fixpoint of the relaxed task: no binding yields a new fact
        new: set[Fact] = set()
        for k, s in enumerate(plain):
            if delta is not None and not s.pos:
                continue  # bound by types only: all found in the first round
            have = found[k]
            for b in _bindings(s, facts, objs, delta):
                key = tuple([b[p] for p in s.params])
                if key not in have:
                    have.add(key)
                    new.update(f for f in (g(key) for g in adds_of[k]) if f not in seen)
        if not new:
            break
        delta = defaultdict(list)
        for f in sorted(new):
            seen.add(f)
            facts[f[0]].append(f[1])
            delta[f[0]].append(f[1])
    reachable = {f for f in seen if f[0] in fluent}
    ops, params = [], {}
    for k, s in enumerate(plain):
        params[s.action] = sorted(found[k])
        n_ext = s.action.num_external_parameters
        dels_of = [_compile(a, s.params) for a in s.dels]
        pre_of = [_compile(a, s.params) for a in s.pos if a.predicate in fluent]
        for key in params[s.action]:
            adds = sorted({g(key) for g in adds_of[k]})
            dels = sorted({g(key) for g in dels_of} - set(adds))
            pre = sorted({g(key) for g in pre_of})
            name = f"({s.action.name} {' '.join(key[:n_ext])})"
            ops.append((name, pre, adds, [d for d in dels if d in reachable]))
    ops.sort(key=lambda o: o[0])
    return reachable, ops, params


def pddl_to_sas(task: Any) -> Any | None:
    """FD's SAS task for a plain STRIPS ``task`` (normalized FD task), or None (use FD's translator)."""
    from fast_downward.translate import fact_groups, pddl, sas_tasks, variable_order
    from fast_downward.translate import main as fd

    goal = _conjuncts(task.goal, pddl)
    if goal is None or any(g.negated or g.predicate == "=" for g in goal) or task.use_min_cost_metric:
        return None
    res = ground(task)
    if res is None:
        return None
    reachable, ops, params = res
    init = {(a.predicate, tuple(a.args)) for a in task.init if isinstance(a, pddl.Atom)}
    goal_facts = [(g.predicate, tuple(g.args)) for g in goal]
    if any(f not in reachable and f not in init for f in goal_facts):
        return fd.unsolvable_sas_task("No relaxed solution")  # the worker reads this line
    atom = {f: pddl.Atom(f[0], f[1]) for f in reachable}
    groups, mutex_groups, key = fact_groups.compute_groups(task, set(atom.values()), params, set())
    ranges, to_sas = fd.strips_to_sas_dictionary(groups, assert_partial=True)
    _, mutex_dict = fd.strips_to_sas_dictionary(mutex_groups, assert_partial=False)
    var = {f: to_sas[a][0] for f, a in atom.items()}
    mvars = {f: mutex_dict.get(a, []) for f, a in atom.items()}
    values = [r - 1 for r in ranges]
    for f in init:
        if f in var:
            values[var[f][0]] = var[f][1]
    goal_pairs: dict[int, int] = {}
    for f in goal_facts:
        if f in var:
            v, x = var[f]
            if goal_pairs.get(v, x) != x:
                return fd.unsolvable_sas_task("Goal violates a mutex")
            goal_pairs[v] = x
    if not goal_pairs:
        return fd.solvable_sas_task("Empty goal")
    operators = []
    for name, pre_facts, adds, dels in ops:
        pre: dict[int, int] = {}
        mutex: dict[int, int] = {}
        bad = False
        for f in pre_facts:
            v, x = var[f]
            bad = bad or pre.get(v, x) != x or any(mutex.get(mv, mx) != mx for mv, mx in mvars[f])
            pre[v] = x
            mutex.update(mvars[f])
        if bad:
            continue  # its precondition violates a mutex: never applicable (FD drops it too)
        post = {var[f][0]: var[f][1] for f in adds}
        for f in dels:
            v, x = var[f]
            if v in post:
                continue  # the variable gets another value anyway
            if v not in pre:
                return None  # a conditional "none of those" effect: FD's general translation
            if pre[v] == x:
                post[v] = ranges[v] - 1
        no_cond: list[tuple[int, int]] = []  # effect conditions: none in this fragment
        pre_post = [(v, pre.get(v, -1), x, no_cond) for v, x in post.items() if pre.get(v, -1) != x]
        if not pre_post:
            continue  # no effect: FD drops no-ops
        changed = {v for v, _, _, _ in pre_post}
        prevail = [(v, x) for v, x in pre.items() if v not in changed]
        op = object.__new__(sas_tasks.SASOperator)  # already canonical: one entry per variable, sorted
        op.name, op.prevail, op.pre_post, op.cost = name, sorted(prevail), sorted(pre_post), 1
        operators.append(op)
    mutex_key = fd.build_mutex_key(to_sas, mutex_groups)
    sas = sas_tasks.SASTask(
        sas_tasks.SASVariables(ranges, [-1] * len(ranges), key),
        [sas_tasks.SASMutexGroup(g) for g in mutex_key],
        sas_tasks.SASInit(values),
        sas_tasks.SASGoal(sorted(goal_pairs.items())),
        operators,
        [],
        False,
    )
    variable_order.find_and_apply_variable_order(sas, True, True)
    return sas


def write_sas(sas: Any, f: IO[str]) -> None:
    """Write ``sas`` like FD's ``SASTask.output`` (same text), operators in one pass (FD prints
    them value by value: a third of the translation time at 15 CUBEs)."""
    from fast_downward.translate import sas_tasks

    f.write(f"begin_version\n{sas_tasks.SAS_FILE_VERSION}\nend_version\nbegin_metric\n{int(sas.metric)}\nend_metric\n")
    sas.variables.output(f)
    f.write(f"{len(sas.mutexes)}\n")
    for m in sas.mutexes:
        m.output(f)
    sas.init.output(f)
    sas.goal.output(f)
    out = [f"{len(sas.operators)}\n"]
    for op in sas.operators:
        out.append(f"begin_operator\n{op.name[1:-1]}\n{len(op.prevail)}\n")
        out.extend(f"{v} {x}\n" for v, x in op.prevail)
        out.append(f"{len(op.pre_post)}\n")
        for v, pre, post, cond in op.pre_post:
            conds = "".join(f"{cv} {cx} " for cv, cx in cond)
            out.append(f"{len(cond)} {conds}{v} {pre} {post}\n")
        out.append(f"{op.cost}\nend_operator\n")
    f.write("".join(out))
    f.write(f"{len(sas.axioms)}\n")
    for ax in sas.axioms:
        ax.output(f)
