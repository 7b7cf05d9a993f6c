"""What `iropro run` prints, on a whole scenario session over a kinematic fake robot (no ROS):
the diagnosis in plain words and the scenario's own object names (never a dataclass repr or
perception's obj1), the `taught NAME` check with the types after the edits, `--json`'s `pddl`
and a non-empty `actions` when the problem is unsolvable."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
import yaml

from iropro_baxter import compose
from iropro_baxter.core.domain import Domain, Problem
from iropro_baxter.core.library import Library
from iropro_baxter.core.pddl.writer import to_pddl
from iropro_baxter.core.planning.diagnosis import diagnose
from iropro_baxter.core.planning.planner import Outcome, PlanResult
from iropro_baxter.core.world import Atom, Perceived, State
from iropro_testbed.cli import _table
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS, perceived_from_truth
from iropro_testbed.scenario.format import parse_scenario
from iropro_testbed.scenario.session import Session, in_scene_names, one_line

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "actions"))
from teachkit_fakes import FakeRobotWorld  # noqa: E402

STUDY1 = yaml.safe_load((Path(__file__).resolve().parents[2] / "scenarios" / "study1_move_base.yaml").read_text())


class PerceivedNames:
    """The fake world seen through 'perception': objects called obj1, obj2 ... as the real node does."""

    def __init__(self, world: FakeRobotWorld) -> None:
        self.world = world
        self.names = {n: f"obj{k}" for k, n in enumerate(sorted(world.objects), 1)}

    def detect(self) -> Perceived:
        p = self.world.detect()
        r = self.names.get
        return Perceived(
            State(
                {r(n, n): t for n, t in p.state.objects.items()},
                frozenset(Atom(a.predicate, tuple(r(x, x) for x in a.args)) for a in p.state.atoms),
            ),
            {r(n, n): replace(lm, name=r(n, n)) for n, lm in p.landmarks.items()},
            p.stamp,
        )


class DiagnosingPlanner:
    """Says 'unsolvable' with the core's own diagnosis and PDDL (Fast Downward is not needed here)."""

    def plan(self, domain: Domain, problem: Problem, mode: str = "auto", timeout: float = 10.0) -> PlanResult:
        return PlanResult(
            Outcome.UNSOLVABLE,
            message="no plan exists",
            diagnosis=diagnose(domain, problem),
            task=to_pddl(domain, problem),
        )

    def cancel(self) -> None: ...

    def close(self) -> None: ...


def _run(tmp_path: Path, operations: list[dict[str, Any]]) -> dict[str, Any]:
    doc = dict(STUDY1, operations=[STUDY1["operations"][0]] + operations)
    doc["expect"] = {"demonstrations": 1, "goal_perceived": False, "goal_ground_truth": False}
    scenario = parse_scenario(doc)
    w = FakeRobotWorld({"base1": ("base", DEFAULT_POSITIONS["posA"])})

    def truth_raw() -> dict[str, Any]:
        return {"objects": w.objects, "grasped": dict(w.held)}

    with Library(tmp_path / "lib.db") as lib:
        stack = compose.build_stack(lib, w, PerceivedNames(w), planner=DiagnosingPlanner(), reach=False)
        session = Session(
            scenario,
            stack=stack,
            truth=lambda: perceived_from_truth(truth_raw()),
            truth_raw=truth_raw,
            now=time.monotonic,
        )
        return session.run().to_dict()


@pytest.fixture(scope="module")
def unsolvable(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """study1's demonstration, obj made an `object`, a `thin ?obj` precondition (no BASE is thin),
    then the solve to posB, which has no plan: the run fails, and the user reads why."""
    return _run(
        tmp_path_factory.mktemp("s"),
        [
            {"change_type": {"action": "move-suction", "parameter": "obj", "type": "object"}},
            {"edit": {"action": "move-suction", "add_preconditions": ["thin ?obj"]}},
            {"solve": {"name": "to-posB", "goals": ["on base1 posB"], "execute": "none"}},
        ],
    )


def _detail(result: dict[str, Any], what: str) -> str:
    (c,) = [c for c in result["checks"] if c["what"] == what]
    return str(c["detail"])


def test_the_diagnosis_is_in_plain_words_and_scene_names(unsolvable: dict[str, Any]) -> None:
    assert not unsolvable["ok"] and not unsolvable["error"], unsolvable
    text = _detail(unsolvable, "to-posB: plan found")
    assert text.startswith("unsolvable: no plan exists | "), text
    assert "'base1 is thin'" in text and "which never holds" in text, text
    assert "fix: remove 'base1 is thin' from the preconditions of move-suction" not in text  # ?obj there
    assert "obj1" not in text and "Diagnosis(" not in text and "Finding(" not in text and "\n" not in text
    print(text)
    table = _table([dict(unsolvable, workdir="/tmp/x")])
    assert "to-posB: plan found: unsolvable: no plan exists | " in table and "base1 is thin" in table
    assert "obj1" not in table and "Diagnosis(" not in table


def test_the_taught_check_shows_the_types_after_the_edits(unsolvable: dict[str, Any]) -> None:
    assert _detail(unsolvable, "taught move-suction") == (
        "move-suction(OBJECT, POSITION, POSITION) (as demonstrated: move-suction(BASE, POSITION, POSITION))"
    )


def test_json_has_the_pddl_and_the_actions_when_unsolvable(unsolvable: dict[str, Any]) -> None:
    doc = json.loads(json.dumps(unsolvable))  # what --json prints
    (pddl,) = doc["pddl"]
    assert pddl["solve"] == "to-posB"
    assert "(:action move-suction" in pddl["domain"] and "(thin ?obj)" in pddl["domain"]
    assert "(:goal" in pddl["problem"] and "obj1" in pddl["problem"]  # what the planner got: perceived names
    assert doc["plans"] == [] and doc["plan_lengths"] == []
    (actions,) = doc["actions"]
    assert "(:action move-suction" in actions and "?obj - item" in actions


def test_without_edits_the_taught_check_is_the_demonstrated_signature(tmp_path: Path) -> None:
    r = _run(tmp_path, [])
    assert _detail(r, "taught move-suction") == "move-suction(BASE, POSITION, POSITION)"
    assert r["actions"] and r["pddl"] == []


def test_in_scene_names_replaces_whole_names_only() -> None:
    names = {"obj1": "base1", "obj10": "c10"}
    assert in_scene_names("obj1 is on posA; obj10 is clear; ?obj1 stays", names) == (
        "base1 is on posA; c10 is clear; ?obj1 stays"
    )
    assert in_scene_names("obj1", {}) == "obj1"
    assert one_line("a\n  - b\n\n    fix: c") == "a | - b | fix: c"


def test_the_goal_perceived_check_uses_the_executors_last_detection(tmp_path: Path) -> None:
    """study1 executed on the fake robot with the real planner: the check "goal perceived" judges
    the executor's detection after its last step (nothing moved since) instead of detecting once
    more. Detections: the demonstration's two, the solve's one (its first step reuses it), the
    step's one after: four."""
    doc = dict(STUDY1, expect={"demonstrations": 1, "goal_perceived": True, "goal_ground_truth": False})
    scenario = parse_scenario(doc)
    w = FakeRobotWorld({"base1": ("base", DEFAULT_POSITIONS["posA"])})
    seen = PerceivedNames(w)
    calls: list[float] = []
    inner = seen.detect

    def counted() -> Perceived:
        calls.append(time.monotonic())
        return inner()

    seen.detect = counted  # type: ignore[method-assign]

    def truth_raw() -> dict[str, Any]:
        return {"objects": w.objects, "grasped": dict(w.held)}

    with Library(tmp_path / "lib.db") as lib:
        stack = compose.build_stack(lib, w, seen, reach=False)
        try:
            result = (
                Session(
                    scenario,
                    stack=stack,
                    truth=lambda: perceived_from_truth(truth_raw()),
                    truth_raw=truth_raw,
                    now=time.monotonic,
                )
                .run()
                .to_dict()
            )
        finally:
            stack.close()
    assert result["ok"], result["checks"]
    assert _detail(result, "to-posB: goal perceived") == ""
    assert len(calls) == 4, len(calls)
