"""One scenario played as a user would in the GUI, against a running simulator and perception.

Everything goes through the product's own APIs — :class:`~iropro_baxter.api.Teacher` for
demonstrations (the arm is teleoperated like the GUI's gizmo does), the library's validated
edits, the planner, the closed-loop :class:`~iropro_baxter.execution.plan_executor.PlanExecutor` —
and the world is only ever *perceived*. The simulator's ground truth is read once at the end of
each executed problem, to check that what perception reports really happened.

Names: a scenario is written with the scene's object names (``c1``, ``roof``...). Perception names
what it sees by itself (``obj1``...). Like a person pointing at the table, the session translates
the author's names to the perceived ones each time it uses them, by matching the simulator's
object positions to the perceived boxes (:meth:`Session.translate`). Only this bookkeeping reads
the ground truth before the end; the product under test sees perception alone.
"""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass, field
from typing import Any, Callable

from iropro_baxter.core.actions import edits
from iropro_baxter.core.actions.program import PoseKeyframe
from iropro_baxter.core.domain import Problem
from iropro_baxter.core.geometry import back_along_tool, gripper_down_tilted
from iropro_baxter.core.moves import gripper_kind, teleop_to
from iropro_baxter.core.tabletop import TABLE
from iropro_baxter.core.world import Atom, Literal, Perceived, State
from iropro_testbed.scenario.disturbed import DisturbanceWatch, nearest_object, relocated_parameters
from iropro_testbed.scenario.format import (
    ChangeType,
    CopyAction,
    Demonstrate,
    EditConditions,
    GripperStep,
    LiteralSpec,
    PoseStep,
    Scenario,
    SolveProblem,
)

DOMAIN = "scenario"
SAFE_LIFT = 0.10  # m above a keyframe when travelling between keyframes
#: m a scripted user presses a suction cup onto the object's perceived top face before closing
#: (as a person pushes a cup on; a cup stopped on the perceived top rested a hair above the true
#: one on every run, did not seal, and cost a failed close of 1 s), and again when it did not seal.
SUCTION_PRESS = 0.004


@dataclass
class Check:
    what: str
    ok: bool
    detail: str = ""


@dataclass
class SessionResult:
    scenario: str
    seed: int
    checks: list[Check] = field(default_factory=list)
    plan_lengths: list[int] = field(default_factory=list)
    plans: list[list[str]] = field(default_factory=list)
    actions: list[str] = field(default_factory=list)  # taught schemas as PDDL, for the report
    pddl: list[dict[str, str]] = field(default_factory=list)  # per solve: the PDDL sent to the planner
    planning_s: list[float] = field(default_factory=list)
    execution_sim_s: float = 0.0
    execution_wall_s: float = 0.0
    error: str = ""
    disturbed: list[dict[str, Any]] = field(default_factory=list)  # see iropro_testbed/scenario/disturbed.py
    watched: list[str] = field(default_factory=list)  # the windows checked and what each moved
    #: wall seconds of each operation, in order ("demonstrate NAME", "solve NAME" incl. execution,
    #: ...) and of the closing checks: where a run's time goes (issue 18's seconds-per-run target)
    phases_s: list[tuple[str, float]] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.error and all(c.ok for c in self.checks)

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario,
            "seed": self.seed,
            "ok": self.ok,
            "error": self.error,
            "checks": [c.__dict__ for c in self.checks],
            "plan_lengths": self.plan_lengths,
            "plans": self.plans,
            "actions": self.actions,
            "pddl": self.pddl,
            "planning_s": self.planning_s,
            "execution_sim_s": self.execution_sim_s,
            "execution_wall_s": self.execution_wall_s,
            "disturbed": self.disturbed,
            "watched": self.watched,
            "phases_s": [[k, round(v, 3)] for k, v in self.phases_s],
        }


#: The scenario file's word for each operation (``phases_s`` rows).
_OP_WORD = {
    Demonstrate: "demonstrate",
    EditConditions: "edit",
    ChangeType: "change_type",
    CopyAction: "copy",
    SolveProblem: "solve",
}


def _phase_name(op: Any) -> str:
    """``demonstrate stack-claw``, ``solve tower5``, ``edit move``: an operation in a timing row."""
    return f"{_OP_WORD[type(op)]} {getattr(op, 'name', None) or op.action}"


def in_scene_names(text: str, scene_of: dict[str, str]) -> str:
    """``text`` with perception's names (``obj1`` ...) replaced by the scene's (``base1`` ...),
    whole words only (``obj1`` is not part of ``obj10``): what a scenario's author wrote."""
    if not scene_of:
        return text
    pattern = re.compile(
        r"(?<![\w?-])(" + "|".join(map(re.escape, sorted(scene_of, key=len, reverse=True))) + r")(?![\w-])"
    )
    return pattern.sub(lambda m: scene_of[m.group(1)], text)


def one_line(text: str) -> str:
    """A multi-line text (a diagnosis, an execution report) as one table cell: lines joined by ' | '."""
    return " | ".join(l.strip() for l in text.splitlines() if l.strip())


def literal(spec: LiteralSpec, variables: bool = False) -> Literal:
    args = tuple(("?" + a.lstrip("?")) if variables else a for a in spec.args)
    return Literal(Atom(spec.predicate, args), spec.positive)


class Session:
    """Plays the operations of one scenario on the product's ``stack`` (an
    :class:`iropro_baxter.compose.Stack`: teacher, library, planner, world, robot IO, executors);
    ``truth`` (the ground truth as perceived), ``truth_raw`` and ``now`` are the test bed's (see
    :func:`iropro_testbed.scenario.runner.run_one`). ``log`` gets each line of the plan
    executor's progress (the runner passes ``rospy.loginfo``: a failed run's steps are in its
    node's log, ``ros/log/iropro_scenario.log``, and on ``/rosout``)."""

    def __init__(
        self,
        scenario: Scenario,
        *,
        stack: Any,
        truth: Any,
        truth_raw: Any,
        now: Any,
        seed: int = 0,
        log: Callable[[str], None] = lambda _line: None,
    ) -> None:
        self.s, self.stack, self.log = scenario, stack, log
        self.teacher, self.lib, self.planner = stack.teacher, stack.library, stack.planner
        self.detect, self.io = stack.detect, stack.io
        self.motion = getattr(stack, "motion", None)  # every move planned and checked (None: unchecked fakes)
        self.truth, self.truth_raw, self.now = truth, truth_raw, now
        self.result = SessionResult(scenario.name, seed)
        table_z = (scenario.scene.get("table") or {}).get("top_z", TABLE.top_z)
        self.watch = DisturbanceWatch(truth_raw, float(table_z))  # "nothing else is disturbed"
        self._demo_obj: set[str] = set()  # inference's obj of the current demonstration (scene name)
        self._demo_grasped: set[str] = set()  # what its closes held (ground truth), if inference names no obj
        self._taught: dict[str, tuple[Check, str]] = {}  # action → its "taught" check, signature as taught

    def translate(self, perceived: Perceived) -> dict[str, str]:
        """Scene object name → perceived name (nearest perceived box within 4 cm of the object)."""
        out: dict[str, str] = {}
        objects = self.truth_raw()["objects"]
        for name, o in objects.items():
            best = min(
                (
                    (math.dist(o["position"], lm.position), n)
                    for n, lm in perceived.landmarks.items()
                    if lm.type != "position"
                ),
                default=None,
            )
            if best is not None and best[0] < 0.04:
                out[name] = best[1]
        return out

    def _tr(self, spec: LiteralSpec, names: dict[str, str]) -> LiteralSpec:
        return LiteralSpec(spec.predicate, tuple(names.get(a, a) for a in spec.args), spec.positive)

    def check(self, what: str, ok: bool, detail: str = "") -> None:
        self.result.checks.append(Check(what, bool(ok), detail))

    def run(self) -> SessionResult:
        self.lib.create_domain(DOMAIN)
        try:
            self.watch.start()
            for i, op in enumerate(self.s.operations):
                t0 = time.monotonic()
                try:
                    if isinstance(op, Demonstrate):
                        self._watched_demonstration(op)
                    else:
                        getattr(self, "_" + type(op).__name__)(op)
                finally:
                    self.result.phases_s.append((_phase_name(op), time.monotonic() - t0))
        except Exception as e:  # the scenario fails with the reason; the table shows it
            self.result.error = f"{type(e).__name__}: {e}"
        t0 = time.monotonic()
        self._check_disturbed()
        self._after_edits()
        e = self.s.expect
        if e.demonstrations is not None:
            self.check(
                "demonstrations",
                self.s.demonstrations == e.demonstrations,
                f"{self.s.demonstrations} (expected {e.demonstrations})",
            )
        if e.edits is not None:
            self.check("edits", self.s.edits == e.edits, f"{self.s.edits} (expected {e.edits})")
        self.result.phases_s.append(("final checks", time.monotonic() - t0))
        return self.result

    def _after_edits(self) -> None:
        """The ``taught NAME`` checks show each action's types as they are at the end (after the
        scenario's edits and type changes), and the result carries the domain's PDDL."""
        try:
            now = {a.name: a.schema.signature() for a in self.lib.actions(DOMAIN)}
            if now:
                self.result.actions = [self.lib.export_pddl(DOMAIN)]
        except Exception:  # the library is unusable: the run has failed already, keep its reason
            return
        for name, (check, taught) in self._taught.items():
            if name in now:
                check.detail = now[name] + ("" if now[name] == taught else f" (as demonstrated: {taught})")

    # ------------------------------------------------------- nothing else is disturbed
    def _check_disturbed(self) -> None:
        """Close the last window and report; the check fails the run unless the scenario opts out."""
        try:
            self.watch.finish()
        except Exception as e:  # the simulator is gone: the run has failed already, keep its reason
            if not self.result.error:
                self.result.error = f"nothing disturbed: the ground truth could not be read: {e}"
        self.result.disturbed = [d.to_dict() for d in self.watch.found]
        self.result.watched = list(self.watch.windows)
        if self.s.expect.nothing_disturbed:
            self.check("nothing disturbed", not self.watch.found, "; ".join(self.watch.texts))

    def _watched_demonstration(self, op: Demonstrate) -> None:
        """A demonstration inside a ground-truth window: only what it moved (and its riders) may move."""
        label = f"demonstration {op.name}"
        self._demo_obj, self._demo_grasped = set(), set()
        self.watch.begin(label)
        try:
            self._Demonstrate(op)
        finally:
            self.watch.end(label, self._demo_obj or self._demo_grasped)

    def _demonstrated_object(self, recorded: Any, action: Any, names: dict[str, str]) -> set[str]:
        """Scene name of inference's ``obj``: the landmark of the recorded pose that became ``obj``."""
        perceived_to_scene = {p: s for s, p in names.items()}
        refs = [st.reference for st in recorded.steps if isinstance(st, PoseKeyframe)]
        taught = [st.reference for st in action.program.steps if isinstance(st, PoseKeyframe)]
        return {perceived_to_scene[r] for r, t in zip(refs, taught) if t == "obj" and r in perceived_to_scene}

    def _watched_runner(self, run_program: Any, domain: Any, actions: list[Any]) -> Any:
        """``run_program`` of the plan executor inside a ground-truth window per executed step. The
        step's relocated object is its ``on ?obj ?to`` add effect's first argument, bound to the
        perceived landmark the step runs on, matched to the ground-truth object at that place."""
        step_no = {"k": 0}

        def action_of(program: Any, binding: Any) -> Any:
            """The taught action whose program runs: the same object, else the only equal one or
            the only one with these parameter names (a copied action has an equal program)."""
            for a in actions:
                if a.program is program:
                    return a
            equal = [a for a in actions if a.program == program]
            named = [a for a in actions if {p.name for p in a.schema.parameters} == set(binding)]
            return equal[0] if len(equal) == 1 else named[0] if len(named) == 1 else (equal or [None])[0]

        def run(program: Any, landmarks: Any, binding: Any) -> Any:
            step_no["k"] += 1
            taught = action_of(program, binding)
            before = self.watch.frame()
            scene = {
                a: (
                    nearest_object(before, landmarks[a].position)
                    if a in landmarks and landmarks[a].type != "position"
                    else None
                )
                or a
                for a in binding.values()
            }
            name = taught.name if taught is not None else "?"
            args = (
                [scene[binding[p.name]] for p in taught.schema.parameters]
                if taught is not None
                else [scene[a] for a in binding.values()]
            )
            label = f"step {step_no['k']} ({' '.join([name] + args)})"
            moved = (
                {scene[binding[p]] for p in relocated_parameters(taught.schema.add_effects) if p in binding}
                if taught is not None
                else set()
            )
            self.watch.begin(label)
            try:
                return run_program(program, landmarks, binding)
            finally:
                self.watch.end(label, moved)

        return run

    # ------------------------------------------------------------------ teaching
    def _move(self, arm: str, target: tuple[float, float, float], q: tuple, along_tool: bool = False) -> None:
        """With the product's motion port (always, on ROS): one planned teleoperation, as the GUI's
        gizmo does (:func:`~iropro_baxter.core.moves.teleop_to`): a collision-checked joint motion
        to an approach point (above the target while carrying, else back along the tool axis) and
        straight in. Without one (kinematic fakes): lift, go across above ``target``, descend;
        with ``along_tool`` (a tilted gripper about to grasp from the side) descend to a point
        SAFE_LIFT back along the tool axis and then go in along it."""
        if self.motion is not None:
            teleop_to(self.io, arm, target, q, linear_steps=4, motion=self.motion)
            return
        here_pose = self.io.endpoint_pose(arm)
        here = here_pose[0]
        start = back_along_tool((target, q), SAFE_LIFT)[0] if along_tool else target
        high = max(target[2], start[2]) + SAFE_LIFT
        if here[2] < high - 0.01:  # near the table: leave it vertically first
            teleop_to(self.io, arm, (here[0], here[1], high), here_pose[1], linear_steps=3)
        teleop_to(self.io, arm, (start[0], start[1], high), q)  # across, above the target
        teleop_to(self.io, arm, start, q, linear_steps=4)  # straight down
        if along_tool:
            teleop_to(self.io, arm, target, q, linear_steps=4)  # in along the tool axis

    def _Demonstrate(self, op: Demonstrate) -> None:
        before: Perceived = self.teacher.begin_demonstration(DOMAIN, op.name, op.arm)
        names = self.translate(before)
        ref_used = "base"
        try:
            for k, st in enumerate(op.steps):
                if isinstance(st, GripperStep):
                    held = self.teacher.gripper(close=st.close)
                    if st.close and not held:
                        held = self._press_and_retry(op.arm, ref_used)
                    if st.close and held:  # ground truth, only for "nothing else is disturbed"
                        self._demo_grasped.add((self.truth_raw().get("grasped") or {}).get(op.arm) or "")
                    if st.close and not held:
                        raise RuntimeError(f"demonstration {op.name}: step {k + 1}: the gripper closed on nothing")
                    continue
                assert isinstance(st, PoseStep)
                if st.relative_to == "base":
                    target = st.offset
                else:
                    ref = names.get(st.relative_to, st.relative_to)
                    lm = before.landmarks.get(ref)
                    if lm is None:
                        raise RuntimeError(
                            f"demonstration {op.name}: step {k + 1}: {st.relative_to!r} was not "
                            f"detected (seen: {sorted(before.landmarks)})"
                        )
                    x, y, z = lm.position
                    top = z + lm.dims[2] / 2
                    target = (x + st.offset[0], y + st.offset[1], top + st.offset[2])
                closes_next = (
                    k + 1 < len(op.steps) and isinstance(op.steps[k + 1], GripperStep) and op.steps[k + 1].close
                )
                if closes_next and gripper_kind(self.io, op.arm) == "suction":
                    target = (target[0], target[1], target[2] - SUCTION_PRESS)
                self._move(
                    op.arm, target, gripper_down_tilted(st.yaw, st.pitch), along_tool=st.pitch > 0.3 and closes_next
                )
                ref_used = "base" if st.relative_to == "base" else ref
                self.teacher.save_pose(reference=ref_used)
            here = self.io.endpoint_pose(op.arm)
            up = (here[0][0], here[0][1], here[0][2] + SAFE_LIFT)
            teleop_to(self.io, op.arm, up, here[1], linear_steps=3, motion=self.motion)
            recorded = self.teacher.demo.recorder.program if self.teacher.demo is not None else None
            action = self.teacher.finish()
            if recorded is not None:
                self._demo_obj = self._demonstrated_object(recorded, action, names)
        except Exception:
            self.teacher.cancel()
            raise
        self.check(f"taught {op.name}", True, action.schema.signature())
        self._taught[action.name] = (self.result.checks[-1], action.schema.signature())

    def _press_and_retry(self, arm: str, reference: str) -> bool:
        """A suction cup that did not seal although it was pressed on (:data:`SUCTION_PRESS`):
        like a person, press it that much deeper, save that pose instead and close again
        (perceived tops are off by a millimetre or two; 8 mm below the perceived top at the
        most). The failed close and the pose it was tried at are taken out of the demonstration."""
        if gripper_kind(self.io, arm) != "suction":
            return False
        steps = len(self.teacher.demo.recorder.program.steps)
        self.teacher.delete_step(steps - 1)  # the close that did not hold
        self.teacher.delete_step(steps - 2)  # the pose it was tried at
        self.io.gripper(arm, False)
        (x, y, z), q = self.io.endpoint_pose(arm)
        teleop_to(self.io, arm, (x, y, z - SUCTION_PRESS), q, linear_steps=2, motion=self.motion)
        self.teacher.save_pose(reference=reference)
        return bool(self.teacher.gripper(close=True))

    def _EditConditions(self, op: EditConditions) -> None:
        types = self.lib.domain(DOMAIN).types

        def edit(a: Any) -> Any:
            for where, specs, fn in (
                ("precondition", op.add_preconditions, edits.add_literal),
                ("effect", op.add_effects, edits.add_literal),
                ("precondition", op.remove_preconditions, edits.remove_literal),
                ("effect", op.remove_effects, edits.remove_literal),
            ):
                for sp in specs:
                    a = fn(a, where, literal(sp, variables=True), types)
            return a

        self.lib.edit_action(DOMAIN, op.action, edit)

    def _ChangeType(self, op: ChangeType) -> None:
        types = self.lib.domain(DOMAIN).types
        self.lib.edit_action(DOMAIN, op.action, lambda a: edits.change_type(a, op.parameter, op.type, types))

    def _CopyAction(self, op: CopyAction) -> None:
        existing = [a.name for a in self.lib.actions(DOMAIN)]
        src = self.lib.action(DOMAIN, op.action)
        self.lib.save_action(DOMAIN, edits.copy_action(src, existing, op.new_name))

    # ------------------------------------------------------------------ problems
    def _record_pddl(self, solve: str, result: Any, domain: Any, problem: Problem) -> None:
        """``--json``'s ``pddl``: the domain and problem text the planner was given (perception's
        object names, reach facts included), else as the writer makes them from the library."""
        task = getattr(result, "task", None)
        if task is None:
            from iropro_baxter.core.pddl.writer import to_pddl

            try:
                task = to_pddl(domain, problem)
            except Exception as e:  # a task that cannot be written: say so in the field
                self.result.pddl.append({"solve": solve, "domain": "", "problem": "", "error": str(e)})
                return
        self.result.pddl.append({"solve": solve, "domain": task.domain_text, "problem": task.problem_text})

    def _SolveProblem(self, op: SolveProblem) -> None:
        perceived = self.detect()
        names = self.translate(perceived)
        goals = frozenset(literal(self._tr(g, names)) for g in op.goals)
        truth_goals = frozenset(literal(g) for g in op.goals)
        problem = Problem(op.name, perceived.state, goals)
        domain = self.lib.domain(DOMAIN)
        t0 = time.monotonic()
        result = self.planner.plan(domain, problem, mode=op.planner, timeout=30.0)
        self.result.planning_s.append(time.monotonic() - t0)
        outcome = getattr(result.outcome, "value", str(result.outcome))
        has_plan = outcome in ("plan", "goal_already_true")
        scene_of = {p: s for s, p in names.items()}
        self._record_pddl(op.name, result, domain, problem)
        diagnosis = getattr(result, "diagnosis", None)
        why = f" | {one_line(diagnosis.english())}" if not has_plan and diagnosis is not None else ""
        self.check(
            f"{op.name}: plan {'found' if op.expect_plan else 'not found'}",
            has_plan == op.expect_plan,
            in_scene_names(f"{outcome}: {result.message}{why}", scene_of),
        )
        if op.expect_diagnosis and not has_plan:
            got = [str(c) for c in diagnosis.codes()] if diagnosis is not None else []
            missing = [c for c in op.expect_diagnosis if c not in got]
            self.check(
                f"{op.name}: diagnosis",
                not missing,
                f"codes {', '.join(got) or 'none'}" + (f" (missing {', '.join(missing)})" if missing else ""),
            )
        if not has_plan:
            return
        n = len(result.steps)
        self.result.plan_lengths.append(n)
        self.result.plans.append([str(st) for st in result.steps])
        self.result.actions = [self.lib.export_pddl(DOMAIN)]
        if op.expect_length is not None:
            self.check(f"{op.name}: plan length", n == op.expect_length, f"{n} (expected {op.expect_length})")
        if op.max_length is not None:
            self.check(f"{op.name}: plan length", n <= op.max_length, f"{n} (at most {op.max_length})")
        if op.execute == "none":
            return
        actions = self.lib.actions(DOMAIN)
        ex = self.stack.plan_executor(
            domain,
            actions,
            mode=op.planner,
            timeout=30.0,
            progress=lambda i, n, msg: self.log(f"{self.s.name} {op.name} [{i}/{n}]: {msg}"),
        )
        if not callable(getattr(ex, "run_program", None)):  # the check must never vanish silently
            raise RuntimeError(
                "nothing disturbed: the plan executor has no run_program to watch; update "
                "Session._watched_runner for the executor's new step hook"
            )
        ex.run_program = self._watched_runner(ex.run_program, domain, actions)  # "nothing else is disturbed"
        s0, w0 = self.now(), time.monotonic()
        report = ex.execute(problem, result.steps, perceived)  # planned from it just now: nothing moved
        self.result.execution_sim_s += self.now() - s0
        self.result.execution_wall_s += time.monotonic() - w0
        self.check(f"{op.name}: executed", report.success, in_scene_names(one_line(report.english()), scene_of))
        # what perception sees at the end: the executor's detection after its last step (nothing
        # moved since; a detection of our own cost 0.3-0.9 s per solve), else a fresh one. Late
        # physics (a tower settling after it) is what the ground-truth check below catches.
        final = report.final if report.final is not None else self.detect()
        if self.s.expect.goal_perceived:
            unmet = [in_scene_names(str(g), scene_of) for g in goals if not final.state.holds(g)]
            self.check(f"{op.name}: goal perceived", not unmet, "unmet: " + ", ".join(unmet) if unmet else "")
        if self.s.expect.goal_ground_truth:
            truth_state: State = self.truth().state
            unmet = [str(g) for g in truth_goals if not truth_state.holds(g)]
            self.check(f"{op.name}: goal in ground truth", not unmet, "unmet: " + ", ".join(unmet) if unmet else "")
