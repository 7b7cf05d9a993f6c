"""Executor ROS node: actionlib servers ``~execute_plan`` (iropro_msgs/ExecutePlan) and
``~execute_action`` (iropro_msgs/ExecuteAction), a thin layer over
:class:`~iropro_baxter.execution.plan_executor.PlanExecutor` and
:class:`~iropro_baxter.execution.program_executor.ProgramExecutor`.

Why a node: the GUI and scripts start, follow (feedback: step, message) and cancel executions
without holding the robot connection themselves. Cancel (actionlib preempt) stops the arm at its
next motion boundary, where it holds. A paused step is decided by the goal's ``on_failure``
policy; ``confirm_each_step`` waits for a call of ``~confirm`` (std_srvs/SetBool: true = go,
false = stop), which the GUI offers as a button.

Parameters: ``~library`` (SQLite path, required), ``~world`` (``perception``: the
``/iropro/detect`` service, default; ``ground_truth``: TESTS/BENCHMARKS ONLY), ``~planner``
(default mode, auto), ``~planner_timeout`` (s, 10).
"""

from __future__ import annotations

import threading
from typing import Any, Callable, Optional

from iropro_baxter.core.domain import Problem
from iropro_baxter.core.pddl.plans import PlanStep
from iropro_baxter.core.world import Atom, Literal, Perceived, WorldError
from iropro_baxter.execution.plan_executor import Decision, PlanExecutor, action_programs
from iropro_baxter.execution.program_executor import ExecutionError, ProgramExecutor


def parse_literal(text: str) -> Literal:
    """``(on a b)`` or ``(not (clear a))`` → Literal; raises WorldError saying what is wrong."""
    toks = text.replace("(", " ( ").replace(")", " ) ").split()
    positive = True
    if toks[:2] == ["(", "not"] and toks[-1] == ")":
        positive, toks = False, toks[2:-1]
    if len(toks) < 3 or toks[0] != "(" or toks[-1] != ")" or "(" in toks[1:-1] or ")" in toks[1:-1]:
        raise WorldError(f"goal {text!r}: write a literal like (on cube1 posB) or (not (clear posA))")
    return Literal(Atom(toks[1], tuple(toks[2:-1])), positive)


def parse_step(text: str) -> PlanStep:
    toks = text.strip().strip("()").split()
    if not toks:
        raise WorldError(f"plan step {text!r}: write it like (move-base base1 posA posB)")
    return PlanStep(toks[0], tuple(toks[1:]))


class ExecutorNode:
    """Owns the robot connection, the library and one planner; one execution at a time."""

    def __init__(self) -> None:
        import actionlib
        import rospy
        from std_srvs.srv import SetBool, SetBoolResponse

        from iropro_msgs.msg import ExecuteActionAction, ExecutePlanAction

        from iropro_baxter.core.library import Library
        from iropro_baxter.teaching.recorder import RosRobotIO

        self.library = Library(rospy.get_param("~library"))
        self.mode = rospy.get_param("~planner", "auto")
        self.planner_timeout = float(rospy.get_param("~planner_timeout", 10.0))
        self.detect = self._world_source(rospy.get_param("~world", "perception"))
        self.io = RosRobotIO()
        self.programs = ProgramExecutor(self.io)
        self._planner: Any = None
        self._confirm = threading.Event()
        self._confirm_answer = False
        self._current: Optional[PlanExecutor] = None

        def confirm_srv(req: Any) -> Any:
            self._confirm_answer = bool(req.data)
            self._confirm.set()
            return SetBoolResponse(True, "go" if req.data else "stop")

        rospy.Service("~confirm", SetBool, confirm_srv)
        self.plan_server = actionlib.SimpleActionServer("~execute_plan", ExecutePlanAction, self.on_plan, False)
        self.plan_server.register_preempt_callback(self._cancel)
        self.plan_server.start()
        self.action_server = actionlib.SimpleActionServer("~execute_action", ExecuteActionAction, self.on_action,
                                                          False)
        self.action_server.register_preempt_callback(self._cancel)
        self.action_server.start()
        rospy.loginfo("executor: ready (~execute_plan, ~execute_action, ~confirm)")

    @staticmethod
    def _world_source(kind: str) -> Callable[[], Perceived]:
        if kind == "ground_truth":
            from iropro_baxter.teaching.ground_truth_world import GroundTruthWorld

            return GroundTruthWorld().detect
        from iropro_baxter.robot.perception import detect_world

        return detect_world

    def _cancel(self) -> None:
        """actionlib preempt: stop the program (arm holds) and any further step."""
        if self._current is not None:
            self._current.cancel()
        else:
            self.programs.stop()
        self._confirm_answer = False
        self._confirm.set()

    def planner(self) -> Any:
        if self._planner is None:
            from iropro_baxter.core.planning.planner import Planner

            self._planner = Planner()
        return self._planner

    # ------------------------------------------------------------ ExecutePlan
    def on_plan(self, goal: Any) -> None:
        from iropro_msgs.msg import ExecutePlanFeedback, ExecutePlanResult

        result = ExecutePlanResult()
        try:
            domain = self.library.domain(goal.domain)
            actions = self.library.actions(goal.domain)
            base = self.library.problem(goal.domain, goal.problem) if goal.problem else None
            goals = set(base.goals) if base else set()
            goals |= {parse_literal(g) for g in goal.goals}
            now = self.detect()
            init = now.state.with_atoms(now.state.atoms | (base.init.atoms if base else frozenset())) if base \
                else now.state
            problem = Problem(goal.problem or "goal", init, frozenset(goals))
            mode = goal.planner or self.mode
            steps = [parse_step(s) for s in goal.steps]
            if not steps:
                res = self.planner().plan(domain, problem, mode, self.planner_timeout)
                if not res.ok:
                    raise WorldError(f"no plan ({res.outcome.value}): {res.message}")
                steps = list(res.steps)
        except Exception as e:  # bad request: say why, robot untouched
            result.message = f"cannot execute: {e}"
            self.plan_server.set_aborted(result, result.message)
            return
        policy = Decision(goal.on_failure or "abort")

        def progress(i: int, n: int, msg: str) -> None:
            self.plan_server.publish_feedback(ExecutePlanFeedback(step=i, total=n, message=msg))

        def confirm(i: int, n: int, step: str) -> bool:
            self._confirm.clear()
            progress(i, n, f"waiting for confirmation (~confirm) of step {i} of {n}: {step}")
            self._confirm.wait()
            return self._confirm_answer

        ex = PlanExecutor(domain, action_programs(actions), self.detect, self.programs.run,
                          plan=lambda d, p: self.planner().plan(d, p, mode, self.planner_timeout),
                          decide=lambda f: policy, confirm=confirm if goal.confirm_each_step else None,
                          progress=progress, stop_robot=self.programs.stop)
        self._current = ex
        try:
            r = ex.execute(problem, steps)
        finally:
            self._current = None
        result.success, result.goal_holds, result.done, result.skipped = r.success, r.goal_holds, r.done, r.skipped
        result.failures = [f.english() for f in r.failures]
        result.unmet_goals, result.replans, result.cancelled = r.unmet_goals, r.replans, r.cancelled
        result.message = r.message
        if r.cancelled:
            self.plan_server.set_preempted(result, r.message)
        elif r.success:
            self.plan_server.set_succeeded(result, r.message)
        else:
            self.plan_server.set_aborted(result, r.message)

    # ---------------------------------------------------------- ExecuteAction
    def on_action(self, goal: Any) -> None:
        from iropro_msgs.msg import ExecuteActionFeedback, ExecuteActionResult

        from iropro_baxter.execution.program_executor import Cancelled

        result = ExecuteActionResult()
        try:
            if len(goal.parameters) != len(goal.objects):
                raise ExecutionError(0, "give one object per parameter (parameters and objects differ in length)")
            taught = self.library.action(goal.domain, goal.action)
            binding = dict(zip(goal.parameters, goal.objects))
            scene = self.detect()
            g = taught.schema.ground(binding)
            unmet = g.unmet(scene.state) if goal.check_preconditions else []
            if unmet:
                raise ExecutionError(0, f"{g} cannot run now: " + "; ".join(l.negate().english() for l in unmet))
            self.programs.run(taught.program, scene.landmarks, binding,
                              lambda k, m: self.action_server.publish_feedback(
                                  ExecuteActionFeedback(keyframe=k, message=m)))
        except Cancelled as e:
            result.message = str(e)
            self.action_server.set_preempted(result, result.message)
            return
        except Exception as e:  # ExecutionError, library or world errors: all reported, never raised
            result.message = str(e)
            self.action_server.set_aborted(result, result.message)
            return
        result.success, result.message = True, f"{goal.action} done"
        self.action_server.set_succeeded(result, result.message)


def main() -> None:
    import rospy

    rospy.init_node("executor")
    node = ExecutorNode()
    rospy.on_shutdown(lambda: node._planner.close() if node._planner is not None else None)
    rospy.spin()


if __name__ == "__main__":
    main()
