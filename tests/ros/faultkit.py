"""Fault-injection driver for tests/ros/test_faults.py, run as its own process on a private master.

Why a separate process: a fault test starts, kills and restarts its own simulator, which must not
touch the session's shared simulator, and rospy binds one process to one master. The driver is
a plain wall-clock node (like a GUI on a robot); the product under test (baxter_sim in sim-time
mode, the executor node) runs as subprocesses. It prints one ``RESULT {json}`` line.

    python faultkit.py no_cloud            # perception with no camera: detect must time out
    python faultkit.py kill_sim WORKDIR    # kill -9 the simulator mid-execution, then restart it
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parent / "execution")]

from iropro_testbed.proctree import cmdline, descendants, kill_tree  # noqa: E402
from iropro_testbed.rosproc import Proc, wait_until  # noqa: E402


def move_action() -> Any:
    """The suction 'move' of tests/ros/test_plan_execution.py as a TaughtAction (``to``: a position)."""
    from exec_fakes import MOVE

    from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program, TaughtAction
    from iropro_baxter.core.actions.schema import Parameter
    from iropro_baxter.core.geometry import top_down

    q = top_down(0.0)
    program = Program(
        "right",
        (
            GripperStep(False),
            PoseKeyframe("obj", ((0.0, 0.0, 0.0), q)),
            GripperStep(True),
            PoseKeyframe("to", ((0.0, 0.0, 0.005), q)),
            GripperStep(False),
        ),
    )
    params = tuple(Parameter(p.name, "position") if p.name == "to" else p for p in MOVE.parameters)
    return TaughtAction(dataclasses.replace(MOVE, parameters=params), program)


def no_cloud() -> dict[str, Any]:
    """A perception node whose cloud topic nobody publishes: detect answers with a timeout error."""
    import os

    import rospy

    from iropro_baxter.robot.perception import PerceptionFailed, detect_world

    rospy.init_node("fault_driver", disable_signals=True)
    perc = Proc(
        [
            "roslaunch",
            "iropro_baxter",
            "perception.launch",
            "cloud_topic:=/no/camera/points",
            "trigger_service:=",
            "timeout:=1.0",
        ],
        dict(os.environ),
        Path(sys.argv[2]) / "perception.log",
    )
    try:
        wait_until(lambda: _has_service("/iropro/detect"), 60.0, "perception's /iropro/detect")
        t0 = time.monotonic()
        try:
            detect_world(timeout=1.0)
            return {"error": "", "ok": "detect succeeded without a camera"}
        except PerceptionFailed as e:
            return {"error": str(e), "seconds": time.monotonic() - t0}
    finally:
        perc.stop()


def _has_service(name: str) -> bool:
    import rosservice

    try:
        return name in rosservice.get_service_list()
    except Exception:
        return False


def kill_sim(work: Path) -> dict[str, Any]:
    """Execute a plan, SIGKILL the simulator while the arm moves, wait for the outcome, restart, execute again."""
    import os

    import actionlib
    import rospy
    from iropro_msgs.msg import ExecutePlanAction, ExecutePlanGoal
    from sensor_msgs.msg import JointState
    from simfixtures import GRASP_SCENE, launch_sim

    from iropro_baxter.core.library import Library

    rospy.init_node("fault_driver", disable_signals=True)  # wall clock: /use_sim_time is not set yet
    lib_path = work / "library.db"
    lib = Library(lib_path)
    lib.create_domain("house")
    lib.save_action("house", move_action())
    lib.close()
    sim_args = dict(scene=str(GRASP_SCENE), sim_time="true", rate_factor="4.0", kinect="false", tf="false")
    sim = launch_sim(dict(os.environ), work / "sim1.log", **sim_args)
    executor = Proc(
        ["roslaunch", "iropro_baxter", "executor.launch", f"library:={lib_path}", "world:=ground_truth"],
        dict(os.environ),
        work / "executor.log",
    )
    out: dict[str, Any] = {}
    try:
        client = actionlib.SimpleActionClient("/executor/execute_plan", ExecutePlanAction)
        if not client.wait_for_server(rospy.Duration(90.0)):
            return {"error": "executor did not start:\n" + executor.output()[-2000:]}
        moving: list[float] = []

        def on_joints(m: JointState) -> None:
            v = [abs(x) for n, x in zip(m.name, m.velocity) if n.startswith("right_")]
            if v and max(v) > 0.05:
                moving.append(time.monotonic())

        sub = rospy.Subscriber("/robot/joint_states", JointState, on_joints, queue_size=10)
        goal = ExecutePlanGoal(domain="house", goals=["(on cube1 posB)"], on_failure="retry")
        client.send_goal(goal)
        wait_until(lambda: len(moving) > 20 or client.get_state() > 1, 90.0, "the right arm to move")
        if client.get_state() > 1:  # ended before moving: say why
            r = client.get_result()
            return {"error": f"the first goal ended early ({client.get_state()}): {r.message if r else ''}"}
        sub.unregister()
        out["killed"] = [cmdline(p)[:80] for p in descendants(sim.p.pid)]
        kill_tree(sim.p.pid)  # the node itself: roslaunch starts it in its own session
        sim.kill9()
        t_kill = time.monotonic()
        finished = client.wait_for_result(rospy.Duration(60.0))
        out["lost_after_s"] = time.monotonic() - t_kill
        r = client.get_result()
        out["first"] = {
            "finished": finished,
            "state": client.get_state(),
            "message": r.message if r else "",
            "success": bool(r and r.success),
            "failures": list(r.failures) if r else [],
        }
        sim = launch_sim(dict(os.environ), work / "sim2.log", **sim_args)
        client.send_goal(goal)
        finished = client.wait_for_result(rospy.Duration(180.0))
        r = client.get_result()
        out["second"] = {
            "finished": finished,
            "state": client.get_state(),
            "message": r.message if r else "",
            "success": bool(r and r.success),
            "done": list(r.done) if r else [],
        }
        return out
    finally:
        out["executor_log"] = executor.output()[-3000:]
        executor.stop()
        sim.stop()


if __name__ == "__main__":
    cmd = sys.argv[1]
    res = no_cloud() if cmd == "no_cloud" else kill_sim(Path(sys.argv[2]))
    print("RESULT " + json.dumps(res), flush=True)
