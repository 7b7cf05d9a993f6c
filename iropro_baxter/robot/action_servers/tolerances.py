"""Tolerances and gains of the joint trajectory action server, from a goal and the node's parameters.

Why a module of its own (no rospy): the rules of which tolerance applies are the upstream
server's, and they are easy to get wrong; here they are plain functions, unit-tested. The
parameter names and defaults are those of Rethink's dynamic-reconfigure configurations
(``PositionJointTrajectoryActionServer.cfg`` and its ``PositionFF``/``Velocity`` siblings): read
from the server node's private parameters at the start of every goal, so ``rosparam set`` on
them acts from the next goal on, as a dynamic-reconfigure change would.

* ``~goal_time``: seconds after the last point's time the goal may still be reached;
* ``~stopped_velocity_tolerance``: largest joint speed (rad/s) at the end that counts as stopped
  (negative: not checked);
* ``~<joint>_goal``: largest final error (rad; negative: not checked);
* ``~<joint>_trajectory``: largest error along the way (rad; negative: not checked);
* ``~<joint>_kp``, ``_ki``, ``_kd``: PID gains of the velocity mode.

A goal's own tolerances win: a ``JointTolerance`` with position 0 keeps the parameter, -1 erases
the check, and a non-zero ``goal_time_tolerance`` replaces ``~goal_time``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Mapping

MODES = ("position_w_id", "position", "velocity")

#: per mode: goal_time, stopped_velocity_tolerance, default <joint>_goal, default <joint>_trajectory
MODE_DEFAULTS: dict[str, tuple[float, float, float, float]] = {
    "position": (0.1, 0.25, -1.0, 0.2),
    "position_w_id": (0.1, 0.20, -1.0, 0.35),
    "velocity": (0.0, -1.0, -1.0, -1.0),
}
PID_DEFAULTS = {"kp": 2.0, "ki": 0.0, "kd": 0.0}


@dataclass(frozen=True)
class Tolerances:
    """What one goal is checked against; a negative tolerance means 'not checked'."""

    goal_time: float
    stopped_velocity: float
    path: dict[str, float]
    goal: dict[str, float]
    gains: dict[str, tuple[float, float, float]]


def _number(params: Mapping[str, Any], name: str, default: float) -> float:
    value = params.get(name, default)
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"parameter ~{name} must be a number, got {value!r}") from None


def _from_goal(tolerances: Iterable[Any], joint: str, fallback: float) -> float:
    for tol in tolerances:
        if tol.name == joint and tol.position != 0.0:
            return float(tol.position)
    return fallback


def tolerances_for(goal: Any, joints: list[str], mode: str, params: Mapping[str, Any]) -> Tolerances:
    """The tolerances of ``goal`` (a FollowJointTrajectoryGoal) for ``joints`` under ``mode``.

    ``params``: the node's private parameters (``rospy.get_param('~')``). Raises ValueError naming
    the parameter when one is not a number.
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {list(MODES)}, got {mode!r}")
    goal_time, stopped, goal_default, path_default = MODE_DEFAULTS[mode]
    gt = goal.goal_time_tolerance.to_sec()
    path, final, gains = {}, {}, {}
    for j in joints:
        path[j] = _from_goal(goal.path_tolerance, j, _number(params, f"{j}_trajectory", path_default))
        final[j] = _from_goal(goal.goal_tolerance, j, _number(params, f"{j}_goal", goal_default))
        gains[j] = tuple(_number(params, f"{j}_{k}", v) for k, v in PID_DEFAULTS.items())  # type: ignore[assignment]
    return Tolerances(
        goal_time=gt if gt > 0 else _number(params, "goal_time", goal_time),
        stopped_velocity=_number(params, "stopped_velocity_tolerance", stopped),
        path=path,
        goal=final,
        gains=gains,
    )


def path_violation(tol: Tolerances, errors: Mapping[str, float]) -> str | None:
    """Why the errors (set-point minus measured, rad) break the path tolerance, or None."""
    for j, e in errors.items():
        if tol.path[j] >= 0.0 and abs(e) >= tol.path[j]:
            return f"{j} is {e:+.3f} rad from its set-point (path tolerance {tol.path[j]:.3f} rad)"
    return None


def goal_violation(tol: Tolerances, errors: Mapping[str, float], speeds: Mapping[str, float]) -> str | None:
    """Why the final errors or joint speeds break the goal tolerance, or None when the goal is met."""
    for j, e in errors.items():
        if tol.goal[j] > 0.0 and abs(e) > tol.goal[j]:
            return f"{j} ended {e:+.3f} rad from the last point (goal tolerance {tol.goal[j]:.3f} rad)"
    if tol.stopped_velocity > 0.0 and speeds:
        j, v = max(speeds.items(), key=lambda kv: abs(kv[1]))
        if abs(v) > tol.stopped_velocity:
            return f"{j} still moves at {v:+.3f} rad/s (stopped velocity tolerance {tol.stopped_velocity:.3f} rad/s)"
    return None
