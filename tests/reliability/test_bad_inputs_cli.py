"""Bad-input catalogue, scenario-file and CLI rows.

Scenario rows write a file that differs from a valid scenario in one place and load it with
``load_scenario`` (what ``iropro check`` and ``iropro run`` do first): the error must name the
field path and the fix. CLI rows call ``iropro``'s ``main`` in-process: exit status 2 and the
message on stderr, and no scenario is ever started.
"""

from __future__ import annotations

import copy
import os
import re
import time
from pathlib import Path
from typing import Any, Callable

import badkit as K
import pytest
import yaml

from iropro_testbed import cli
from iropro_testbed.scenario.format import MAX_FILE_BYTES, ScenarioError, load_scenario

VALID: dict[str, Any] = {
    "name": "move-it",
    "world": {"scene": {"objects": [{"name": "base1", "type": "BASE", "at": "posA"}]}, "seed": 0},
    "operations": [
        {
            "demonstrate": {
                "name": "move-suction",
                "arm": "right",
                "steps": [
                    {"gripper": "open"},
                    {"pose": {"relative_to": "base1", "offset": [0, 0, 0.0]}},
                    {"gripper": "close"},
                    {"pose": {"relative_to": "posM", "offset": [0, 0, 0.05]}},
                    {"gripper": "open"},
                ],
            }
        },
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


def _ok() -> str:
    return yaml.safe_dump(VALID, sort_keys=False)


#: 349 bytes that expand to 9**7 (4.8 million) strings when aliases are followed.
ALIAS_BOMB = "".join(f"{k}: &{k} [{', '.join([f'*{p}'] * 9)}]\n" for p, k in zip("abcdef", "bcdefg"))
ALIAS_BOMB = 'a: &a ["x", "x", "x", "x", "x", "x", "x", "x", "x"]\n' + ALIAS_BOMB + "name: [*g]\n"


SCENARIO_ROWS = [
    pytest.param(
        text("name: big\n" + "#" * (MAX_FILE_BYTES + 1)),
        ["bytes", f"at most {MAX_FILE_BYTES} bytes"],
        id="scenario-oversized",
    ),
    pytest.param(text("name: [unclosed\n"), ["not valid YAML", "line"], id="scenario-not-yaml"),
    pytest.param(
        text("name: !!python/object/apply:os.system ['touch /tmp/pwned']\n"),
        ["not valid YAML"],
        id="scenario-python-tag",
    ),
    pytest.param(text("- name: a\n"), ["expected a mapping", "got list"], id="scenario-not-a-mapping"),
    pytest.param(
        changed(lambda d: d.update(nme="x")), ["unknown key(s) ['nme']", "allowed:"], id="scenario-unknown-key"
    ),
    pytest.param(
        changed(lambda d: d.update(name="runs/../x")),
        ["name", "'/'", "use only letters"],
        id="scenario-name-path-separator",
    ),
    pytest.param(
        changed(lambda d: demo(d).update(name="move)")),
        ["operations[0].demonstrate.name", "')'"],
        id="scenario-action-name-pddl-syntax",
    ),
    pytest.param(
        changed(lambda d: demo(d).update(arm="middle")),
        ["operations[0].demonstrate.arm", "use left (claw) or right"],
        id="scenario-unknown-arm",
    ),
    pytest.param(
        changed(lambda d: demo(d)["steps"][1]["pose"].update(offset=[0, float("nan"), 0])),
        ["steps[1].pose.offset", "finite number"],
        id="scenario-nan-offset",
    ),
    pytest.param(
        changed(lambda d: demo(d)["steps"][1]["pose"].update(yaw=float("inf"))),
        ["steps[1].pose.yaw", "finite number"],
        id="scenario-inf-yaw",
    ),
    pytest.param(
        changed(lambda d: demo(d)["steps"][0].update(gripper="half")),
        ["steps[0].gripper", "use open or close"],
        id="scenario-unknown-gripper-command",
    ),
    pytest.param(
        changed(lambda d: solve(d).update(goals=[])), ["solve.goals", "at least one goal"], id="scenario-empty-goals"
    ),
    pytest.param(
        changed(lambda d: solve(d).update(goals=["above base1 posB"])),
        ["goals[0]", "unknown predicate 'above'"],
        id="scenario-unknown-predicate",
    ),
    pytest.param(
        changed(lambda d: solve(d).update(goals=["on base1"])),
        ["goals[0]", "on takes 2 argument(s)"],
        id="scenario-goal-wrong-arity",
    ),
    pytest.param(
        changed(lambda d: solve(d).update(goals=["on base1 (posB)"])),
        ["goals[0]", "not a condition", "'on obj1 posa'"],
        id="scenario-goal-pddl-syntax",
    ),
    pytest.param(
        changed(lambda d: solve(d).update(planner="fastest")),
        ["solve.planner", "use auto, ff or optimal"],
        id="scenario-unknown-planner",
    ),
    pytest.param(
        changed(lambda d: solve(d).update(expect_length=-1)),
        ["expect_length", "non-negative whole"],
        id="scenario-negative-length",
    ),
    pytest.param(
        changed(lambda d: d["operations"][1]["change_type"].update(type="cylinder")),
        ["change_type.type", "'cylinder' is not a type", "use one of"],
        id="scenario-unknown-type",
    ),
    pytest.param(
        changed(lambda d: d["world"]["scene"]["objects"][0].update(type="CUBEE")),
        ["world.scene.objects[0].type", "use one of", "CUBE"],
        id="scenario-scene-unknown-object-type",
    ),
    pytest.param(
        changed(
            lambda d: d["world"]["scene"]["objects"].append({"name": "c1", "type": "CUBE", "xy": [0.7, float("nan")]})
        ),
        ["world.scene.objects[1].xy[1]", "finite number"],
        id="scenario-scene-nan-position",
    ),
    pytest.param(
        changed(lambda d: d.update(operations=[])), ["operations", "non-empty list"], id="scenario-no-operations"
    ),
    pytest.param(
        changed(lambda d: d["operations"][0].update(solve=copy.deepcopy(solve(d)))),
        ["operations[0]", "one operation per list item"],
        id="scenario-two-operations-in-one-item",
    ),
    pytest.param(
        changed(lambda d: d["world"].update(seed=-3)),
        ["world.seed", "non-negative whole number"],
        id="scenario-negative-seed",
    ),
    pytest.param(
        changed(lambda d: d["expect"].update(demonstrations="one")),
        ["expect.demonstrations", "non-negative whole number"],
        id="scenario-expect-not-a-number",
    ),
    # issue 17: each of these was a traceback, a wrong reading or a slow "ok"
    pytest.param(
        text(_ok().replace("move-it", "caf\xe9").encode("latin-1")),
        ["byte 0xe9 at line 1", "not UTF-8", "save the file as UTF-8"],
        id="scenario-latin1-byte",
    ),
    pytest.param(
        text("name: " + "[" * 2000),
        ["not valid YAML", "nested more than 50 levels"],
        id="scenario-2000-nested-brackets",
    ),
    pytest.param(
        text(ALIAS_BOMB),
        ["not valid YAML", "anchors and aliases", "write each value out"],
        id="scenario-yaml-alias-bomb",
    ),
    pytest.param(text(_ok() + "1: x\nnme: y\n"), ["key 1 is not a name", "use one of"], id="scenario-int-key"),
    pytest.param(text(_ok() + "yes: 1\n"), ["key True", "yes/no/on/off", "quote the key"], id="scenario-boolean-key"),
    pytest.param(
        changed(lambda d: d["world"]["scene"]["objects"][0].update(type=["CUBE"])),
        ["world.scene.objects[0].type", "['CUBE'] is not a known type", "use one of"],
        id="scenario-scene-type-is-a-list",
    ),
    pytest.param(
        changed(lambda d: d["world"]["scene"].update(object_types={1: {"dims": [0.1, 0.1, 0.1]}})),
        ["world.scene.object_types key 1", "expected a name (text)"],
        id="scenario-scene-type-name-int",
    ),
    pytest.param(
        changed(lambda d: solve(d).update(expect_plan="no")),
        ["solve.expect_plan", "expected true or false", "'no'"],
        id="scenario-expect-plan-text-no",
    ),
    pytest.param(
        changed(lambda d: d["expect"].update(goal_perceived="false")),
        ["expect.goal_perceived", "expected true or false", "no quotes"],
        id="scenario-goal-perceived-text",
    ),
    pytest.param(
        changed(lambda d: d["world"]["scene"]["objects"][0].update(name=["base1"])),
        ["world.scene.objects[0].name", "expected a name (text)", "got list"],
        id="scenario-scene-name-list",
    ),
    pytest.param(
        changed(lambda d: d["world"]["scene"]["objects"][0].update(name=7)),
        ["world.scene.objects[0].name", "expected a name (text)", "got int"],
        id="scenario-scene-name-number",
    ),
    pytest.param(
        changed(lambda d: d["world"]["scene"]["objects"][0].update(name="a b)")),
        ["world.scene.objects[0].name", "' ' ')'", "use only letters"],
        id="scenario-scene-name-pddl-syntax",
    ),
    pytest.param(
        changed(lambda d: d["world"]["scene"].update(positions=[{"name": "pos A", "x": 0.6, "y": 0.1}])),
        ["world.scene.positions[0].name", "' '", "use only letters"],
        id="scenario-scene-position-name-space",
    ),
    pytest.param(
        changed(lambda d: d["operations"].insert(1, {"edit": {"action": "move-suction"}})),
        ["operations[1].edit", "changes nothing", "add_preconditions"],
        id="scenario-empty-edit",
    ),
    pytest.param(
        text(re.sub(r"offset:\n\s*- 0\n\s*- 0\n\s*- 0.0\n", "offset: [0, 0, 1e308]\n", _ok(), count=1)),
        ["steps[1].pose.offset", "1e+308 m is out of range", "-2 to 2 m"],
        id="scenario-offset-1e308",
    ),
    pytest.param(
        changed(lambda d: demo(d)["steps"][1]["pose"].update(offset=[0, 10**400, 0])),
        ["steps[1].pose.offset", "finite number", "401-digit number"],
        id="scenario-offset-400-digits",
    ),
    pytest.param(
        changed(lambda d: d["world"]["scene"]["objects"].append({"name": "c1", "type": "CUBE", "xy": [10**400, 0.0]})),
        ["world.scene.objects[1].xy[0]", "finite number"],
        id="scenario-scene-xy-400-digits",
    ),
    pytest.param(
        changed(lambda d: d["world"]["scene"].update(object_types={"CUBE": {"dims": [1e308, 0.1, 0.1]}})),
        ["object_types.CUBE.dims[0]", "out of range", "-2 to 2"],
        id="scenario-scene-dims-1e308",
    ),
    pytest.param(
        text("name: a\n  bad: [\n"),
        ["not valid YAML at line 2, column", "mapping values are not allowed"],
        id="scenario-yaml-error-one-line",
    ),
    pytest.param(
        changed(lambda d: d.update(description=["a", "list"])),
        ["description", "expected text"],
        id="scenario-description-not-text",
    ),
    pytest.param(
        changed(lambda d: d["world"].update(seed=2**40)), ["world.seed", "up to 2147483647"], id="scenario-seed-too-big"
    ),
    pytest.param(
        changed(lambda d: d["operations"][1]["change_type"].update(type=["object"])),
        ["change_type.type", "is not a type", "use one of"],
        id="scenario-change-type-list",
    ),
]


@pytest.mark.parametrize("make,words", SCENARIO_ROWS)
def test_bad_scenario_file(tmp_path: Path, make: Callable[[Path], Path], words: list[str]) -> None:
    path = make(tmp_path / "s.yaml")
    msg = K.raises_saying(ScenarioError, lambda: load_scenario(path), *words)
    assert "\n" not in msg and msg.startswith(f"{path}: ") and msg.count(str(path)) == 1, msg  # one line, path once


def test_the_alias_bomb_is_refused_at_once(tmp_path: Path) -> None:
    """Before: 26 s and 0.5 GB, then "ok"."""
    path = text(ALIAS_BOMB)(tmp_path / "s.yaml")
    t0 = time.monotonic()
    with pytest.raises(ScenarioError, match="aliases"):
        load_scenario(path)
    assert time.monotonic() - t0 < 1.0 and len(ALIAS_BOMB) < 400


def test_valid_scenario_loads(tmp_path: Path) -> None:
    """The control case: the unchanged file is accepted (so each row fails for its one change)."""
    s = load_scenario(changed(lambda d: None)(tmp_path / "s.yaml"))
    assert s.demonstrations == 1 and len(s.operations) == 3


def _valid(tmp: Path) -> str:
    return str(changed(lambda d: None)(tmp / "ok.yaml"))


CLI_ROWS = [
    pytest.param(
        lambda t: ["check", str(t / "missing.yaml")], ["no such scenario file", "check the path"], id="cli-missing-file"
    ),
    pytest.param(lambda t: ["check", str(t)], ["is a folder", "give a scenario file"], id="cli-folder-not-file"),
    pytest.param(
        lambda t: ["check", str(changed(lambda d: demo(d).update(arm="up"))(t / "bad.yaml"))],
        ["bad.yaml", "operations[0].demonstrate.arm", "use left"],
        id="cli-invalid-scenario",
    ),
    pytest.param(lambda t: ["run", _valid(t), "--repeat", "0"], ["--repeat must be at least 1"], id="cli-repeat-zero"),
    pytest.param(lambda t: ["run", _valid(t), "--seed", "-1"], ["--seed must be 0 or more"], id="cli-negative-seed"),
    pytest.param(
        lambda t: ["run", _valid(t), "--repeat", "many"],
        ["--repeat", "invalid int value"],
        id="cli-repeat-not-a-number",
    ),
    pytest.param(lambda t: ["teach", _valid(t)], ["invalid choice: 'teach'", "run", "check"], id="cli-unknown-command"),
    pytest.param(
        lambda t: ["check", _fifo(t)],
        ["pipe", "is a fifo", "not a regular file", "give a scenario file"],
        id="cli-fifo-not-a-file",
    ),
    pytest.param(
        lambda t: ["check", "/dev/zero"], ["/dev/zero", "character device", "not a regular file"], id="cli-dev-zero"
    ),
    pytest.param(
        lambda t: ["run", _valid(t), "--seed", "2147483647", "--repeat", "2"],
        ["seed would be 2147483648", "seeds go up to 2147483647"],
        id="cli-seed-too-big",
    ),
    pytest.param(
        lambda t: ["run", _valid(t), "--repeat", "100000"], ["--repeat must be at most 1000"], id="cli-repeat-too-many"
    ),
    pytest.param(
        lambda t: ["check", str(text("- a\n")(t / "list.yaml"))],
        ["list.yaml: expected a mapping", "at the top of the file"],
        id="cli-path-printed-once",
    ),
]


def _fifo(t: Path) -> str:
    os.mkfifo(t / "pipe")
    return str(t / "pipe")


@pytest.mark.parametrize("argv,words", CLI_ROWS)
def test_bad_command_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: Callable[[Path], list[str]], words: list[str]
) -> None:
    args = argv(tmp_path)
    try:
        code = cli.main(args)
    except SystemExit as e:  # argparse's own refusals
        code = e.code
    out = capsys.readouterr()
    assert code == 2
    assert "running" not in out.err  # nothing was started
    K.assert_says(out.err, *words)
    if not out.err.startswith("usage:"):  # our own refusals: one line, each path once
        assert out.err.count("\n") == 1 and all(out.err.count(f"{a}:") <= 1 for a in args if "/" in a), out.err
