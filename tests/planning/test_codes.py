"""Named protocol codes: Fast Downward's exit codes, the worker's status words, outcomes and
diagnosis kinds, with the serialized forms (JSON lines, ROS fields) unchanged."""

from __future__ import annotations

import ast
import importlib.util
import json
from pathlib import Path

import pytest

from iropro_baxter.core.planning import FindingCode, FixKind, Outcome
from iropro_baxter.core.planning.backends import _raw
from iropro_baxter.core.planning.codes import MEMORY_CODES, TIMEOUT_CODES, UNSOLVABLE_CODES, FDExitCode, WorkerStatus
from iropro_baxter.core.planning.worker import _phase_status


def _upstream_returncodes() -> dict[str, int]:
    """NAME = int constants of the installed Fast Downward's driver/returncodes.py."""
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        pytest.skip("up-fast-downward is not installed")
    path = Path(list(spec.submodule_search_locations)[0]) / "downward" / "driver" / "returncodes.py"
    tree = ast.parse(path.read_text())
    return {
        t.id: n.value.value
        for n in tree.body
        if isinstance(n, ast.Assign) and isinstance(n.value, ast.Constant) and isinstance(n.value.value, int)
        for t in n.targets
        if isinstance(t, ast.Name)
    }


def test_exit_codes_are_fast_downwards_own() -> None:
    upstream = _upstream_returncodes()
    assert upstream, "no constants read from returncodes.py"
    assert {c.name: c.value for c in FDExitCode} == upstream


@pytest.mark.parametrize(
    "code,plan_written,status",
    [
        (None, False, WorkerStatus.TIMEOUT),  # killed on its deadline
        (0, True, WorkerStatus.PLAN),
        (0, False, WorkerStatus.ERROR),  # success without a plan file: not a plan
        (10, False, WorkerStatus.UNSOLVABLE),
        (11, False, WorkerStatus.UNSOLVABLE),
        (12, False, WorkerStatus.INCOMPLETE),
        (13, False, WorkerStatus.ERROR),
        (20, False, WorkerStatus.MEMORY),
        (22, False, WorkerStatus.MEMORY),
        (21, False, WorkerStatus.TIMEOUT),
        (23, False, WorkerStatus.TIMEOUT),
        (24, False, WorkerStatus.TIMEOUT),
        (32, False, WorkerStatus.ERROR),
        (33, False, WorkerStatus.ERROR),
        (-9, False, WorkerStatus.ERROR),  # killed by a signal
    ],
)
def test_phase_status_from_exit_code(
    tmp_path: Path, code: int | None, plan_written: bool, status: WorkerStatus
) -> None:
    plan = tmp_path / "plan_ff"
    if plan_written:
        plan.write_text("(move a b c)\n; cost = 1 (unit cost)\n")
    assert _phase_status(code, plan) is status


def test_code_groups_use_the_upstream_names() -> None:
    assert UNSOLVABLE_CODES == {FDExitCode.TRANSLATE_UNSOLVABLE, FDExitCode.SEARCH_UNSOLVABLE} == {10, 11}
    assert TIMEOUT_CODES == {21, 23, 24} and MEMORY_CODES == {20, 22}


def test_serialized_forms_are_the_old_words() -> None:
    """JSON lines between worker and client, the ROS ``outcome`` field and diagnosis_json."""
    assert (
        json.dumps({"status": WorkerStatus.PLAN, "code": FDExitCode.SEARCH_UNSOLVABLE})
        == '{"status": "plan", "code": 11}'
    )
    assert [o.value for o in Outcome] == [
        "plan",
        "goal_already_true",
        "unsolvable",
        "timeout",
        "pddl_error",
        "invalid_plan",
        "cancelled",
        "error",
    ]
    assert f"{Outcome.GOAL_TRUE}" == "goal_already_true" and Outcome("timeout") is Outcome.TIMEOUT
    assert {k.value for k in FixKind} == {
        "add_precondition",
        "remove_precondition",
        "change_parameter_type",
        "add_fact",
        "teach_action",
        "remove_goal",
    }
    assert FindingCode("blocked_precondition") is FindingCode.BLOCKED_PRECONDITION


def test_client_reads_worker_answers_into_statuses() -> None:
    r = _raw({"status": "unsolvable", "phases": [{"search": "astar(blind())", "seconds": 0.25}], "translate_s": 0.1})
    assert r.status is WorkerStatus.UNSOLVABLE and r.search == "astar(blind())" and r.search_s == 0.25
    odd = _raw({"status": "maybe"})
    assert odd.status is WorkerStatus.ERROR and "unknown status 'maybe'" in odd.message


def test_diagnosis_json_keeps_the_dataclass_shape() -> None:
    """diagnosis_json was ``asdict(diagnosis)`` with the literal as text; it still is, field by field."""
    from dataclasses import asdict

    from paper_tasks import unsolvable_house

    from iropro_baxter.core.planning import diagnose

    diag = diagnose(*unsolvable_house())
    old = asdict(diag)
    for f_old, f in zip(old["findings"], diag.findings):
        for x_old, x in zip(f_old["fixes"], f.fixes):
            x_old["literal"] = None if x.literal is None else str(x.literal)
    assert json.dumps(diag.to_dict()) == json.dumps(old)
    assert any(x["literal"] == "(stackable cube1 roof1)" for f in old["findings"] for x in f["fixes"])
