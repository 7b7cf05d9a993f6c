"""The fast STRIPS translation (issue 18 item 4: cheaper translation for large tasks) gives Fast
Downward's own operators, and hands anything outside its fragment back to FD's translator."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import pytest
from paper_tasks import POS4, move, paper_tasks, scene, towers, unsolvable_house

from iropro_baxter.core.actions.schema import ActionSchema, Parameter
from iropro_baxter.core.domain import Domain, Problem
from iropro_baxter.core.pddl import to_pddl
from iropro_baxter.core.planning import Outcome, Planner, fastground
from iropro_baxter.core.planning.race import Step
from iropro_baxter.core.planning.worker import _spawner, translate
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


def test_plain_strips_problems_of_every_size_take_the_fast_path_and_plan(planner: Planner, tmp_path: Path) -> None:
    d, p = towers(9)  # 9 CUBEs + 4 positions
    t = to_pddl(d, p)
    _, _, log, ops = translate(t.domain_text, t.problem_text, tmp_path)
    assert ops == 9 * 12 * 11 and "Completing instantiation" not in log  # FD's grounding did not run
    res = planner.plan(d, p, "ff", timeout=30)
    assert res.outcome is Outcome.PLAN and res.check is not None and res.check.ok
    small = to_pddl(*paper_tasks()["swap2"][:2])  # paper-sized tasks too (issue 18: paper p50)
    assert "Completing instantiation" not in translate(small.domain_text, small.problem_text, tmp_path)[2]
    res = planner.plan(*paper_tasks()["swap2"][:2], "auto", timeout=30)
    assert res.outcome is Outcome.PLAN and len(res.steps) == 3


def test_a_search_runs_under_the_requested_memory_cap(tmp_path: Path) -> None:
    t = to_pddl(*towers(9))  # a blind A* here searches for seconds: time to read its limits
    sas = translate(t.domain_text, t.problem_text, tmp_path)[0]
    proc = _spawner(sas, 300)(Step("optimal", "astar(blind())", "blind"), tmp_path / "plan")
    try:
        limits = Path(f"/proc/{proc.pid}/limits").read_text()
    finally:
        proc.kill()
        proc.wait()
    line = next(ln for ln in limits.splitlines() if ln.startswith("Max address space"))
    assert line.split()[3:5] == [str(300 << 20)] * 2  # soft and hard, in bytes
