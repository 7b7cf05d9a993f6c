"""The paper's planning tasks (and scaling families) built from ActionSchema, shared by the
planning tests, the ROS planner test and benchmarks/bench_planner.py.

Why a plain module (not conftest): tests and the benchmark import it by name; pytest's
conftest files are not meant to be imported.
"""

from __future__ import annotations

import subprocess
import sys
import time
from contextlib import contextmanager
from typing import Iterator

from iropro_baxter.core.actions.schema import ActionSchema, Parameter
from iropro_baxter.core.domain import Domain, Problem
from iropro_baxter.core.world import Atom, Literal, State


def A(p: str, *args: str) -> Atom:
    return Atom(p, args)


def L(p: str, *args: str, positive: bool = True) -> Literal:
    return Literal(Atom(p, args), positive)


def move(name: str = "move", obj: str = "object", stackable: bool = False, clear_to: bool = True) -> ActionSchema:
    """iRoPro's move(?obj ?from ?to): pick the clear ?obj from ?from, put it on the clear ?to."""
    pre = {L("on", "?obj", "?from"), L("clear", "?obj")}
    if clear_to:
        pre.add(L("clear", "?to"))
    if stackable:
        pre.add(L("stackable", "?obj", "?to"))
    return ActionSchema(
        name,
        (Parameter("obj", obj), Parameter("from", "element"), Parameter("to", "element")),
        frozenset(pre),
        frozenset({A("on", "?obj", "?to"), A("clear", "?from")}),
        frozenset({A("on", "?obj", "?from"), A("clear", "?to")}),
    )


def move_pile() -> ActionSchema:
    """Moves ?obj with everything on it to a free table position."""
    return ActionSchema(
        "move_pile",
        (Parameter("obj", "object"), Parameter("from", "element"), Parameter("to", "position")),
        frozenset({L("on", "?obj", "?from"), L("clear", "?to")}),
        frozenset({A("on", "?obj", "?to"), A("clear", "?from")}),
        frozenset({A("on", "?obj", "?from"), A("clear", "?to")}),
    )


def typed_actions() -> tuple[ActionSchema, ActionSchema]:
    place = ActionSchema(
        "place",
        (Parameter("obj", "object"), Parameter("from", "element"), Parameter("to", "position")),
        frozenset({L("on", "?obj", "?from"), L("clear", "?obj"), L("clear", "?to")}),
        frozenset({A("on", "?obj", "?to"), A("clear", "?from")}),
        frozenset({A("on", "?obj", "?from"), A("clear", "?to")}),
    )
    stack = ActionSchema(
        "stack",
        (Parameter("obj", "object"), Parameter("from", "element"), Parameter("to", "object")),
        frozenset(
            {
                L("on", "?obj", "?from"),
                L("clear", "?obj"),
                L("clear", "?to"),
                L("flat", "?to"),
                L("stackable", "?obj", "?to"),
            }
        ),
        frozenset({A("on", "?obj", "?to"), A("clear", "?from")}),
        frozenset({A("on", "?obj", "?from"), A("clear", "?to")}),
    )
    return place, stack


def scene(positions: list[str], stacks: dict[str, list[tuple[str, str]]], extra: set[Atom] = frozenset()) -> State:
    """``stacks``: position → [(object, type)] bottom first. Adds on/clear atoms."""
    objects = {p: "position" for p in positions}
    atoms = set(extra)
    for p in positions:
        below = p
        for o, t in stacks.get(p, []):
            objects[o] = t
            atoms.add(A("on", o, below))
            below = o
        atoms.add(A("clear", below))
    return State(objects, frozenset(atoms))


def tower_goal(base: str, objs: list[str]) -> frozenset[Literal]:
    below, out = base, set()
    for o in objs:
        out.add(L("on", o, below))
        below = o
    return frozenset(out)


POS4 = ["pA", "pB", "pC", "pD"]
MOVE = Domain("blocks", actions=(move(),))
PILE = Domain("pile", actions=(move(), move_pile()))
STACKABLE = Domain("stacking", actions=(move(stackable=True),))


def cubes(*names: str) -> list[tuple[str, str]]:
    return [(n, "cube") for n in names]


def hanoi_stackable(objs: list[str], positions: list[str]) -> set[Atom]:
    """Smaller (earlier in ``objs``) may go on larger and on any position."""
    out = {A("stackable", o, p) for o in objs for p in positions}
    out |= {A("stackable", objs[i], objs[j]) for i in range(len(objs)) for j in range(i + 1, len(objs))}
    return out


def hanoi(n: int) -> tuple[Domain, Problem]:
    pegs = ["p1", "p2", "p3"]
    disks = [f"d{i}" for i in range(1, n + 1)]  # d1 smallest
    init = scene(pegs, {"p1": cubes(*reversed(disks))}, hanoi_stackable(disks, pegs))
    return STACKABLE, Problem(f"hanoi{n}", init, tower_goal("p3", list(reversed(disks))))


def house(positions: list[str], name: str) -> tuple[Domain, Problem]:
    parts = [("roof1", "roof"), ("cube1", "cube"), ("base1", "base")]  # small → large
    init = scene(positions, {positions[0]: list(reversed(parts))}, hanoi_stackable([p for p, _ in parts], positions))
    return STACKABLE, Problem(name, init, tower_goal(positions[-1], ["base1", "cube1", "roof1"]))


def paper_tasks() -> dict[str, tuple[Domain, Problem, int]]:
    """name → (domain, problem, optimal length) for the paper-style tasks of planners.md §1."""
    t: dict[str, tuple[Domain, Problem, int]] = {}
    t["trivial1"] = (MOVE, Problem("trivial1", scene(POS4, {"pA": cubes("c1")}), frozenset({L("on", "c1", "pB")})), 1)
    t["swap2"] = (
        MOVE,
        Problem(
            "swap2",
            scene(POS4[:3], {"pA": cubes("obj1"), "pB": cubes("obj2")}),
            frozenset({L("on", "obj1", "pB"), L("on", "obj2", "pA")}),
        ),
        3,
    )
    full = scene(POS4, {p: cubes(f"c{i + 1}") for i, p in enumerate(POS4)})
    t["swap_full4"] = (MOVE, Problem("swap_full4", full, frozenset({L("on", "c1", "pB"), L("on", "c2", "pA")})), 3)
    t["tower3"] = (
        MOVE,
        Problem(
            "tower3",
            scene(POS4, {"pA": cubes("c1"), "pB": cubes("c2"), "pC": cubes("c3")}),
            tower_goal("pD", ["c1", "c2", "c3"]),
        ),
        3,
    )
    t["tower4"] = (MOVE, Problem("tower4", full, tower_goal("pA", ["c4", "c3", "c2", "c1"])), 6)
    t3 = scene(POS4, {"pA": cubes("c1", "c2", "c3")})
    t["rebuild3"] = (MOVE, Problem("rebuild3", t3, tower_goal("pB", ["c1", "c2", "c3"])), 5)
    t["movepile3"] = (PILE, Problem("movepile3", t3, tower_goal("pB", ["c1", "c2", "c3"])), 1)
    bm = scene(POS4, {"pA": cubes("c1"), "pB": cubes("c2"), "pC": cubes("c3"), "pD": cubes("c4")})
    t["buildmove4"] = (PILE, Problem("buildmove4", bm, tower_goal("pD", ["c3", "c2", "c1"]) | {L("on", "c4", "pA")}), 4)
    d, p = house(POS4[:3], "house_hanoi3")
    t["house_hanoi3"] = (d, p, 7)
    d, p = house(POS4, "house_hanoi4")
    t["house_hanoi4"] = (d, p, 5)
    parts = {"pA": [("base1", "base")], "pB": [("cube1", "cube")], "pC": [("roof1", "roof")]}
    extra = {A("flat", "base1"), A("flat", "cube1"), A("stackable", "cube1", "base1"), A("stackable", "roof1", "cube1")}
    t["house_build_typed"] = (
        Domain("house", actions=typed_actions()),
        Problem("house_build_typed", scene(POS4, parts, extra), tower_goal("pD", ["base1", "cube1", "roof1"])),
        3,
    )
    return t


def unsolvable_house() -> tuple[Domain, Problem]:
    """ROOF under CUBE: (stackable cube1 roof1) never holds."""
    d, p = house(POS4, "bad_house")
    return d, Problem("bad_house", p.init, tower_goal("pD", ["base1", "roof1", "cube1"]))


def towers(n: int) -> tuple[Domain, Problem]:
    """n cubes spread over the 4 positions → one tower on pA (scaling family)."""
    names = [f"c{i}" for i in range(1, n + 1)]
    stacks: dict[str, list[tuple[str, str]]] = {}
    for i, c in enumerate(names):
        stacks.setdefault(POS4[i % 4], []).append((c, "cube"))
    return MOVE, Problem(f"towers{n}", scene(POS4, stacks), tower_goal("pA", list(reversed(names))))


@contextmanager
def cpu_hogs(n: int, settle: float = 0.5) -> Iterator[list[subprocess.Popen[bytes]]]:
    """``n`` busy-looping processes for the block (a loaded machine), given ``settle`` s to take
    the cores; killed and reaped after it."""
    procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]
    time.sleep(settle)
    try:
        yield procs
    finally:
        for p in procs:
            p.kill()
        for p in procs:
            p.wait(10)
