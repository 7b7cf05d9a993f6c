"""OMPL RRTConnect + path simplification in Baxter's 7-D joint space (the ``ompl`` 2.x wheel).

The search space is the joint angles scaled per joint by its lever arm (u_i = r_i q_i, metres),
bounded by Baxter's joint limits (:data:`iropro_baxter.core.baxter.ARM_LIMITS`). Why scaled: OMPL
measures distances and edge lengths in that space, so "near" means "the arm moves little", the
shoulder is not treated like the wrist (which turns 6 rad but sweeps only ~0.3 m/rad), and the
planner's range is a length of arm motion. Edges are checked by our own motion validator (the
caller's ``motion_ok``), which steps by a bound on arm displacement, not by OMPL's fraction of
the space extent.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from ..core.baxter import ARM_LIMITS, ARM_SUFFIXES

ou.setLogLevel(ou.LOG_WARN)  # OMPL logs every solve at INFO on stdout

_LO = np.array([ARM_LIMITS[s][0] for s in ARM_SUFFIXES])
_HI = np.array([ARM_LIMITS[s][1] for s in ARM_SUFFIXES])
RANGE: float = 0.4  # m of arm motion per RRT extension


class _Validator(ob.MotionValidator):
    """Checks an edge with the caller's dense segment check (OMPL asks only whether it is free)."""

    def __init__(self, si: ob.SpaceInformation, lever: np.ndarray, motion_ok: Callable[[np.ndarray, np.ndarray], bool]):
        super().__init__(si)
        self._lever, self._ok = lever, motion_ok

    def _q(self, s: ob.State) -> np.ndarray:
        return np.array([s[i] for i in range(7)]) / self._lever

    def checkMotion(self, s1: ob.State, s2: ob.State) -> bool:  # noqa: N802 (OMPL's name)
        return bool(self._ok(self._q(s1), self._q(s2)))


def rrt_connect(
    valid: Callable[[np.ndarray], bool],
    motion_ok: Callable[[np.ndarray, np.ndarray], bool],
    q_start: Sequence[float],
    q_goal: Sequence[float],
    lever: np.ndarray,
    budget: float,
) -> list[np.ndarray] | None:
    """A simplified free path start → goal (joint vectors, both ends included) or None.

    ``valid(q)``: the configuration is free; ``motion_ok(a, b)``: the straight segment is free
    (``a`` is known free). ``budget``: seconds for the search (the :func:`shortcut` that follows
    tries at most n²/2 segments of the ~7-state path).
    """
    lever = np.asarray(lever, dtype=float)
    space = ob.RealVectorStateSpace(7)
    bounds = ob.RealVectorBounds(7)
    for i in range(7):
        bounds.setLow(i, float(_LO[i] * lever[i]))
        bounds.setHigh(i, float(_HI[i] * lever[i]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: bool(valid(np.array([s[i] for i in range(7)]) / lever)))
    si = ss.getSpaceInformation()
    validator = _Validator(si, lever, motion_ok)
    si.setMotionValidator(validator)
    start, goal = space.allocState(), space.allocState()
    for i in range(7):
        start[i] = float(np.clip(q_start[i], _LO[i], _HI[i]) * lever[i])
        goal[i] = float(np.clip(q_goal[i], _LO[i], _HI[i]) * lever[i])
    ss.setStartAndGoalStates(start, goal)
    planner = og.RRTConnect(si)
    planner.setRange(RANGE)
    ss.setPlanner(planner)
    status = ss.solve(max(budget, 1e-3))
    if not ss.haveExactSolutionPath() or status.getStatus() != ob.PlannerStatus.EXACT_SOLUTION:
        return None
    path = ss.getSolutionPath()
    out = [np.array([path.getState(k)[i] for i in range(7)]) / lever for k in range(path.getStateCount())]
    out[0], out[-1] = np.asarray(q_start, dtype=float), np.asarray(q_goal, dtype=float)
    return shortcut(out, motion_ok)


def shortcut(path: list[np.ndarray], motion_ok: Callable[[np.ndarray, np.ndarray], bool]) -> list[np.ndarray]:
    """Greedy simplification: from each kept vertex, jump to the farthest later vertex it sees.

    Why not OMPL's simplifySolution(): it shortcuts until its time is up, 2x the search's checks
    here; its reduceVertices + ropeShortcutPath cost 1.2x. This costs ~0.8x for paths ~3 % longer
    (a blocked try fails after a few checks: segments are checked middle first)."""
    out, i = [path[0]], 0
    while i < len(path) - 1:
        j = next(j for j in range(len(path) - 1, i, -1) if j == i + 1 or motion_ok(path[i], path[j]))
        out.append(path[j])
        i = j
    return out
