"""Scenario files: every shipped one parses; mistakes are reported with the field path and fix."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from iropro_testbed.scenario.format import (
    Demonstrate,
    ScenarioError,
    SolveProblem,
    load_scenario,
    parse_literal,
    parse_scenario,
)

SCENARIOS = sorted((Path(__file__).resolve().parents[2] / "scenarios").glob("**/*.yaml"))  # shipped and contrib
GOOD = {
    "name": "t",
    "world": {"scene": {"objects": []}},
    "operations": [
        {
            "demonstrate": {
                "name": "m",
                "arm": "right",
                "steps": [{"gripper": "open"}, {"pose": {"relative_to": "b1", "offset": [0, 0, 0]}}],
            }
        },
        {"solve": {"name": "p", "goals": ["on b1 posB"]}},
    ],
}


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_shipped_scenarios_parse(path: Path) -> None:
    s = load_scenario(path)
    assert s.operations and any(isinstance(o, SolveProblem) for o in s.operations)
    assert s.expect.demonstrations in (None, s.demonstrations)


def test_good_minimal() -> None:
    s = parse_scenario(GOOD)
    assert isinstance(s.operations[0], Demonstrate) and s.demonstrations == 1 and s.edits == 0


def test_expect_diagnosis_takes_one_code_or_a_list() -> None:
    for value, codes in (
        ("out_of_reach", ("out_of_reach",)),
        (["type_mismatch", "no_achiever"], ("type_mismatch", "no_achiever")),
    ):
        solve = {"name": "p", "goals": ["on b1 posB"], "expect_plan": False, "expect_diagnosis": value}
        op = parse_scenario(_with(["operations", 1, "solve"], solve)).operations[1]
        assert isinstance(op, SolveProblem) and op.expect_diagnosis == codes


def _with(path: list, value) -> dict:  # type: ignore[no-untyped-def]
    import copy

    d = copy.deepcopy(GOOD)
    cur = d
    for k in path[:-1]:
        cur = cur[k]
    cur[path[-1]] = value
    return d


@pytest.mark.parametrize(
    "path,value,message",
    [
        (["operations", 0, "demonstrate", "arm"], "middle", "operations[0].demonstrate.arm: 'middle' is not an arm"),
        (["operations", 0, "demonstrate", "name"], "my action", "operations[0].demonstrate.name: 'my action' contains"),
        (["operations", 0, "demonstrate", "steps"], [], "give the demonstration's steps"),
        (["operations", 0, "demonstrate", "steps", 0], {"gripper": "half"}, "use open or close"),
        (["operations", 0, "demonstrate", "steps", 1, "pose", "offset"], [0, 0], "expected [x, y, z]"),
        (["operations", 0, "demonstrate", "steps", 1, "pose", "offset"], [0, 0, float("nan")], "finite number"),
        (["operations", 1, "solve", "goals"], [], "give at least one goal"),
        (["operations", 1, "solve", "goals"], ["onn b1 posB"], "unknown predicate 'onn'"),
        (["operations", 1, "solve", "goals"], ["on b1"], "on takes 2 argument(s)"),
        (["operations", 1, "solve", "goals"], ["on b1 pos/B"], "not a condition"),
        (["operations", 1, "solve", "planner"], "magic", "use auto, ff or optimal"),
        (["operations", 1], {"solve": {"name": "p", "goals": ["on a b"]}, "copy": {}}, "one operation per list item"),
        (
            ["operations", 1, "solve"],
            {"name": "p", "goals": ["on b1 posB"], "expect_plan": False, "expect_diagnosis": ["out_of_rech"]},
            "operations[1].solve.expect_diagnosis[0]: 'out_of_rech' is not a diagnosis code; use one of",
        ),
        (
            ["operations", 1, "solve"],
            {"name": "p", "goals": ["on b1 posB"], "expect_diagnosis": "out_of_reach"},
            "only given when no plan is found; add 'expect_plan: false'",
        ),
        (["world", "seed"], -1, "world.seed"),
        (["world"], {"scene": "x"}, "world.scene: expected a baxter_sim scene"),
        (["operations"], [], "operations: expected a non-empty list"),
    ],
)
def test_errors_name_the_field(path, value, message) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ScenarioError, match=None) as e:
        parse_scenario(_with(path, value))
    assert message in str(e.value), str(e.value)


def test_unknown_keys_and_files(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="unknown key"):
        parse_scenario({**GOOD, "extra": 1})
    big = tmp_path / "big.yaml"
    big.write_text("name: x\n" + "#" * 300_000)
    with pytest.raises(ScenarioError, match="at most"):
        load_scenario(big)
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed")
    with pytest.raises(ScenarioError, match="not valid YAML"):
        load_scenario(bad)
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario(tmp_path / "none.yaml")
    p = tmp_path / "ok.yaml"
    p.write_text(yaml.safe_dump(GOOD))
    assert load_scenario(p).name == "t"


def test_literal_forms() -> None:
    assert str(parse_literal("not clear ?to", "x")) == "not clear ?to"
    assert parse_literal("on c2 c1", "x").args == ("c2", "c1")
