"""Reach-aware planning on iRoPro's default positions with the simulator's IK solver (tests only):
the claw (left) never binds posA, the suction (right) never binds posC (README "Positions and
reach"), for a move action with ``to: position`` taught as the shipped scenarios teach it."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path
from typing import Iterator, Mapping, Optional

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from reachkit import bound, domain, move_program, move_schema, problem, scene  # noqa: E402

from baxter_sim.ik import IKSolver  # noqa: E402
from iropro_baxter.core import baxter as rm  # noqa: E402
from iropro_baxter.core.geometry import Pose  # noqa: E402
from iropro_baxter.core.planning import FindingCode, Outcome  # noqa: E402
from iropro_baxter.core.planning.reach import ReachChecker  # noqa: E402
from iropro_baxter.core.planning.reach_task import plan_reachable  # noqa: E402

#: (arm, action, object type, pick z, place z as stored, the default position out of reach)
ARMS = {
    # claw, CUBE: fingers 2 cm into its top, released 3 mm above the support (README table)
    "left": ("move-claw", "cube", -0.02, 0.033 - 0.05, "posA"),
    # suction, BASE: the cup on its top, released 1 cm above the position
    "right": ("move-suction", "base", 0.0, 0.05 - 0.04, "posC"),
}


@pytest.fixture(scope="module")
def checker() -> Iterator[ReachChecker]:
    solver = IKSolver(rm.write_urdf(Path(tempfile.mkdtemp(prefix="reach_ik_")) / "baxter.urdf", rm.RobotConfig()))

    def reach(arm: str, pose: Pose, seed: Optional[Mapping[str, float]]) -> Optional[dict[str, float]]:
        r = solver.solve(arm, pose[0], pose[1], user_seed=dict(seed) if seed else None)
        return r.joints if r.valid else None

    yield ReachChecker(reach)
    solver.close()


@pytest.mark.parametrize("arm", sorted(ARMS))
def test_the_arm_never_binds_the_default_position_it_cannot_reach(arm: str, checker: ReachChecker, planner) -> None:  # type: ignore[no-untyped-def]
    name, kind, pick_z, place_z, far = ARMS[arm]
    dom = domain(move_schema(name, kind))
    programs = {name: move_program(arm, pick_z, place_z)}
    p = scene({f"{kind}1": (kind, "posM"), f"{kind}2": (kind, "posB")})
    facts = {f.parameter: f for f in checker.facts(dom, p.state, programs, p.landmarks)}
    assert [n for n, _ in facts["to"].unreachable] == [far], facts["to"]  # the other three are in reach
    swap = problem(p, [f"on {kind}1 posB", f"on {kind}2 posM"])  # needs a free buffer: only one in reach
    for mode in ("ff", "optimal"):
        res = plan_reachable(planner, dom, swap, list(facts.values()), mode, 20.0)
        assert res.outcome is Outcome.PLAN and len(res.steps) == 3 and far not in bound(res.steps), res.steps
    res = plan_reachable(planner, dom, problem(p, [f"on {kind}1 {far}"]), list(facts.values()), "ff", 20.0)
    assert res.outcome is Outcome.UNSOLVABLE and res.diagnosis is not None
    texts = [f.text for f in res.diagnosis.findings if f.code is FindingCode.OUT_OF_REACH]
    assert f"{far} is out of reach of the {arm} arm: {name} cannot put anything there" in texts
