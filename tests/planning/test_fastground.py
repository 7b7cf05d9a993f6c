"""The fast STRIPS translation (issue 18 item 4: cheaper translation for large tasks) gives Fast
Downward's own operators, and hands anything outside its fragment back to FD's translator."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import pytest
from paper_tasks import POS4, hanoi, move, paper_tasks, scene, towers, unsolvable_house

from iropro_baxter.core.actions.schema import ActionSchema, Parameter
from iropro_baxter.core.domain import Domain, Problem
from iropro_baxter.core.pddl import to_pddl
from iropro_baxter.core.planning import Outcome, Planner, fastground
from iropro_baxter.core.planning.worker import FAST_MIN_OBJECTS, translate
from iropro_baxter.core.world import Atom, Literal

fd = pytest.importorskip("fast_downward.translate.main")


def _task(domain: Domain, problem: Problem, tmp: Path) -> object:
    from fast_downward.translate import normalize, options, pddl_parser

    t = to_pddl(domain, problem)
    d, p = tmp / "d.pddl", tmp / "p.pddl"
    d.write_text(t.domain_text)
    p.write_text(t.problem_text)
    with contextlib.redirect_stdout(io.StringIO()):
        options.set_options([str(d), str(p)])
        task = pddl_parser.open(domain_filename=str(d), problem_filename=str(p))
        normalize.normalize(task)
    return task


def _operators(sas: object, fast: bool) -> list[str]:
    """The SAS text's operator blocks, sorted (the two translators order them differently)."""
    out = io.StringIO()
    (fastground.write_sas(sas, out) if fast else sas.output(out))  # type: ignore[attr-defined]
    blocks = out.getvalue().split("begin_operator")[1:]
    return sorted(b.split("end_operator")[0] for b in blocks)


@pytest.mark.parametrize("name", ["tower4", "buildmove4", "swap_full4", "towers7"])
def test_same_operators_as_fast_downward(name: str, tmp_path: Path) -> None:
    d, p = towers(7) if name == "towers7" else paper_tasks()[name][:2]
    with contextlib.redirect_stdout(io.StringIO()):
        ours = fastground.pddl_to_sas(_task(d, p, tmp_path))
        theirs = fd.pddl_to_sas(_task(d, p, tmp_path))
    assert ours is not None
    assert _operators(ours, True) == _operators(theirs, False)
    assert len(ours.variables.ranges) == len(theirs.variables.ranges)


def test_unreachable_goal_is_reported_like_fast_downward(tmp_path: Path) -> None:
    log = io.StringIO()
    with contextlib.redirect_stdout(log):
        sas = fastground.pddl_to_sas(_task(*unsolvable_house(), tmp_path))
    assert sas is not None and "No relaxed solution" in log.getvalue()  # the worker's unsolvable signal


def test_outside_the_fragment_falls_back(tmp_path: Path) -> None:
    touch = ActionSchema(
        "touch",
        (Parameter("x", "cube"), Parameter("at", "element")),
        frozenset({Literal(Atom("flat", ("?x",)), False), Literal(Atom("on", ("?x", "?at")))}),
        frozenset({Atom("flat", ("?x",))}),
        frozenset(),
    )
    d = Domain("neg", actions=(move(), touch))
    p = Problem("neg", scene(POS4, {"pA": [("c1", "cube")]}), frozenset({Literal(Atom("flat", ("c1",)))}))
    assert fastground.pddl_to_sas(_task(d, p, tmp_path)) is None  # a negative precondition: FD's translator


def test_large_problems_take_the_fast_path_and_plan(planner: Planner, tmp_path: Path) -> None:
    d, p = towers(FAST_MIN_OBJECTS - 4)  # n CUBEs + 4 positions
    t = to_pddl(d, p)
    _, _, log, ops = translate(t.domain_text, t.problem_text, tmp_path)
    assert ops == 9 * 12 * 11 and "Completing instantiation" not in log  # FD's grounding did not run
    res = planner.plan(d, p, "ff", timeout=30)
    assert res.outcome is Outcome.PLAN and res.check is not None and res.check.ok
    small = to_pddl(*hanoi(8))  # 11 objects: paper-sized tasks stay on FD's translator, as before
    assert "Completing instantiation" in translate(small.domain_text, small.problem_text, tmp_path)[2]
