"""Bad-input catalogue, scenario-file and CLI rows.

Scenario rows write a file that differs from a valid scenario in one place and load it with
``load_scenario`` (what ``iropro check`` and ``iropro run`` do first): the error must name the
field path and the fix. CLI rows call ``iropro``'s ``main`` in-process: exit status 2 and the
message on stderr, and no scenario is ever started.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any, Callable

import pytest
import yaml

import badkit as K
from iropro_testbed import cli
from iropro_testbed.scenario.format import MAX_FILE_BYTES, ScenarioError, load_scenario

VALID: dict[str, Any] = {
    "name": "move-it",
    "world": {"scene": {"objects": [{"name": "base1", "type": "BASE", "at": "posA"}]}, "seed": 0},
    "operations": [
        {"demonstrate": {"name": "move-suction", "arm": "right", "steps": [
            {"gripper": "open"}, {"pose": {"relative_to": "base1", "offset": [0, 0, 0.0]}}, {"gripper": "close"},
            {"pose": {"relative_to": "posM", "offset": [0, 0, 0.05]}}, {"gripper": "open"}]}},
        {"change_type": {"action": "move-suction", "parameter": "obj", "type": "object"}},
        {"solve": {"name": "to-posB", "goals": ["on base1 posB"], "expect_length": 1}},
    ],
    "expect": {"demonstrations": 1},
}


def changed(fn: Callable[[dict], None]) -> Callable[[Path], Path]:
    """A scenario file equal to VALID except for what ``fn`` changes."""
    def make(p: Path) -> Path:
        d = copy.deepcopy(VALID)
        fn(d)
        p.write_text(yaml.safe_dump(d, sort_keys=False))
        return p
    return make


def text(t: str | bytes) -> Callable[[Path], Path]:
    def make(p: Path) -> Path:
        p.write_bytes(t if isinstance(t, bytes) else t.encode())
        return p
    return make


def demo(d: dict) -> dict:
    return d["operations"][0]["demonstrate"]


def solve(d: dict) -> dict:
    return d["operations"][2]["solve"]


SCENARIO_ROWS = [
    pytest.param(text("name: big\n" + "#" * (MAX_FILE_BYTES + 1)), ["bytes", f"at most {MAX_FILE_BYTES} bytes"],
                 id="scenario-oversized"),
    pytest.param(text("name: [unclosed\n"), ["not valid YAML", "line"], id="scenario-not-yaml"),
    pytest.param(text("name: !!python/object/apply:os.system ['touch /tmp/pwned']\n"), ["not valid YAML"],
                 id="scenario-python-tag"),
    pytest.param(text("- name: a\n"), ["expected a mapping", "got list"], id="scenario-not-a-mapping"),
    pytest.param(changed(lambda d: d.update(nme="x")), ["unknown key(s) ['nme']", "allowed:"],
                 id="scenario-unknown-key"),
    pytest.param(changed(lambda d: d.update(name="runs/../x")), ["name", "'/'", "use only letters"],
                 id="scenario-name-path-separator"),
    pytest.param(changed(lambda d: demo(d).update(name="move)")), ["operations[0].demonstrate.name", "')'"],
                 id="scenario-action-name-pddl-syntax"),
    pytest.param(changed(lambda d: demo(d).update(arm="middle")), ["operations[0].demonstrate.arm",
                                                                  "use left (claw) or right"],
                 id="scenario-unknown-arm"),
    pytest.param(changed(lambda d: demo(d)["steps"][1]["pose"].update(offset=[0, float("nan"), 0])),
                 ["steps[1].pose.offset", "finite number"], id="scenario-nan-offset"),
    pytest.param(changed(lambda d: demo(d)["steps"][1]["pose"].update(yaw=float("inf"))),
                 ["steps[1].pose.yaw", "finite number"], id="scenario-inf-yaw"),
    pytest.param(changed(lambda d: demo(d)["steps"][0].update(gripper="half")), ["steps[0].gripper",
                                                                                "use open or close"],
                 id="scenario-unknown-gripper-command"),
    pytest.param(changed(lambda d: solve(d).update(goals=[])), ["solve.goals", "at least one goal"],
                 id="scenario-empty-goals"),
    pytest.param(changed(lambda d: solve(d).update(goals=["above base1 posB"])), ["goals[0]",
                                                                                 "unknown predicate 'above'"],
                 id="scenario-unknown-predicate"),
    pytest.param(changed(lambda d: solve(d).update(goals=["on base1"])), ["goals[0]", "on takes 2 argument(s)"],
                 id="scenario-goal-wrong-arity"),
    pytest.param(changed(lambda d: solve(d).update(goals=["on base1 (posB)"])), ["goals[0]", "not a condition",
                                                                                "'on obj1 posa'"],
                 id="scenario-goal-pddl-syntax"),
    pytest.param(changed(lambda d: solve(d).update(planner="fastest")), ["solve.planner", "use auto, ff or optimal"],
                 id="scenario-unknown-planner"),
    pytest.param(changed(lambda d: solve(d).update(expect_length=-1)), ["expect_length", "non-negative whole"],
                 id="scenario-negative-length"),
    pytest.param(changed(lambda d: d["operations"][1]["change_type"].update(type="cylinder")),
                 ["change_type.type", "'cylinder' is not a type", "use one of"], id="scenario-unknown-type"),
    pytest.param(changed(lambda d: d["world"]["scene"]["objects"][0].update(type="CUBEE")),
                 ["world.scene.objects[0].type", "use one of", "CUBE"], id="scenario-scene-unknown-object-type"),
    pytest.param(changed(lambda d: d["world"]["scene"]["objects"].append({"name": "c1", "type": "CUBE",
                                                                        "xy": [0.7, float("nan")]})),
                 ["world.scene.objects[1].xy[1]", "finite number"], id="scenario-scene-nan-position"),
    pytest.param(changed(lambda d: d.update(operations=[])), ["operations", "non-empty list"],
                 id="scenario-no-operations"),
    pytest.param(changed(lambda d: d["operations"][0].update(solve=solve(d))), ["operations[0]",
                                                                              "one operation per list item"],
                 id="scenario-two-operations-in-one-item"),
    pytest.param(changed(lambda d: d["world"].update(seed=-3)), ["world.seed", "non-negative whole number"],
                 id="scenario-negative-seed"),
    pytest.param(changed(lambda d: d["expect"].update(demonstrations="one")),
                 ["expect.demonstrations", "non-negative whole number"], id="scenario-expect-not-a-number"),
]


@pytest.mark.parametrize("make,words", SCENARIO_ROWS)
def test_bad_scenario_file(tmp_path: Path, make: Callable[[Path], Path], words: list[str]) -> None:
    path = make(tmp_path / "s.yaml")
    K.raises_saying(ScenarioError, lambda: load_scenario(path), *words)


def test_valid_scenario_loads(tmp_path: Path) -> None:
    """The control case: the unchanged file is accepted (so each row fails for its one change)."""
    s = load_scenario(changed(lambda d: None)(tmp_path / "s.yaml"))
    assert s.demonstrations == 1 and len(s.operations) == 3


def _valid(tmp: Path) -> str:
    return str(changed(lambda d: None)(tmp / "ok.yaml"))


CLI_ROWS = [
    pytest.param(lambda t: ["check", str(t / "missing.yaml")], ["no such scenario file", "check the path"],
                 id="cli-missing-file"),
    pytest.param(lambda t: ["check", str(t)], ["is a folder", "give a scenario file"], id="cli-folder-not-file"),
    pytest.param(lambda t: ["check", str(changed(lambda d: demo(d).update(arm="up"))(t / "bad.yaml"))],
                 ["bad.yaml", "operations[0].demonstrate.arm", "use left"], id="cli-invalid-scenario"),
    pytest.param(lambda t: ["run", _valid(t), "--repeat", "0"], ["--repeat must be at least 1"],
                 id="cli-repeat-zero"),
    pytest.param(lambda t: ["run", _valid(t), "--seed", "-1"], ["--seed must be 0 or more"], id="cli-negative-seed"),
    pytest.param(lambda t: ["run", _valid(t), "--repeat", "many"], ["--repeat", "invalid int value"],
                 id="cli-repeat-not-a-number"),
    pytest.param(lambda t: ["teach", _valid(t)], ["invalid choice: 'teach'", "run", "check"],
                 id="cli-unknown-command"),
]


@pytest.mark.parametrize("argv,words", CLI_ROWS)
def test_bad_command_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: Callable[[Path], list[str]],
                          words: list[str]) -> None:
    try:
        code = cli.main(argv(tmp_path))
    except SystemExit as e:  # argparse's own refusals
        code = e.code
    out = capsys.readouterr()
    assert code == 2
    assert "running" not in out.err  # nothing was started
    K.assert_says(out.err, *words)
