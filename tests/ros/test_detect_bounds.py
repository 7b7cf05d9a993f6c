"""/iropro/detect within its bounds (issue 17 item 2), on a simulator of its own (tests/ros/detectkit.py):
wall clock, on-demand rendering only, an empty table.

Before: an empty table gave "perception failed: OpenCV ... cvtColor"; a second concurrent client
took its "newer than" time after waiting for the first; a cloud stamped in the future was
served as fresh; NaN and negative timeouts were not refused; while an arm moved, a render could
be stamped before the request that asked for it (2 of 60 detects waited their full 30 s).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from iropro_testbed.rosproc import PrivateMaster

pytestmark = pytest.mark.ros
HERE = Path(__file__).resolve().parent
POSITIONS = ("posA", "posB", "posC", "posM")


@pytest.fixture(scope="module")
def res(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    work = tmp_path_factory.mktemp("detect_bounds")
    with PrivateMaster(work / "ros") as master:
        out = subprocess.run(
            [sys.executable, str(HERE / "detectkit.py"), str(work)],
            env=master.env,
            capture_output=True,
            text=True,
            timeout=400,
        )
    lines = [line for line in out.stdout.splitlines() if line.startswith("RESULT ")]
    assert lines, (out.stdout + out.stderr)[-4000:]
    return dict(json.loads(lines[-1][7:]))


def test_an_empty_table_is_a_world_with_no_objects_and_every_position_clear(res: dict[str, Any]) -> None:
    e = res["empty"]
    assert e["success"], e["message"]
    assert e["objects"] == [] and e["message"] == "0 object(s)"
    assert {f"clear {p}" for p in POSITIONS} <= set(e["atoms"])


def test_concurrent_requests_are_all_served_fresh_within_their_timeout(res: dict[str, Any]) -> None:
    rs = res["concurrent"]
    assert len(rs) == 6
    for r in rs:
        assert r["success"], r["message"]
        assert r["latency"] < 3.0 + 0.5, r
        assert r["stamp"] >= r["requested"], r  # a cloud newer than this client's own request


def test_nan_and_negative_timeouts_are_refused_and_a_huge_one_is_capped(res: dict[str, Any]) -> None:
    b = res["bad_timeouts"]
    assert not b["nan"]["success"] and "timeout must be" in b["nan"]["message"] and "nan" in b["nan"]["message"]
    assert not b["negative"]["success"] and "got -1.0" in b["negative"]["message"]
    assert b["huge"]["success"], b["huge"]["message"]  # 1e9 s: capped at 30 s, answered at once from the cache


def test_a_cloud_stamped_in_the_future_is_refused_with_a_logged_reason(res: dict[str, Any]) -> None:
    f = res["future"]
    for r in (f["cached"], f["fresh"]):
        assert r["success"], r["message"]
        assert r["objects"] == [], r  # the injected cloud (a block on a table) was not used
        assert r["stamp"] < f["now"] + 1.0, r
    assert "point cloud refused" in res["perception_log"] and "ahead of this node's clock" in res["perception_log"]


def test_renders_asked_for_while_an_arm_moves_are_never_stamped_before_the_request(res: dict[str, Any]) -> None:
    assert res["arm_speed"] > 0.2  # the arm really moved meanwhile
    assert res["renders"]["early"] == [], f"{len(res['renders']['early'])} of 150 renders stamped early"
    lat = [r["latency"] for r in res["moving_detects"]]
    assert all(r["success"] for r in res["moving_detects"]), [r["message"] for r in res["moving_detects"]]
    assert max(lat) < 3.0, lat
