"""Planner ROS node: our ``~plan`` service (iropro_msgs/Plan) and the jsk ``pddl_planner``
action (pddl_msgs/PDDLPlanner on ``/pddl_planner``), both on one pool of warm planner workers.

Why the jsk action: iRoPro and other jsk clients send ``PDDLPlannerGoal`` messages; serving the
md5-identical action lets them work unchanged, but with a timeout (``max_planning_time``),
distinct outcomes (in ``result.data``) and validated plans. A goal that is already true returns
an empty sequence (succeeded), unlike jsk's server which aborted. Preemption kills that goal's
search only.

Requests are served concurrently, up to ``~workers`` at once; the others queue, and a request
never waits past its own timeout (it is answered ``timeout``, saying it waited in the queue).
A timeout of 0 means ``~default_timeout``; any other value must be 0 < t <= 60 s (NaN, negative,
inf or larger: outcome ``pddl_error`` naming ``timeout``). PDDL texts are limited to 1 MB each and
problems to 100 objects (``iropro_baxter.core.planning.limits``).

Parameters: ``~planner`` (default mode, auto), ``~default_timeout`` (s, 10), ``~mem_mb`` (2048),
``~workers`` (planner worker processes, ``min(2, cpu count)``), ``~action_name`` (/pddl_planner).
"""

from __future__ import annotations

import json
import threading
import traceback
from typing import Any

from iropro_baxter import compose
from iropro_baxter.core.errors import internal_error_text
from iropro_baxter.core.pddl.plans import format_ff
from iropro_baxter.core.planning.planner import Outcome, PlanResult
from iropro_baxter.core.planning.pool import default_size


def jsk_domain_text(d: Any) -> str:
    """A pddl_msgs/PDDLDomain as PDDL text, the way jsk's pddl.py writes it."""
    out = [f"(define (domain {d.name})", f"(:requirements {d.requirements})" if d.requirements else ""]
    if d.types:
        out.append(f"(:types {' '.join(d.types)})")
    if d.constants:
        out.append(f"(:constants {' '.join(d.constants)})")
    out.append(f"(:predicates {' '.join(d.predicates)})")
    for a in d.actions:
        out.append(
            f"(:action {a.name} :parameters {a.parameters or '()'} "
            f":precondition {a.precondition or '(and)'} :effect {a.effect or '(and)'})"
        )
    return "\n".join(x for x in out if x) + ")\n"


def jsk_problem_text(p: Any) -> str:
    """A pddl_msgs/PDDLProblem as PDDL text (objects grouped per type as ``a b - t``)."""
    groups: dict[str, list[str]] = {}
    for o in p.objects:
        groups.setdefault(o.type, []).append(o.name.strip())
    objs = " ".join(" ".join(v) + (f" - {t}" if t else "") for t, v in groups.items())
    return (
        f"(define (problem {p.name}) (:domain {p.domain}) (:objects {objs})\n"
        f"(:init {' '.join(p.initial)})\n(:goal {p.goal or '(and)'}))\n"
    )


def result_summary(res: PlanResult) -> list[str]:
    """Lines for ``result.data`` / logs: outcome first, then message, diagnosis, FF-style plan."""
    lines = [f"outcome: {res.outcome.value}", f"message: {res.message}"]
    if res.diagnosis:
        lines.append(res.diagnosis.english())
    if res.ok:
        lines.append(format_ff(res.steps))
    lines.append(
        f"search: {res.search} translate {res.translate_s:.3f}s search {res.search_s:.3f}s total {res.total_s:.3f}s"
    )
    return lines


class PlannerNode:
    def __init__(self) -> None:
        import actionlib
        import rospy
        from iropro_msgs.srv import Plan
        from pddl_msgs.msg import PDDLPlannerAction

        self.rospy = rospy
        self.mode = str(rospy.get_param("~planner", "auto"))
        self.default_timeout = float(rospy.get_param("~default_timeout", 10.0))
        self.planner: Any = compose.task_planner(int(rospy.get_param("~mem_mb", 2048)))
        self.planner.worker.resize(int(rospy.get_param("~workers", default_size())))
        self.planner.worker.start()  # warm before advertising: the first calls are fast too
        self.srv = rospy.Service("~plan", Plan, self.on_plan)
        self.server = actionlib.SimpleActionServer(
            str(rospy.get_param("~action_name", "/pddl_planner")),
            PDDLPlannerAction,
            execute_cb=self.on_goal,
            auto_start=False,
        )
        self.server.start()
        rospy.on_shutdown(self.planner.close)
        rospy.loginfo("planner ready (mode %s, %d workers)", self.mode, self.planner.worker.size)

    def _timeout(self, t: float) -> float:
        """0 (the field left empty) means ``~default_timeout``; the planner checks the rest."""
        return self.default_timeout if t == 0 else t

    def _plan(
        self, domain: str, problem: str, mode: str, timeout: float, cancel: threading.Event | None = None
    ) -> PlanResult:
        """One request; a bug is an ``error`` outcome with its traceback logged, never a dead call."""
        try:
            res: PlanResult = self.planner.plan_text(domain, problem, mode, timeout, cancel=cancel)
            return res
        except Exception as e:
            self.rospy.logerr("planner: %s\n%s", internal_error_text(e), traceback.format_exc())
            return PlanResult(Outcome.ERROR, message=internal_error_text(e), mode=mode)

    def on_plan(self, req: Any) -> Any:
        from iropro_msgs.srv import PlanResponse

        res = self._plan(req.domain_pddl, req.problem_pddl, req.planner or self.mode, self._timeout(req.timeout))
        d = res.diagnosis
        return PlanResponse(
            outcome=res.outcome.value,
            success=res.ok,
            steps=[str(s) for s in res.steps],
            message=res.message,
            diagnosis=d.english() if d else "",
            diagnosis_json=json.dumps(d.to_dict()) if d else "",
            search=res.search,
            translate_time=res.translate_s,
            search_time=res.search_s,
            total_time=res.total_s,
        )

    def on_goal(self, goal: Any) -> None:
        from pddl_msgs.msg import PDDLPlannerResult, PDDLStep

        timeout = self._timeout(goal.max_planning_time.to_sec())
        box: dict[str, PlanResult] = {}
        cancel = threading.Event()  # this goal's search only: service calls go on

        def run() -> None:
            box["r"] = self._plan(
                jsk_domain_text(goal.domain), jsk_problem_text(goal.problem), self.mode, timeout, cancel
            )

        t = threading.Thread(target=run, daemon=True)
        t.start()
        while t.is_alive():
            if self.server.is_preempt_requested() or self.rospy.is_shutdown():
                cancel.set()
                t.join(5)
                self.server.set_preempted(PDDLPlannerResult(data=["outcome: cancelled"]))
                return
            t.join(0.05)
        res = box["r"]
        out = PDDLPlannerResult(
            data=result_summary(res),
            use_durative_action=False,
            sequence=[PDDLStep(action=s.action, args=list(s.args)) for s in res.steps],
        )
        if res.ok:
            self.server.set_succeeded(out, res.outcome.value)
        else:
            self.server.set_aborted(out, f"{res.outcome.value}: {res.message}"[:500])


def main() -> None:
    import rospy

    rospy.init_node("planner")
    PlannerNode()
    rospy.spin()


if __name__ == "__main__":
    main()
