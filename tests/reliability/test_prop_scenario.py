"""Property: a scenario file, whatever it holds, is loaded or refused with one ScenarioError line.

Inputs: the catalogue's valid scenario with one value anywhere replaced by a random YAML value
(huge integers, NaN, booleans, lists, mappings with integer or boolean keys...), its text with
YAML syntax spliced in (anchors, aliases, tags, brackets, control characters), arbitrary text and
arbitrary bytes. ``load_scenario`` (what ``iropro check`` and ``iropro run`` call) must raise
nothing but :class:`ScenarioError`, whose message is one line starting with the file's path;
``parse_scene`` (the simulator's scene reader) nothing but :class:`SceneError`.
"""

from __future__ import annotations

import copy
import tempfile
from pathlib import Path
from typing import Any

import yaml
from hypothesis import given
from hypothesis import strategies as st
from test_bad_inputs_cli import VALID

from baxter_sim.scene import SceneError, parse_scene
from iropro_testbed.scenario.format import ScenarioError, load_scenario

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**400), 10**400),
    st.integers(-5, 5),
    st.floats(allow_nan=True),
    st.text(max_size=12),
    st.sampled_from(
        [
            "no",
            "false",
            "yes",
            "on",
            "1e308",
            "CUBE",
            "posA",
            "a b)",
            "house\n",
            "left",
            "open",
            "on base1 posB",
            "base",
        ]
    ),
)
yaml_values = st.recursive(
    scalars,
    lambda inner: (
        st.lists(inner, max_size=3)
        | st.dictionaries(st.one_of(st.text(max_size=6), st.integers(-3, 3), st.booleans()), inner, max_size=3)
    ),
    max_leaves=6,
)


def _replace(doc: Any, path: list[int], value: Any) -> Any:
    """``doc`` with the node reached by following ``path`` (indices modulo each level's size)
    replaced by ``value``; a path through a scalar stops there."""
    doc = copy.deepcopy(doc)
    if not path:
        return value
    node = doc
    for k in path[:-1]:
        if isinstance(node, dict) and node:
            node = node[list(node)[k % len(node)]]
        elif isinstance(node, list) and node:
            node = node[k % len(node)]
        else:
            break
    if isinstance(node, dict) and node:
        node[list(node)[path[-1] % len(node)]] = value
    elif isinstance(node, list) and node:
        node[path[-1] % len(node)] = value
    return doc


def _refusal(data: bytes) -> tuple[str, str]:
    """("", "") when ``data`` loads as a scenario, else (the file's path, the refusal message)."""
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "s.yaml"
        path.write_bytes(data)
        try:
            load_scenario(path)
        except ScenarioError as e:
            return str(path), str(e)
    return "", ""


def _one_line_naming(path: str, msg: str) -> bool:
    """A refusal is one short line that names the file once."""
    return msg.startswith(f"{path}: ") and msg.count(path) == 1 and "\n" not in msg and len(msg) < 600


@given(st.lists(st.integers(0, 30), max_size=7), yaml_values)
def test_a_value_replaced_anywhere_is_loaded_or_refused_in_one_line(path: list[int], value: Any) -> None:
    where, msg = _refusal(yaml.safe_dump(_replace(VALID, path, value), allow_unicode=True).encode())
    assert not msg or _one_line_naming(where, msg), msg[:600]


SPLICES = [
    "[",
    "]",
    "{",
    "}",
    ": ",
    "- ",
    "&a ",
    "*a",
    "<<: *a",
    "!!python/name:os.system ",
    "!!binary ",
    "'",
    '"',
    "\n  ",
    "\t",
    "\x00",
    "\x85",
    "é",
    "? ",
    "---\n",
    "%YAML 1.1\n",
    "|\n",
    "1e308",
    "0x",
    "~",
    "null",
]


@st.composite
def spliced(draw: st.DrawFn) -> bytes:
    text = yaml.safe_dump(VALID, sort_keys=False)
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        j = draw(st.integers(i, min(len(text), i + 30)))
        text = text[:i] + draw(st.sampled_from(SPLICES + [""])) + text[j:]
    return text.encode("utf-8", "surrogatepass")


@given(
    st.one_of(
        spliced(), st.text(max_size=300).map(lambda t: t.encode("utf-8", "surrogatepass")), st.binary(max_size=200)
    )
)
def test_any_text_or_bytes_is_loaded_or_refused_in_one_line(data: bytes) -> None:
    where, msg = _refusal(data)
    assert not msg or _one_line_naming(where, msg), msg[:600]


SCENE = {
    "positions": [{"name": "posA", "x": 0.6, "y": 0.2}, {"name": "posB", "x": 0.7, "y": -0.1}],
    "object_types": {"CUBE": {"dims": [0.06, 0.06, 0.05], "mass": 0.1, "color": [1, 0, 0]}},
    "objects": [
        {"name": "b1", "type": "BASE", "at": "posA"},
        {"name": "c1", "type": "CUBE", "on": "b1"},
        {"name": "c2", "type": "CUBE", "xy": [0.7, 0.0], "yaw": 0.3},
    ],
    "table": {"size": [0.7, 1.5], "top_z": -0.22},
    "seed": 1,
    "jitter": 0.01,
    "gravity": -9.81,
}


@given(st.lists(st.integers(0, 30), max_size=6), yaml_values)
def test_parse_scene_raises_only_scene_errors(path: list[int], value: Any) -> None:
    try:
        parse_scene(_replace(SCENE, path, value))
    except SceneError as e:
        assert "\n" not in str(e) and len(str(e)) < 600, str(e)[:600]


def test_the_unchanged_inputs_are_accepted() -> None:
    """The control case: without a replacement both documents are valid."""
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "s.yaml"
        path.write_text(yaml.safe_dump(VALID))
        assert load_scenario(path).name == VALID["name"]
    assert len(parse_scene(SCENE).objects) == 3
