"""tools/trace_releases.py: a release is listed under the arm that carried the object (a suction
run's right arm without --arm), --arm keeps one arm, trace gaps are reported."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("trace_releases", ROOT / "tools" / "trace_releases.py")
assert _spec is not None and _spec.loader is not None
tr = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tr)


def _suction_run() -> list[dict]:
    """The right arm lifts base1 at posA (0.656, -0.33), carries it to posM and lets go; then the
    arm rises and base1 stays. The left arm stays parked. One 2 s gap in the middle."""
    rows, t = [], 0.0
    obj, ee = [0.656, -0.33, -0.2], [0.656, -0.33, -0.18]
    left = [0.6, 0.3, 0.1]

    def row() -> None:
        rows.append(
            {"t": round(t, 2), "objects": {"base1": list(obj)}, "endpoints": {"left": list(left), "right": list(ee)}}
        )

    row()
    for k in range(30):  # carried: up, across, down
        t += 0.1 if k != 15 else 2.0
        step = [0.0, 0.31 / 30, 0.0]
        ee = [ee[i] + step[i] for i in range(3)]
        obj = [obj[i] + step[i] for i in range(3)]
        row()
    for _ in range(40):  # let go: the arm rises, the object stays
        t += 0.1
        ee = [ee[0], ee[1], ee[2] + 0.02]
        row()
    return rows


def test_a_suction_runs_release_is_found_without_choosing_an_arm(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    rows = _suction_run()
    (r,) = tr.releases(rows, "both")
    assert r["arm"] == "right" and r["object"] == "base1" and r["moved_after_mm"] == 0.0
    assert abs(r["let_go_at"][1] - (-0.02)) < 0.001
    assert tr.releases(rows, "left") == []
    (tmp_path / "trace.jsonl").write_text("\n".join(json.dumps(x) for x in rows) + "\n")
    assert tr.main([str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "| right | base1 |" in out
    assert "trace gaps over 0.5 s (releases inside them may be missed): 2.0 s at 1.5 s" in out
    assert tr.main([str(tmp_path), "--arm", "left"]) == 0
    assert "(no release by the left arm in 71 rows)" in capsys.readouterr().out
    assert tr.main([str(tmp_path / "nope")]) == 2
    assert "run the scenario with IROPRO_TRACE=1" in capsys.readouterr().out
