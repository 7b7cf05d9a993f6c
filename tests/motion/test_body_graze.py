"""A transit may start grazing the robot's own body, if it leaves it at once (MotionService
``_escape_body``). The body is checked without margin, so a motion planned to end a fraction of a
millimetre from a head sphere ends inside it after tracking: Table I task 2, seed 8 retreated
above a 4-CUBE tower with the left upper elbow 0.3 mm inside the head's collision sphere and
could not leave for the camera's view ("already touches the robot's head"). Deeper than
BODY_TOLERANCE, or going deeper on the way out, is still refused."""

from __future__ import annotations

import numpy as np
import pytest

from iropro_baxter.core import baxter as rm
from iropro_baxter.core.planning_scene import PlanningScene
from iropro_baxter.motion.errors import StartInCollision
from iropro_baxter.motion.service import BODY_TOLERANCE, MotionService

#: The left arm at the end of that retreat (rad, the arm's joints in SDK order), from its motion log.
RETREAT_END = (-1.470628612546699, -0.7845191760351689, 1.007362271626781, 1.6816839453126478,
               -0.7364947822484789, 1.0998115625032574, 2.164934758207067)  # fmt: skip
NAMES = rm.arm_joint_names("left")


@pytest.fixture(scope="module")
def service() -> MotionService:
    return MotionService(None, rm.RobotConfig(), latest=lambda: None)  # type: ignore[arg-type]


def _into_head(service: MotionService, depth: float) -> tuple[float, ...]:
    """RETREAT_END moved away from neutral until the elbow is ``depth`` m inside the head."""
    mp, sc = service.planner(), PlanningScene()
    q0, away = np.array(RETREAT_END), np.array(RETREAT_END) - np.array(rm.NEUTRAL)
    for k in range(1, 4000):
        q = tuple(q0 + away * k * 1e-4)
        c = mp.check("left", q, sc)
        if c is not None and c.robot_obstacle and c.distance <= -depth:
            return q
    raise AssertionError("no configuration that deep in the head on this line")


def test_a_transit_starting_a_millimetre_inside_the_head_leaves_it(service: MotionService) -> None:
    mp, sc = service.planner(), PlanningScene()
    start = _into_head(service, 0.001)
    c = mp.check("left", start, sc)
    assert c is not None and "head" in c.obstacle and -BODY_TOLERANCE < c.distance <= -0.001
    motion = service.transit("left", dict(zip(NAMES, start)), dict(zip(NAMES, rm.NEUTRAL)), sc, label="neutral")
    samples = [pt.positions for pt in motion.trajectory.sample(100.0)]
    hits = [mp.check("left", q, sc) for q in samples]
    # it touches the head only at its start, never deeper, and is free for the rest of the way
    first_free = next(i for i, h in enumerate(hits) if h is None)
    assert all(h is None for h in hits[first_free:])
    assert all(h.distance >= c.distance - 1e-4 for h in hits[:first_free] if h is not None)
    assert np.allclose(samples[-1], rm.NEUTRAL, atol=1e-6)


def test_deeper_than_the_tolerance_is_still_refused_naming_the_head(service: MotionService) -> None:
    start = _into_head(service, 2 * BODY_TOLERANCE)
    with pytest.raises(StartInCollision, match="already touches the robot's head"):
        service.transit("left", dict(zip(NAMES, start)), dict(zip(NAMES, rm.NEUTRAL)), PlanningScene(), label="neutral")
