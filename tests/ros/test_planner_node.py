"""The planner node on the session's private master: ~plan service and the jsk /pddl_planner action,
bounded requests (timeouts named, deep nesting refused) and concurrent clients (issue 17 item 4)."""

from __future__ import annotations

import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Iterator

import pytest

from iropro_testbed.rosproc import Proc, wait_until

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "planning"))
from paper_tasks import paper_tasks, towers, unsolvable_house  # noqa: E402

from iropro_baxter.core.pddl import to_pddl  # noqa: E402

pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def planner_node(ros_node: str, ros_master: dict[str, str], tmp_path_factory: pytest.TempPathFactory) -> Iterator[Proc]:
    import rosservice

    log = tmp_path_factory.mktemp("planner") / "planner.log"
    proc = Proc([sys.executable, "-m", "iropro_baxter.nodes.planner_node"], ros_master, log)
    wait_until(
        lambda: "/planner/plan" in (rosservice.get_service_list() or []) or not proc.alive(), 60.0, "/planner/plan"
    )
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
    dom = PDDLDomain(
        name="iropro",
        requirements=":typing :strips",
        types=["element", "position - element", "object - element", "cube - object"],
        predicates=["(clear ?obj1 - element)", "(on ?obj2 - object ?obj1 - element)"],
        actions=[
            PDDLAction(
                name="move",
                parameters="(?obj1 - object ?posA - position ?posB - position)",
                precondition="(and (on ?obj1 ?posA) (clear ?posB))",
                effect="(and (on ?obj1 ?posB) (not (on ?obj1 ?posA)) (clear ?posA) (not (clear ?posB)))",
            )
        ],
    )
    objs = [
        PDDLObject(name=n, type=t)
        for n, t in [
            ("obj1", "cube"),
            ("obj2", "cube"),
            ("posA", "position"),
            ("posB", "position"),
            ("posC", "position"),
        ]
    ]
    prob = PDDLProblem(
        name="swap",
        domain="iropro",
        objects=objs,
        initial=["(on obj1 posA)", "(on obj2 posB)", "(not(clear posA))", "(not(clear posB))", "(clear posC)"],
        goal="(and (on obj1 posB) (on obj2 posA))",
    )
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


@pytest.mark.parametrize(
    "timeout,words",
    [
        pytest.param(float("nan"), "nan is not a number of seconds", id="ros-plan-timeout-nan"),
        pytest.param(-1.0, "-1 s must be more than 0", id="ros-plan-timeout-negative"),
        pytest.param(float("inf"), "inf s is above the maximum of 60 s", id="ros-plan-timeout-inf"),
        pytest.param(1e9, "1e+09 s is above the maximum of 60 s", id="ros-plan-timeout-1e9"),
    ],
)
def test_bad_timeout_is_a_pddl_error_naming_the_field(planner_node: Proc, timeout: float, words: str) -> None:
    import rospy
    from iropro_msgs.srv import Plan

    d, p, _ = paper_tasks()["swap2"]
    t = to_pddl(d, p)
    r = rospy.ServiceProxy("/planner/plan", Plan)(
        domain_pddl=t.domain_text, problem_pddl=t.problem_text, planner="", timeout=timeout
    )
    assert r.outcome == "pddl_error" and not r.success
    assert r.message.startswith("timeout: ") and words in r.message and "0 < timeout <= 60" in r.message
    assert planner_node.alive()


def test_deep_nesting_is_a_pddl_error(planner_node: Proc) -> None:
    import rospy
    from iropro_msgs.srv import Plan

    deep = "(not " * 5000 + "(p)" + ")" * 5000
    r = rospy.ServiceProxy("/planner/plan", Plan)(
        domain_pddl=f"(define (domain d) (:predicates (p)) (:action a :parameters () :precondition {deep} "
        ":effect (p)))",
        problem_pddl="(define (problem x) (:domain d) (:init) (:goal (p)))",
        planner="",
        timeout=5.0,
    )
    assert r.outcome == "pddl_error" and "nested more than 64 deep" in r.message
    assert planner_node.alive()


def test_eight_concurrent_clients_each_within_their_timeout(planner_node: Proc) -> None:
    """Issue 17: 8 clients with 3 s timeouts were answered after up to 15.6 s (one call at a time)."""
    import rospy
    from iropro_msgs.srv import Plan

    easy, hard = to_pddl(*paper_tasks()["tower4"][:2]), to_pddl(*towers(14))

    def call(i: int) -> tuple[str, int, str, float]:
        t = hard if i % 2 else easy
        t0 = time.monotonic()
        r = rospy.ServiceProxy("/planner/plan", Plan)(
            domain_pddl=t.domain_text, problem_pddl=t.problem_text, planner="optimal", timeout=3.0
        )
        return r.outcome, len(r.steps), r.message, time.monotonic() - t0

    with ThreadPoolExecutor(8) as ex:
        answers = list(ex.map(call, range(8)))
    for i, (outcome, steps, message, took) in enumerate(answers):
        assert took <= 3.0 + 1.5, (i, outcome, message, took)
        if i % 2:
            assert outcome == "timeout", message
        else:
            assert (outcome, steps) == ("plan", 6) or outcome == "timeout", message
    # how many of the easy ones are solved in 3 s depends on the load (bench_planner.py measures it)


def test_jsk_goal_with_a_huge_planning_time_is_aborted_by_name(planner_node: Proc) -> None:
    import actionlib
    import rospy
    from pddl_msgs.msg import PDDLAction, PDDLDomain, PDDLObject, PDDLPlannerAction, PDDLPlannerGoal, PDDLProblem

    client = actionlib.SimpleActionClient("/pddl_planner", PDDLPlannerAction)
    assert client.wait_for_server(rospy.Duration(20))
    dom = PDDLDomain(
        name="d",
        requirements=":strips",
        predicates=["(p)"],
        actions=[PDDLAction(name="a", parameters="()", precondition="(and)", effect="(p)")],
    )
    prob = PDDLProblem(name="x", domain="d", objects=[PDDLObject(name="o", type="")], initial=[], goal="(p)")
    client.send_goal(PDDLPlannerGoal(domain=dom, problem=prob, max_planning_time=rospy.Duration(1e9)))
    assert client.wait_for_result(rospy.Duration(20))
    assert client.get_state() == actionlib.GoalStatus.ABORTED
    data = client.get_result().data
    assert data[0] == "outcome: pddl_error" and "timeout: 1e+09 s is above the maximum of 60 s" in data[1]
    client.send_goal(PDDLPlannerGoal(domain=dom, problem=prob, max_planning_time=rospy.Duration(0)))  # default
    assert client.wait_for_result(rospy.Duration(20))
    assert client.get_state() == actionlib.GoalStatus.SUCCEEDED and client.get_result().data[0] == "outcome: plan"
