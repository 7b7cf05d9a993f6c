"""iropro_baxter.motion may use pybullet and OMPL, never ROS or the simulator/test bed."""

from __future__ import annotations

import ast
from pathlib import Path

MOTION = Path(__file__).resolve().parents[2] / "iropro_baxter" / "motion"
FORBIDDEN = ("rospy", "rosgraph", "actionlib", "baxter_sim", "iropro_testbed", "viser")


def test_motion_imports_no_ros_and_no_simulator() -> None:
    files = sorted(MOTION.rglob("*.py"))
    assert files
    bad = []
    for f in files:
        for node in ast.walk(ast.parse(f.read_text())):
            names = (
                [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else ([node.module or ""] if isinstance(node, ast.ImportFrom) and not node.level else [])
            )
            bad += [f"{f.name}: {n}" for n in names if n.split(".")[0] in FORBIDDEN]
    assert not bad, bad
