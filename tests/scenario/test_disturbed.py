"""'Nothing else is disturbed': the pure comparison over fake ground truth before/after a step."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

from iropro_baxter.core.geometry import quat_from_euler
from iropro_baxter.core.tabletop import TABLE
from iropro_testbed.cli import disturbed_cell
from iropro_testbed.scenario.disturbed import (
    Disturbance,
    DisturbanceWatch,
    Frame,
    ObjectPose,
    compare,
    nearest_object,
    relocated_parameters,
    riders,
    tilt_deg,
)
from iropro_testbed.scenario.format import ScenarioError, parse_scenario

TOP = TABLE.top_z
H = 0.05  # CUBE height


def cube(x: float, y: float, level: int = 0, q: tuple = (0.0, 0.0, 0.0, 1.0)) -> ObjectPose:
    """A CUBE standing on the table (level 0) or on ``level`` CUBEs."""
    return ObjectPose((x, y, TOP + H / 2 + level * H), q, H)


def moved_by(p: ObjectPose, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0, q: tuple | None = None) -> ObjectPose:
    return ObjectPose((p.position[0] + dx, p.position[1] + dy, p.position[2] + dz), q or p.orientation, p.height)


#: a 2-CUBE tower on posC, a CUBE on posM, one on posB
BEFORE = Frame({"c1": cube(0.656, 0.25), "c2": cube(0.656, 0.25, 1), "c3": cube(0.656, -0.02), "c4": cube(0.76, -0.01)})


def after(**changes: ObjectPose) -> Frame:
    return Frame({**BEFORE.objects, **changes})


def test_an_untouched_world_is_not_disturbed_and_sub_tolerance_creep_is_allowed() -> None:
    assert compare(BEFORE, BEFORE, [], during="during step 1") == []
    crept = after(c3=moved_by(BEFORE.objects["c3"], 0.003, -0.003, 0.002))  # 4.2 mm in xy, 2 mm in z
    assert compare(BEFORE, crept, [], during="during step 1") == []


def test_the_moved_object_may_go_anywhere_on_the_table() -> None:
    placed = after(c4=cube(0.656, -0.33))
    assert compare(BEFORE, placed, ["c4"], during="during step 1") == []
    # ... but the same move, not declared, is a disturbance of about 131 mm
    (d,) = compare(BEFORE, placed, [], during="during step 1 (stack-claw c3 posM c1)")
    assert d.object == "c4" and d.moved_mm == pytest.approx(1000 * math.hypot(0.104, 0.32), abs=1)
    assert d.text.startswith("c4 moved 336 mm during step 1")


def test_a_knocked_neighbour_is_flagged_with_its_distance() -> None:
    knocked = after(c4=cube(0.82, 0.05), c3=cube(0.656, 0.25, 2))  # c3 stacked on the tower; c4 pushed
    (d,) = compare(BEFORE, knocked, ["c3"], during="during step 2 (stack-claw c3 posM c2)")
    assert d.object == "c4" and d.moved_mm == pytest.approx(1000 * math.hypot(0.06, 0.06), abs=0.5)
    assert d.dz_mm == pytest.approx(0.0, abs=1e-6) and not d.on_floor and d.relative_to is None
    assert d.text == "c4 moved 85 mm during step 2 (stack-claw c3 posM c2)"


def test_a_lifted_neighbour_is_flagged_in_z_only() -> None:
    (d,) = compare(BEFORE, after(c3=moved_by(BEFORE.objects["c3"], dz=0.008)), [], during="x")
    assert d.dxy_mm == pytest.approx(0) and d.dz_mm == pytest.approx(8)


def test_riders_move_with_their_support_and_are_compared_relative_to_it() -> None:
    # the whole tower c1+c2 carried from posC to posM' (0.656, 0.05), turned a quarter turn
    quarter = quat_from_euler(0, 0, math.pi / 2)
    carried = after(c1=cube(0.656, 0.05, 0, quarter), c2=cube(0.656, 0.05, 1, quarter))
    assert riders(BEFORE, ["c1"]) == {"c2": "c1"}
    assert compare(BEFORE, carried, ["c1"], during="during step 1") == []
    # c2 slid 1 cm on c1 while carried: flagged, relative to c1
    slid = after(c1=cube(0.656, 0.05), c2=cube(0.666, 0.05, 1))
    (d,) = compare(BEFORE, slid, ["c1"], during="during step 1 (move-side c1 posC posM)")
    assert d.object == "c2" and d.relative_to == "c1" and d.moved_mm == pytest.approx(10, abs=0.1)
    assert d.text == "c2 moved 10 mm on c1 during step 1 (move-side c1 posC posM)"


def test_riders_of_riders_and_a_rider_in_the_supports_frame() -> None:
    three = Frame({**BEFORE.objects, "c5": cube(0.656, 0.25, 2)})
    assert riders(three, ["c1"]) == {"c2": "c1", "c5": "c2"}
    assert riders(three, ["c2"]) == {"c5": "c2"} and riders(three, ["c3"]) == {}
    # an off-centre rider turned with its support by a quarter turn stays put in the support's frame
    base = Frame({"b": cube(0.7, 0.0), "r": ObjectPose((0.71, 0.0, TOP + 1.5 * H), (0, 0, 0, 1), H)})
    q = quat_from_euler(0, 0, math.pi / 2)
    turned = Frame({"b": cube(0.7, 0.0, 0, q), "r": ObjectPose((0.70, 0.01, TOP + 1.5 * H), q, H)})
    assert compare(base, turned, ["b"], during="x") == []


def test_an_object_on_the_floor_is_flagged_even_the_moved_one() -> None:
    floor = ObjectPose((0.9, 0.3, TABLE.floor_z + H / 2), quat_from_euler(math.pi / 2, 0, 0), H)
    (d,) = compare(BEFORE, after(c4=floor), ["c3"], during="during step 1")
    assert d.object == "c4" and d.on_floor and d.tilt_deg == pytest.approx(90)
    assert "fell to the floor" in d.text and "tilted 90°" in d.text
    (d,) = compare(BEFORE, after(c3=floor), ["c3"], during="during step 1")  # dropped off the table
    assert d.object == "c3" and d.on_floor
    # already on the floor before and still there, untouched: not reported again
    on_floor = after(c4=floor)
    assert compare(on_floor, on_floor, [], during="during step 2") == []


def test_a_tilted_neighbour_is_flagged_even_in_place() -> None:
    tipped = after(c4=ObjectPose(BEFORE.objects["c4"].position, quat_from_euler(0, math.radians(25), 0), H))
    (d,) = compare(BEFORE, tipped, [], during="during step 1")
    assert d.object == "c4" and d.moved_mm == pytest.approx(0) and d.tilt_deg == pytest.approx(25)
    leaning = after(c4=ObjectPose(BEFORE.objects["c4"].position, quat_from_euler(0, math.radians(6), 0), H))
    assert compare(BEFORE, leaning, [], during="x") == []  # within the ~10° of "upright"
    assert compare(tipped, tipped, [], during="x") == []  # still tilted, untouched: reported once


def test_tilt_and_names() -> None:
    assert tilt_deg((0, 0, 0, 1)) == pytest.approx(0)
    assert tilt_deg(quat_from_euler(0, 0, 2.0)) == pytest.approx(0, abs=1e-6)  # yaw is not tilt
    assert tilt_deg(quat_from_euler(math.pi, 0, 0)) == pytest.approx(180)
    assert nearest_object(BEFORE, (0.657, -0.021, TOP + 0.03)) == "c3"
    assert nearest_object(BEFORE, (0.5, -0.5, TOP)) is None
    from iropro_baxter.core.world import Atom

    assert relocated_parameters([Atom("on", ("?obj", "?to")), Atom("clear", ("?from",))]) == ["obj"]


class FakeTruth:
    """A ground-truth service whose answers are given in turn."""

    def __init__(self, *frames: dict[str, Any]) -> None:
        self.frames, self.calls = list(frames), 0

    def __call__(self) -> dict[str, Any]:
        f = self.frames[min(self.calls, len(self.frames) - 1)]
        self.calls += 1
        return f


def truth(objs: Frame, grasped: str = "") -> dict[str, Any]:
    return {
        "objects": {
            n: {
                "type": "CUBE",
                "position": list(o.position),
                "orientation": list(o.orientation),
                "dims": [0.066, 0.066, o.height],
            }
            for n, o in objs.objects.items()
        },
        "grasped": {"left": grasped, "right": ""},
    }


def test_the_watch_checks_each_window_and_the_gaps_between() -> None:
    placed = after(c4=cube(0.656, -0.33))
    nudged = after(c4=cube(0.656, -0.33), c3=cube(0.666, -0.02))
    read = FakeTruth(truth(BEFORE), truth(BEFORE), truth(placed), truth(nudged), truth(nudged), truth(nudged))
    w = DisturbanceWatch(read)
    w.start()
    w.begin("step 1 (stack-claw c4 posB posA)")  # unchanged since the start
    w.end("step 1 (stack-claw c4 posB posA)", ["c4"])
    w.begin("step 2 (stack-claw c3 posM c1)")  # c3 was nudged between the steps
    w.end("step 2 (stack-claw c3 posM c1)", ["c3"])
    w.finish()
    assert w.texts == ["c3 moved 10 mm before step 2 (stack-claw c3 posM c1)"]
    cell = disturbed_cell({"disturbed": [d.to_dict() for d in w.found]})
    assert cell == "c3 moved 10 mm before step 2 (stack-claw c3 posM c1)"
    assert disturbed_cell({"disturbed": []}) == "-"


def test_a_held_object_may_move_between_windows() -> None:
    lifted = after(c4=moved_by(BEFORE.objects["c4"], dz=0.1))
    w = DisturbanceWatch(FakeTruth(truth(BEFORE, "c4"), truth(lifted, "c4")))
    w.start()
    w.finish()
    assert w.found == []


def test_the_start_reports_an_object_already_knocked_over() -> None:
    tipped = after(c4=ObjectPose(BEFORE.objects["c4"].position, quat_from_euler(math.pi / 2, 0, 0), H))
    w = DisturbanceWatch(FakeTruth(truth(tipped)))
    w.start()
    assert [d.object for d in w.found] == ["c4"] and w.found[0].during == "at the start"


def test_to_dict_is_json_ready() -> None:
    d = Disturbance("c2", "during step 2 (m c1 posA posB)", 17.04, 17.0, 1.0, 2.0)
    assert d.to_dict() == {
        "object": "c2",
        "during": "during step 2 (m c1 posA posB)",
        "moved_mm": 17.0,
        "dxy_mm": 17.0,
        "dz_mm": 1.0,
        "tilt_deg": 2.0,
        "on_floor": False,
        "relative_to": None,
        "text": "c2 moved 17 mm during step 2 (m c1 posA posB)",
    }


GOOD = {
    "name": "t",
    "world": {"scene": {"objects": []}},
    "operations": [{"solve": {"name": "p", "goals": ["on b1 posB"]}}],
}


def test_the_check_is_on_by_default_and_opted_out_only_explicitly() -> None:
    assert parse_scenario(GOOD).expect.nothing_disturbed is True
    assert parse_scenario({**GOOD, "expect": {"nothing_disturbed": False}}).expect.nothing_disturbed is False
    with pytest.raises(ScenarioError, match="expect.nothing_disturbed: expected true or false"):
        parse_scenario({**GOOD, "expect": {"nothing_disturbed": "no"}})


ROOT = Path(__file__).resolve().parents[2]


def _bench() -> Any:
    """``benchmarks/bench_scenarios.py`` as a module (it is a script, not a package)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_scenarios", ROOT / "benchmarks" / "bench_scenarios.py")
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench


def test_the_benchmark_reports_disturbed_runs_and_the_worst() -> None:
    bench = _bench()
    knock = Disturbance("c2", "during step 2 (m c1 posA posB)", 17.0, 17.0, 0.0, 0.0).to_dict()
    tip = Disturbance("c3", "during demonstration m", 109.0, 109.0, 0.0, 90.0).to_dict()
    assert bench.disturbed_column([{"disturbed": []}, {"disturbed": []}]) == "none"
    assert (
        bench.disturbed_column([{"disturbed": [knock, tip]}, {"disturbed": []}, {"disturbed": [knock]}])
        == "2/3 (max: c3 moved 109 mm, tilted 90° during demonstration m)"
    )


def test_the_bench_starts_the_longest_scenarios_first(tmp_path: Any) -> None:
    """``bench_scenarios.expected_cost`` orders the runs: a long scenario started last kept one
    stack busy at the end of the table while the others idled."""
    sc = ROOT / "scenarios"
    cost = _bench().expected_cost
    assert cost(sc / "table1_task6_rebuild_house.yaml") > cost(sc / "table1_task3_rebuild_tower4.yaml")
    assert cost(sc / "table1_task3_rebuild_tower4.yaml") > cost(sc / "table1_task1_tower3.yaml")
    assert cost(sc / "table1_task1_tower3.yaml") > cost(sc / "study1_move_base.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [\n")
    assert cost(bad) == float("inf")  # a broken file first: its error shows at once


def test_the_bench_shares_one_stack_per_lane_and_balances_the_lanes() -> None:
    """``bench_scenarios.lanes``: every scenario in exactly one of ``jobs`` lanes (one ``iropro
    run``, so one stack, per lane: 3 stacks for the table instead of 21), longest first, and no
    lane more than the longest scenario above the lightest (greedy to the least loaded lane)."""
    bench = _bench()
    files = sorted((ROOT / "scenarios").glob("*.yaml"))
    out = bench.lanes(files, 3)
    assert len(out) == 3 and sorted(f for lane in out for f in lane) == files
    cost = bench.expected_cost
    loads = [sum(cost(f) for f in lane) for lane in out]
    assert max(loads) - min(loads) <= max(cost(f) for f in files), loads
    for lane in out:
        assert [cost(f) for f in lane] == sorted((cost(f) for f in lane), reverse=True)
    assert [len(lane) for lane in bench.lanes(files[:2], 3)] == [1, 1]  # never an empty lane


def test_the_bench_row_counts_a_scenarios_own_runs() -> None:
    bench = _bench()
    runs = [
        {"scenario": "s", "seed": 1, "ok": True, "plan_lengths": [3], "planning_s": [0.2], "execution_sim_s": 5.0},
        {"scenario": "s", "seed": 2, "ok": False, "error": "RuntimeError: boom", "workdir": "/tmp/x", "checks": []},
    ]
    row, failed, ok = bench.row_of("s", runs)
    assert row.startswith("| s | 1/2 | 3 | 0.20 | 5.00 |") and not ok, row
    assert failed == ["  s seed 2: RuntimeError: boom (logs: /tmp/x)"]
    assert bench.row_of("t", [])[2] is False
