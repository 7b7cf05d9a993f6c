"""Fakes for closed-loop execution tests: a symbolic table world, a move domain, a BFS planner.

Why a symbolic world: the executor only needs ``detect()`` and ``run_program()``; a world whose
support relation we control lets the tests inject the real-world failures (a missed grasp, an
object moved by hand) deterministically and in milliseconds.
"""

from __future__ import annotations

from collections import deque
from typing import Callable, Mapping, Optional

from iropro_baxter.core.actions.program import GripperStep, Program
from iropro_baxter.core.actions.schema import ActionSchema, Parameter
from iropro_baxter.core.domain import Domain, Problem
from iropro_baxter.core.pddl.plans import PlanStep
from iropro_baxter.core.planning.planner import Outcome, PlanResult
from iropro_baxter.core.planning.validate import ground_step
from iropro_baxter.core.world import Atom, Landmark, Literal, Perceived, State
from iropro_baxter.execution.program_executor import ExecutionError, StepCancelled

POSITIONS = ("posA", "posB", "posC")


def v(*a: str) -> Atom:
    return Atom(a[0], tuple("?" + x for x in a[1:]))


MOVE = ActionSchema(
    "move",
    (Parameter("obj", "object"), Parameter("from", "element"), Parameter("to", "element")),
    frozenset({Literal(v("on", "obj", "from")), Literal(v("clear", "obj")), Literal(v("clear", "to"))}),
    frozenset({v("on", "obj", "to"), v("clear", "from")}),
    frozenset({v("on", "obj", "from"), v("clear", "to")}),
)
DOMAIN = Domain("house", actions=(MOVE,))
PROGRAM = Program("right", (GripperStep(False), GripperStep(True), GripperStep(False)))


class FakeWorld:
    """Objects resting on supports; ``run`` executes a move by its binding unless told to fail."""

    def __init__(self, support: Mapping[str, str], types: Optional[Mapping[str, str]] = None) -> None:
        self.support = dict(support)
        self.types = dict(types or {o: "cube" for o in support})
        self.detections = 0
        self.runs: list[dict[str, str]] = []
        #: called before each run with the binding; may raise or change the world
        self.before_run: Optional[Callable[[dict[str, str]], None]] = None
        self.no_effect = 0  # the next N runs do nothing (e.g. the object slipped)

    def detect(self) -> Perceived:
        self.detections += 1
        objects = {p: "position" for p in POSITIONS} | self.types
        atoms = {Atom("on", (o, s)) for o, s in self.support.items()}
        atoms |= {Atom("clear", (x,)) for x in objects if x not in self.support.values()}
        lms = {n: Landmark(n, t, (0.6, 0.1 * i, -0.2)) for i, (n, t) in enumerate(sorted(objects.items()))}
        return Perceived(State(objects, frozenset(atoms)), lms, float(self.detections))

    def run(self, program: Program, landmarks: Mapping[str, Landmark], binding: Mapping[str, str]) -> None:
        b = dict(binding)
        self.runs.append(b)
        for ref in ("obj", "to"):
            if b[ref] not in landmarks:
                raise ExecutionError(1, f"landmark missing: {b[ref]}")
        if self.before_run:
            self.before_run(b)
        if self.no_effect:
            self.no_effect -= 1
            return
        self.support[b["obj"]] = b["to"]


def missed_grasp(_: dict[str, str]) -> None:
    raise ExecutionError(3, "the gripper missed: nothing is held after closing", "close gripper")


def cancelled(_: dict[str, str]) -> None:
    raise StepCancelled(2, "stopped by the user; the arm holds its position")


def bfs_plan(domain: Domain, problem: Problem) -> PlanResult:
    """Breadth-first search over ground moves: the shortest plan, enough for a few cubes."""
    objs = problem.init.objects
    cands = [
        PlanStep("move", (o, f, t))
        for o in objs
        if objs[o] != "position"
        for f in objs
        for t in objs
        if len({o, f, t}) == 3
    ]
    start = problem.init
    seen, queue = {start.atoms}, deque([(start, [])])
    while queue:
        state, path = queue.popleft()
        if all(state.holds(g) for g in problem.goals):
            return PlanResult(Outcome.PLAN if path else Outcome.GOAL_TRUE, path, f"{len(path)}-step plan")
        for s in cands:
            g = ground_step(domain, problem, s)
            if g.applicable(state):
                nxt = g.apply(state)
                if nxt.atoms not in seen:
                    seen.add(nxt.atoms)
                    queue.append((nxt, path + [s]))
    return PlanResult(Outcome.UNSOLVABLE, message="no plan")


def goal(*atoms: tuple[str, ...]) -> frozenset[Literal]:
    return frozenset(Literal(Atom(a[0], tuple(a[1:]))) for a in atoms)
