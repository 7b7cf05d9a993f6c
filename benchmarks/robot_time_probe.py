"""The scenario child's side of benchmarks/bench_robot_time.py: timing proxies around the stack.

Why proxies: the benchmark must measure the product as `iropro run` builds it, without changing
what it does. iropro_testbed/scenario/runner.py hands the stack it built to :func:`instrument`
when ``IROPRO_RUN_INSTRUMENT`` names this file; the parts are wrapped here (delegating proxies
like :class:`~iropro_baxter.motion.service.TrackedIO`, and timed bound methods on the program
executor instance) and every phase is logged with both clocks: the robot's (ROS time: the
simulator's under sim time) and the wall clock. The log goes to ``robot_time.json`` in the run's
folder when the stack closes; the benchmark reads it and does all the arithmetic.

Phases (``kind``): ``detection`` (a world detection, the clear-view park moves inside it),
``perception`` (the detect call itself, inside a detection), ``program`` (one keyframe program:
one plan step), ``planning`` (the program executor's IK and motion planning), ``ik`` (one IK
call), ``motion`` (one trajectory streamed, with its planned duration), ``gripper``, ``settle``,
``task_planning`` (the task planner). Events are listed in the order they start, each with its
nesting ``depth``; only the scenario's main thread is recorded.
"""

from __future__ import annotations

import json
import threading
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator

import rospy

OUT = "robot_time.json"
#: s of planned time between the logged configurations of a motion (for the gripper's path length).
PATH_DT = 0.05


class Recorder:
    """Nested, timed phases of the main thread (robot clock ``t``, wall clock ``w``)."""

    def __init__(self, out: Path) -> None:
        self.out = out
        self.events: list[dict[str, Any]] = []
        self.info: dict[str, Any] = {}
        self._depth = 0
        self._main = threading.get_ident()

    @contextmanager
    def phase(self, kind: str, label: str = "", **extra: Any) -> Iterator[dict[str, Any]]:
        if threading.get_ident() != self._main:
            yield {}
            return
        ev: dict[str, Any] = {"kind": kind, "label": label, "depth": self._depth, **extra}
        self.events.append(ev)
        self._depth += 1
        ev["t0"], ev["w0"] = rospy.get_time(), time.monotonic()
        try:
            yield ev
        except BaseException as e:
            ev["error"] = f"{type(e).__name__}: {e}"[:300]
            raise
        finally:
            ev["t1"], ev["w1"] = rospy.get_time(), time.monotonic()
            self._depth -= 1

    def timed(self, kind: str, fn: Callable[..., Any], label: str = "") -> Callable[..., Any]:
        def wrapper(*args: Any, **kw: Any) -> Any:
            with self.phase(kind, label):
                return fn(*args, **kw)

        return wrapper

    def dump(self) -> None:
        for ev in self.events:
            traj = ev.pop("trajectory", None)
            if traj is not None:
                d = float(traj.duration)
                ev["path"] = [list(traj.at(min(k * PATH_DT, d)).positions) for k in range(int(d / PATH_DT) + 2)]
        self.out.write_text(json.dumps({"info": self.info, "events": self.events}))


def _vec(joints: Any, names: Any) -> list[float]:
    return [float(joints[n]) for n in names]


class TimingIO:
    """A :class:`~iropro_baxter.core.ports.RobotIO` that logs its moves, gripper steps, settles and
    IK calls; everything else is the wrapped IO's (attributes are delegated)."""

    def __init__(self, io: Any, rec: Recorder) -> None:
        self._io, self._rec = io, rec

    def __getattr__(self, name: str) -> Any:
        return getattr(self._io, name)

    def follow_trajectory(self, arm: str, motion: Any, timeout: float, threshold: float) -> None:
        names = list(motion.names)
        with self._rec.phase(
            "motion",
            motion.label,
            arm=arm,
            names=names,
            planned=float(motion.duration),
            start=_vec(motion.start(), names),
            final=_vec(motion.final(), names),
            trajectory=motion.trajectory,  # sampled at dump(), off the robot's time
        ):
            self._io.follow_trajectory(arm, motion, timeout, threshold)

    def move_joints(self, arm: str, joints: Any, timeout: float, threshold: float) -> None:
        with self._rec.phase("motion", "move_joints", arm=arm, planned=0.0):
            self._io.move_joints(arm, joints, timeout, threshold)

    def gripper(self, arm: str, close: bool) -> bool:
        with self._rec.phase("gripper", "close" if close else "open", arm=arm) as ev:
            held = self._io.gripper(arm, close)
            ev["held"] = bool(held)
            return held

    def settle(self, arm: str) -> bool:
        with self._rec.phase("settle", arm=arm):
            return bool(self._io.settle(arm))

    def solve_ik(self, arm: str, pose: Any, seed: Any) -> Any:
        with self._rec.phase("ik", arm=arm):
            return self._io.solve_ik(arm, pose, seed)


class TimedWorld:
    """The stack's world source with every detection logged (and both arms' joints before it)."""

    def __init__(self, world: Any, io: Any, rec: Recorder) -> None:
        self._world, self._io, self._rec = world, io, rec

    def __getattr__(self, name: str) -> Any:
        return getattr(self._world, name)

    def detect(self) -> Any:
        with self._rec.phase("detection", joints=_arm_joints(self._io)):
            return self._world.detect()

    __call__ = detect


class TimedPlanner:
    """The task planner with every ``plan`` call logged."""

    def __init__(self, planner: Any, rec: Recorder) -> None:
        self._planner, self._rec = planner, rec

    def __getattr__(self, name: str) -> Any:
        return getattr(self._planner, name)

    def plan(self, *args: Any, **kw: Any) -> Any:
        with self._rec.phase("task_planning"):
            return self._planner.plan(*args, **kw)


def _arm_joints(io: Any) -> dict[str, dict[str, float]]:
    from iropro_baxter.core.baxter import SIDES

    return {s: {n: float(v) for n, v in io.joint_angles(s).items()} for s in SIDES}


def instrument(stack: Any, run_dir: Path) -> Any:
    """Wrap ``stack``'s parts in timing proxies (called by the scenario runner's hook)."""
    from iropro_baxter.core.actions.program import GripperStep
    from iropro_baxter.core.baxter import arm_joint_names

    rec = Recorder(Path(run_dir) / OUT)
    px = stack.programs
    px.io = TimingIO(px.io, rec)
    rec.info["speed_ratio"] = float(getattr(px.io, "speed_ratio", 0.3))
    inner = getattr(stack.world, "world", None)  # the clear-view world inside the remembering one
    if inner is not None and hasattr(inner, "io") and hasattr(inner, "_detect"):
        inner.io = TimingIO(inner.io, rec)
        inner._detect = rec.timed("perception", inner._detect)
    stack.world = TimedWorld(stack.world, px.io, rec)
    stack.planner = TimedPlanner(stack.planner, rec)

    run, plan, plan_motions = px.run, px.plan, px.plan_motions

    def timed_run(program: Any, landmarks: Any, binding: Any = None, on_step: Any = None) -> None:
        with rec.phase("program", arm=program.arm, joints=_arm_joints(px.io)):
            run(program, landmarks, binding, on_step)

    def timed_plan(program: Any, frames: Any, scene: Any = None, *more: Any, **kw: Any) -> Any:
        with rec.phase("planning", "keyframe IK") as ev:
            targets = plan(program, frames, scene, *more, **kw)
            names = arm_joint_names(program.arm)
            steps = program.steps
            ev["targets"] = [
                {
                    "index": i,
                    "keyframe": i + 1,
                    "joints": _vec(t.joints, names),
                    "above": _vec(t.above[1], names) if t.above is not None else None,
                    "close": bool(steps[i + 1].close)
                    if i + 1 < len(steps) and isinstance(steps[i + 1], GripperStep)
                    else None,
                }
                for i, t in sorted(targets.items())
            ]
            return targets

    px.run = timed_run
    px.plan = timed_plan
    px.plan_motions = rec.timed("planning", plan_motions, "motion planning")
    close = stack.close

    def timed_close() -> None:
        try:
            rec.dump()
        finally:
            close()

    stack.close = timed_close
    return stack
