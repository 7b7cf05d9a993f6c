"""Scene schema: defaults, bundled files and every validation error names field + fix."""

from __future__ import annotations

from pathlib import Path

import pytest

from baxter_sim.scene import DEFAULT_POSITIONS, SceneError, load_scene, parse_scene, scene_path
from iropro_baxter.core import tabletop


def test_defaults_are_the_tabletop_model() -> None:
    s = parse_scene({})
    assert s.positions == tabletop.DEFAULT_POSITIONS and s.table == tabletop.TABLE
    assert dict(s.object_types) == tabletop.OBJECT_TYPES and not s.object_types["ROOF"].flat_top
    assert s.gravity == -9.81 and s.seed == 0


@pytest.mark.parametrize("name,count", [("default", 3), ("six_objects", 6)])
def test_bundled(name: str, count: int) -> None:
    """The bundled scenes state only their objects: table, positions and types are the defaults."""
    s = load_scene(scene_path(name))
    assert len(s.objects) == count
    assert (
        s.positions == DEFAULT_POSITIONS and s.table == tabletop.TABLE and dict(s.object_types) == tabletop.OBJECT_TYPES
    )


def test_overrides_keep_the_type_properties() -> None:
    s = parse_scene({"object_types": {"CUBE": {"dims": [0.06, 0.06, 0.05]}}, "table": {"top_z": -0.25}})
    assert s.object_types["CUBE"].dims == (0.06, 0.06, 0.05)
    assert s.object_types["CUBE"].stackable_on == tabletop.OBJECT_TYPES["CUBE"].stackable_on
    assert s.table.top_z == -0.25 and s.table.size == tabletop.TABLE.size


def test_yaml_on_key_and_placements(tmp_path: Path) -> None:
    f = tmp_path / "s.yaml"
    f.write_text(
        "objects:\n - {name: a, type: CUBE, at: posA}\n - {name: b, type: ROOF, on: a, yaw: 0.5}\n"
        " - {name: c, type: BASE, xy: [0.5, 0.1], color: [1, 0, 0]}\n"
    )
    s = load_scene(f)
    assert s.objects[1].on == "a" and s.objects[1].yaw == 0.5
    assert s.objects[2].xy == (0.5, 0.1) and s.objects[2].color == (1.0, 0.0, 0.0, 1.0)


@pytest.mark.parametrize(
    "scene,needle",
    [
        (
            {"objects": [{"name": "a", "type": "CUBEE", "at": "posA"}]},
            "objects[0].type: 'CUBEE' is not a known type; use one of BASE, CUBE, ROOF",
        ),
        ({"objects": [{"type": "CUBE", "at": "posA"}]}, "objects[0].name: missing"),
        (
            {"objects": [{"name": "a", "type": "CUBE", "at": "posA"}, {"name": "a", "type": "CUBE", "at": "posB"}]},
            "objects[1].name: duplicate 'a'",
        ),
        ({"objects": [{"name": "a", "type": "CUBE", "at": "posZ"}]}, "objects[0].at: 'posZ' is not a position"),
        ({"objects": [{"name": "a", "type": "CUBE"}]}, "objects[0]: give exactly one of at/xy/on"),
        ({"objects": [{"name": "a", "type": "CUBE", "at": "posA", "xy": [0, 0]}]}, "exactly one of at/xy/on"),
        ({"objects": [{"name": "a", "type": "CUBE", "on": "b"}]}, "objects[0].on: 'b' is not an object listed before"),
        ({"objects": [{"name": "a", "type": "CUBE", "xy": [0.1]}]}, "objects[0].xy: expected a list of 2 numbers"),
        ({"objects": [{"name": "a", "type": "CUBE", "at": "posA", "yaw": "x"}]}, "objects[0].yaw: expected a number"),
        (
            {"objects": [{"name": "a", "type": "CUBE", "at": "posA", "colour": [1, 0, 0]}]},
            "objects[0]: unknown key 'colour'",
        ),
        (
            {"objects": [{"name": "a", "type": "CUBE", "at": "posA", "color": [2, 0, 0]}]},
            "objects[0].color: colour components",
        ),
        ({"objects": {"a": 1}}, "objects: expected a list"),
        ({"table": {"size": [0.7, -1]}}, "table.size: all values must be > 0"),
        ({"table": {"top_z": -1.0}}, "table.top_z: -1.0 must be above table.floor_z"),
        ({"table": {"height": 1}}, "table: unknown key 'height'"),
        ({"positions": [{"name": "p", "x": 1}]}, "positions[0].y: missing"),
        ({"positions": [{"name": "p", "x": 1, "y": 0}, {"name": "p", "x": 1, "y": 1}]}, "positions[1].name: duplicate"),
        ({"object_types": {"CUBE": {"shape": "sphere"}}}, "object_types.CUBE.shape: 'sphere' is not a known shape"),
        ({"object_types": {"CUBE": {"mass": 0}}}, "object_types.CUBE.mass: must be > 0"),
        ({"object_types": {"CUBE": {"dims": [1, 1]}}}, "object_types.CUBE.dims: expected a list of 3"),
        ({"seed": -1}, "seed: expected a non-negative integer"),
        ({"jitter": -0.1}, "jitter: must be >= 0"),
        ({"gravity": "down"}, "gravity: expected a number"),
        ({"tabel": {}}, "scene: unknown key 'tabel'"),
    ],
)
def test_validation_errors(scene: dict, needle: str) -> None:
    with pytest.raises(SceneError) as exc:
        parse_scene(scene)
    assert needle in str(exc.value)


def test_custom_type_and_file_prefix(tmp_path: Path) -> None:
    s = parse_scene(
        {"object_types": {"BIG": {"dims": [0.1, 0.1, 0.1]}}, "objects": [{"name": "x", "type": "BIG", "xy": [0.6, 0]}]}
    )
    assert s.object_types["BIG"].shape == "box"
    f = tmp_path / "bad.yaml"
    f.write_text("objects: [{name: a, type: X, at: posA}]\n")
    with pytest.raises(SceneError, match="bad.yaml: objects\\[0\\].type"):
        load_scene(f)
