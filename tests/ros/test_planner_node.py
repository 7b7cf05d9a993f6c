"""The planner node on the session's private master: ~plan service and the jsk /pddl_planner action."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Iterator

import pytest

from iropro_testbed.rosproc import Proc, wait_until

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "planning"))
from paper_tasks import paper_tasks, unsolvable_house  # noqa: E402

from iropro_baxter.core.pddl import to_pddl  # noqa: E402

pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def planner_node(ros_node: str, ros_master: dict[str, str], tmp_path_factory: pytest.TempPathFactory) -> Iterator[Proc]:
    import rosservice

    log = tmp_path_factory.mktemp("planner") / "planner.log"
    proc = Proc([sys.executable, "-m", "iropro_baxter.nodes.planner_node"], ros_master, log)
    wait_until(lambda: "/planner/plan" in (rosservice.get_service_list() or []) or not proc.alive(), 60.0,
               "/planner/plan")
    assert proc.alive(), proc.output()[-3000:]
    yield proc
    proc.stop()


def test_plan_service(planner_node: Proc) -> None:
    import rospy
    from iropro_msgs.srv import Plan

    call = rospy.ServiceProxy("/planner/plan", Plan)
    d, p, opt = paper_tasks()["swap2"]
    t = to_pddl(d, p)
    r = call(domain_pddl=t.domain_text, problem_pddl=t.problem_text, planner="", timeout=5.0)
    assert r.outcome == "plan" and r.success and len(r.steps) == opt
    assert r.total_time < 1.0
    d, p = unsolvable_house()
    t = to_pddl(d, p)
    r = call(domain_pddl=t.domain_text, problem_pddl=t.problem_text, planner="ff", timeout=5.0)
    assert r.outcome == "unsolvable" and "stackable" in r.diagnosis and '"fixes"' in r.diagnosis_json
    r = call(domain_pddl="(define (domain", problem_pddl="", planner="", timeout=5.0)
    assert r.outcome == "pddl_error" and not r.success


def test_jsk_action(planner_node: Proc) -> None:
    import actionlib
    import rospy
    from pddl_msgs.msg import PDDLAction, PDDLDomain, PDDLObject, PDDLPlannerAction, PDDLPlannerGoal, PDDLProblem

    client = actionlib.SimpleActionClient("/pddl_planner", PDDLPlannerAction)
    assert client.wait_for_server(rospy.Duration(20))
    # the way iRoPro sends it: literal `object - element` hierarchy, (not(clear ...)) in :init
    dom = PDDLDomain(name="iropro", requirements=":typing :strips",
                     types=["element", "position - element", "object - element", "cube - object"],
                     predicates=["(clear ?obj1 - element)", "(on ?obj2 - object ?obj1 - element)"],
                     actions=[PDDLAction(name="move", parameters="(?obj1 - object ?posA - position ?posB - position)",
                                         precondition="(and (on ?obj1 ?posA) (clear ?posB))",
                                         effect="(and (on ?obj1 ?posB) (not (on ?obj1 ?posA)) (clear ?posA) "
                                                "(not (clear ?posB)))")])
    objs = [PDDLObject(name=n, type=t) for n, t in [("obj1", "cube"), ("obj2", "cube"), ("posA", "position"),
                                                     ("posB", "position"), ("posC", "position")]]
    prob = PDDLProblem(name="swap", domain="iropro", objects=objs,
                       initial=["(on obj1 posA)", "(on obj2 posB)", "(not(clear posA))", "(not(clear posB))",
                                "(clear posC)"], goal="(and (on obj1 posB) (on obj2 posA))")
    client.send_goal(PDDLPlannerGoal(domain=dom, problem=prob, max_planning_time=rospy.Duration(5)))
    assert client.wait_for_result(rospy.Duration(20))
    res = client.get_result()
    assert client.get_state() == actionlib.GoalStatus.SUCCEEDED, res.data
    assert [s.action for s in res.sequence] == ["move"] * 3
    assert res.sequence[0].args[0] in ("obj1", "obj2") and res.data[0] == "outcome: plan"
    prob.goal = "(on obj1 posA)"  # already true: succeeded with an empty plan (jsk aborted)
    client.send_goal(PDDLPlannerGoal(domain=dom, problem=prob, max_planning_time=rospy.Duration(5)))
    assert client.wait_for_result(rospy.Duration(20))
    assert client.get_state() == actionlib.GoalStatus.SUCCEEDED and client.get_result().sequence == []
    assert client.get_result().data[0] == "outcome: goal_already_true"
