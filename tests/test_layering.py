"""Import rules of the code base, read from the source (every ``import``, lazy ones included).

Why: the layering is what lets the core be unit-tested fast, the GUI run on a real robot without
the emulator, and the test bed stay out of the product. A rule broken by a new import fails here
with the file, the line and the rule, instead of showing up as a missing package on a robot.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

#: (files, forbidden import prefixes, why)
RULES: list[tuple[str, tuple[str, ...], str]] = [
    (
        "iropro_baxter/core",
        (
            "rospy",
            "rosgraph",
            "roslib",
            "pybullet",
            "pybullet_utils",
            "viser",
            "actionlib",
            "baxter_core_msgs",
            "std_msgs",
            "sensor_msgs",
            "geometry_msgs",
            "iropro_msgs",
            "pddl_msgs",
            "tf2_ros",
        ),
        "the core is pure Python: no ROS, no simulator, no GUI toolkit",
    ),
    (
        "iropro_baxter/core",
        (
            "iropro_baxter.robot",
            "iropro_baxter.nodes",
            "iropro_baxter.teaching",
            "iropro_baxter.execution",
            "iropro_baxter.api",
            "iropro_baxter.motion",
            "iropro_baxter.compose",
        ),
        "the core depends on nothing outside it",
    ),
    ("iropro_baxter", ("baxter_sim", "iropro_testbed"), "the product never needs the emulator or the test bed"),
    (
        "gui/iropro_gui",
        ("baxter_sim", "iropro_testbed"),
        "the GUI runs on a real robot without the emulator or the test bed",
    ),
    (
        "iropro_baxter/teaching",
        ("iropro_baxter.robot", "iropro_baxter.motion", "rospy"),
        "teaching depends on the core's ports, not on the ROS adapters or the motion planner",
    ),
    (
        "iropro_baxter/execution",
        ("iropro_baxter.robot", "iropro_baxter.teaching", "iropro_baxter.motion", "rospy"),
        "execution depends on the core's ports (MotionPort included), not on the ROS adapters or the planner",
    ),
    *[
        (where, ("pybullet", "pybullet_utils", "ompl"), "only iropro_baxter/motion uses pybullet and OMPL")
        for where in (
            "iropro_baxter/robot",
            "iropro_baxter/execution",
            "iropro_baxter/teaching",
            "iropro_baxter/nodes",
            "iropro_baxter/compose.py",
            "iropro_baxter/api.py",
        )
    ],
    ("gui/iropro_gui/controller.py", ("viser",), "the GUI controller is unit-tested without viser"),
]


def _imports(path: Path) -> list[tuple[int, str]]:
    """Every imported module of ``path`` as an absolute dotted name, with its line."""
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[0] == "gui":
        parts = parts[1:]
    package = parts[:-1] if parts[-1] != "__init__" else parts[:-1]
    out: list[tuple[int, str]] = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1] if node.level > 1 else package
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.append((node.lineno, mod))
            out += [(node.lineno, f"{mod}.{a.name}") for a in node.names]
    return out


def _files(where: str) -> list[Path]:
    p = ROOT / where
    return [p] if p.is_file() else sorted(p.rglob("*.py"))


def _violations(where: str, forbidden: tuple[str, ...]) -> list[str]:
    bad = []
    for f in _files(where):
        for line, mod in _imports(f):
            if any(mod == x or mod.startswith(x + ".") for x in forbidden):
                bad.append(f"{f.relative_to(ROOT)}:{line} imports {mod}")
    return sorted(set(bad))


@pytest.mark.parametrize("where,forbidden,why", RULES, ids=[f"{r[0]}-{r[1][0]}" for r in RULES])
def test_import_rule(where: str, forbidden: tuple[str, ...], why: str) -> None:
    assert _files(where), f"{where}: no such file or folder (update the rule)"
    bad = _violations(where, forbidden)
    assert not bad, f"{why}:\n" + "\n".join(bad)


def test_rule_checker_catches_a_lazy_import(tmp_path: Path) -> None:
    """The checker sees an import inside a function and resolves relative imports."""
    pkg = ROOT / "iropro_baxter" / "core"
    src = pkg / "_layering_probe.py"
    src.write_text("def f():\n    import rospy\n    from ..robot import limb\n")
    try:
        mods = [m for _, m in _imports(src)]
        assert "rospy" in mods and "iropro_baxter.robot.limb" in mods
        assert _violations("iropro_baxter/core", ("rospy",))
    finally:
        src.unlink()
