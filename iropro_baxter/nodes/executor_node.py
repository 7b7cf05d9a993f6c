"""Executor ROS node: actionlib servers ``~execute_plan`` (iropro_msgs/ExecutePlan) and
``~execute_action`` (iropro_msgs/ExecuteAction), a thin layer over
:class:`~iropro_baxter.execution.plan_executor.PlanExecutor` and
:class:`~iropro_baxter.execution.program_executor.ProgramExecutor`.

Why a node: the GUI and scripts start, follow (feedback: step, message) and cancel executions
without holding the robot connection themselves. Cancel (actionlib preempt) halts both arms at
once, also in the middle of a move (:meth:`Limb.halt`), and no further step starts. A robot that
falls silent (crash, kill -9 of baxter_sim) ends the goal with "robot lost: no
/robot/joint_states for N s"; the next goal waits for the robot to be back, re-enables it (a
restarted robot boots disabled), recalibrates an uncalibrated claw and runs normally. A paused step is decided by the goal's ``on_failure``
policy; ``confirm_each_step`` waits for a call of ``~confirm`` (std_srvs/SetBool: true = go,
false = stop), which the GUI offers as a button.

Parameters: ``~library`` (SQLite path, required), ``~planner`` (default mode, auto),
``~planner_timeout`` (s, 10), ``~robot_wait`` (s a new goal waits for a lost robot to come back, 10).

Its parts come from :mod:`iropro_baxter.compose`. The world source is injected: this node's
``main`` uses perception (the ``/iropro/detect`` service after moving the arms out of the
camera's view); the test bed builds the same node with the simulator's ground truth instead
(``iropro_testbed/executor.py``, ``executor.launch world:=ground_truth``), so the product never
imports the test bed.
"""

from __future__ import annotations

import threading
from typing import Any, Optional

from iropro_baxter import compose
from iropro_baxter.core.baxter import SIDES
from iropro_baxter.core.domain import Problem
from iropro_baxter.core.pddl.plans import PlanStep
from iropro_baxter.core.planning.reach_task import RememberingWorld
from iropro_baxter.core.ports import WorldSource
from iropro_baxter.core.world import WorldError, parse_literal
from iropro_baxter.execution.plan_executor import Decision, PlanExecutor
from iropro_baxter.execution.program_executor import ExecutionError


def parse_step(text: str) -> PlanStep:
    toks = text.strip().strip("()").split()
    if not toks:
        raise WorldError(f"plan step {text!r}: write it like (move-base base1 posA posB)")
    return PlanStep(toks[0], tuple(toks[1:]))


class ExecutorNode:
    """Owns the robot connection, the library and one planner; one execution at a time.

    ``world`` is where each detection comes from (default: perception behind a clear-view move).
    Needs ``rospy.init_node`` first.
    """

    def __init__(self, world: Optional[WorldSource] = None) -> None:
        import actionlib
        import rospy
        from iropro_msgs.msg import ExecuteActionAction, ExecutePlanAction
        from std_srvs.srv import SetBool, SetBoolResponse

        from iropro_baxter.core.library import Library

        self._library_path = rospy.get_param("~library")
        Library(self._library_path).close()  # fail now on a bad path, not at the first goal
        self._local = threading.local()
        self.mode = rospy.get_param("~planner", "auto")
        self.planner_timeout = float(rospy.get_param("~planner_timeout", 10.0))
        self.robot_wait = float(rospy.get_param("~robot_wait", 10.0))
        # every motion planned in the scene of the latest detection (collision-checked)
        self.io, self.motion = compose.motion_service(compose.ros_robot_io())
        # the latest detection is kept: plans bind only what the arm reaches there (IK)
        world = world if world is not None else compose.perception_world(self.io, motion=self.motion)
        self.world = RememberingWorld(world)
        self.motion.latest = lambda: self.world.last
        self.detect = self.world.detect
        self.programs = compose.program_executor(self.io, self.motion)
        self.planner = compose.reach_aware_planner(
            compose.task_planner(),
            self.io,
            lambda: self.library,
            self.world.landmarks,
            self.programs.approach,
            self.motion.collides,
        )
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
        self.action_server = actionlib.SimpleActionServer("~execute_action", ExecuteActionAction, self.on_action, False)
        self.action_server.register_preempt_callback(self._cancel)
        self.action_server.start()
        rospy.loginfo("executor: ready (~execute_plan, ~execute_action, ~confirm)")

    @property
    def library(self) -> Any:
        """This thread's connection (each action server runs goals on its own thread; SQLite
        connections may only be used on the thread that opened them)."""
        from iropro_baxter.core.library import Library

        lib = getattr(self._local, "library", None)
        if lib is None:
            lib = self._local.library = Library(self._library_path)
        return lib

    def _halt(self) -> None:
        """Stop the program and hold both arms now (mid-move too)."""
        self.programs.stop()
        for arm in SIDES:
            try:
                self.io.limb(arm).halt()
            except Exception:  # robot lost: nothing to halt
                pass

    def _prepare(self, arms: tuple[str, ...] = SIDES) -> None:
        """Make the robot ready for a new goal: back (after a loss), enabled, arms free, claws calibrated.

        Raises RobotTimeout saying what is missing, so the goal is aborted with that reason.
        """
        robot = self.io.robot
        if not robot.alive():
            robot.wait_alive(self.robot_wait)
        if not robot.enabled:  # a restarted robot (or simulator) boots disabled
            robot.enable()
        for arm in SIDES:
            self.io.limb(arm).resume()
        for arm in arms:
            g = self.io.gripper_of(arm)
            if g.type() == "electric" and not g.calibrated():  # lost after a restart
                g.calibrate()

    def _cancel(self) -> None:
        """actionlib preempt: halt the arms (they hold) and start no further step."""
        if self._current is not None:
            self._current.cancel()
        else:
            self._halt()
        self._confirm_answer = False
        self._confirm.set()

    # ------------------------------------------------------------ ExecutePlan
    def on_plan(self, goal: Any) -> None:
        from iropro_msgs.msg import ExecutePlanFeedback, ExecutePlanResult

        result = ExecutePlanResult()
        try:
            domain = self.library.domain(goal.domain)
            actions = self.library.actions(goal.domain)
            self._prepare(tuple(sorted({a.program.arm for a in actions})))
            base = self.library.problem(goal.domain, goal.problem) if goal.problem else None
            goals = set(base.goals) if base else set()
            goals |= {parse_literal(g, "goal") for g in goal.goals}
            now = self.detect()
            init = (
                now.state.with_atoms(now.state.atoms | (base.init.atoms if base else frozenset()))
                if base
                else now.state
            )
            problem = Problem(goal.problem or "task", init, frozenset(goals))  # "goal" is reserved in PDDL
            mode = goal.planner or self.mode
            steps = [parse_step(s) for s in goal.steps]
            if not steps:
                res = self.planner.plan(domain, problem, mode, self.planner_timeout)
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

        ex = compose.plan_executor(
            domain,
            actions,
            detect=self.detect,
            runner=self.programs,
            planner=self.planner,
            mode=mode,
            timeout=self.planner_timeout,
            decide=lambda f: policy,
            confirm=confirm if goal.confirm_each_step else None,
            progress=progress,
            stop_robot=self._halt,
        )
        if self.plan_server.is_preempt_requested():  # cancelled while planning: nothing moved
            result.cancelled, result.message = True, "cancelled before the first step"
            self.plan_server.set_preempted(result, result.message)
            return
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

        from iropro_baxter.execution.program_executor import StepCancelled

        result = ExecuteActionResult()
        try:
            if len(goal.parameters) != len(goal.objects):
                raise ExecutionError(0, "give one object per parameter (parameters and objects differ in length)")
            taught = self.library.action(goal.domain, goal.action)
            self._prepare((taught.program.arm,))
            binding = dict(zip(goal.parameters, goal.objects))
            scene = self.detect()
            g = taught.schema.ground(binding)
            unmet = g.unmet(scene.state) if goal.check_preconditions else []
            if unmet:
                raise ExecutionError(0, f"{g} cannot run now: " + "; ".join(l.negate().english() for l in unmet))
            self.programs.run(
                taught.program,
                scene.landmarks,
                binding,
                lambda k, m: self.action_server.publish_feedback(ExecuteActionFeedback(keyframe=k, message=m)),
            )
        except StepCancelled as e:
            result.message = str(e)
            self.action_server.set_preempted(result, result.message)
            return
        except Exception as e:  # ExecutionError, library or world errors: all reported, never raised
            result.message = str(e)
            if self.action_server.is_preempt_requested():  # a halted arm interrupts its move with an error
                self.action_server.set_preempted(result, f"cancelled; the arms hold their position ({e})")
            else:
                self.action_server.set_aborted(result, result.message)
            return
        result.success, result.message = True, f"{goal.action} done"
        self.action_server.set_succeeded(result, result.message)


def run(world: Optional[WorldSource] = None) -> None:
    """Serve until shutdown with ``world`` as the world source (None: perception); the caller has
    called ``rospy.init_node``. The test bed's executor calls this with its ground-truth world."""
    import rospy

    node = ExecutorNode(world)
    rospy.on_shutdown(node.planner.close)
    rospy.spin()


def main() -> None:
    """``rosrun iropro_baxter executor``: the executor node on perception."""
    import rospy

    rospy.init_node("executor")
    kind = rospy.get_param("~world", "perception")
    if kind != "perception":
        raise SystemExit(
            f"executor: ~world:={kind!r} is not a world this node has; it detects with perception. "
            "The simulator's ground truth is the test bed's: roslaunch iropro_baxter executor.launch "
            "world:=ground_truth (runs iropro_testbed/executor.py)"
        )
    run()


if __name__ == "__main__":
    main()
