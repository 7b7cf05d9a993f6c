"""``iropro run SCENARIO...``: every run on one ROS stack, reset for it, in a child process of its own.

The parent process starts a private master on a free port, ``sim.launch`` (sim-time mode unless
``--realtime``) and ``perception.launch`` once (:class:`~iropro_testbed.scenario.stack.RunStack`),
resets the simulator to each run's scene and perception to its config, then runs the scenario in
a *child* process (rospy can initialise one node per process, and sim time must be set before
it) with an empty library; the child prints its result as JSON. Results become a table; the
exit status is 0 iff every expectation of every run held.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml

from iropro_baxter.core.baxter import SIDES
from iropro_testbed.scenario.forkserver import FORKED, ForkServerDied, ForkServerError
from iropro_testbed.scenario.format import Scenario, load_scenario
from iropro_testbed.scenario.stack import SCENARIO_NODE, RunStack, perception_config

CHILD_TIMEOUT = 1800.0
_T_MAIN = time.monotonic()  # when this module was imported: a child's start-up ends here


def run_one(path: Path, seed: int, library_path: Path) -> dict[str, Any]:
    """The child: play the scenario on the running stack (ROS environment already set)."""
    t_setup = time.monotonic()
    import rospy

    from iropro_baxter import compose
    from iropro_baxter.robot import Robot
    from iropro_baxter.robot.perception import detect_world
    from iropro_baxter.robot.sim_lease import clock_held, hold_sim_lease
    from iropro_testbed.ground_truth_world import perceived_from_truth
    from iropro_testbed.sim_tools import ground_truth

    from .session import Session

    scenario = load_scenario(path)
    positions = scene_positions(scenario)
    truth_kw = {"positions": positions} if positions else {}
    t_node = time.monotonic()
    rospy.init_node(SCENARIO_NODE.lstrip("/"), disable_signals=True)
    hold_sim_lease()  # first: the simulator's clock stands until this process has its lease
    # The world moves only while this program waits for the robot or moves it, never while it
    # computes (set-up, inference, the test bed's own checks): robot/sim_lease.py Hold. In a
    # Table I task 1 run 5.4-6.9 s of its ~35 s of sim time went by while this process computed.
    with clock_held():
        Robot().enable(timeout=30.0)
        io = compose.ros_robot_io()
        t_stack = time.monotonic()

        log = open(library_path.parent / "detections.jsonl", "a")

        def detect_logged():  # type: ignore[no-untyped-def]
            p = detect_world(timeout=30.0)
            truth = ground_truth()
            log.write(
                json.dumps(
                    {
                        "t": rospy.get_time(),
                        "atoms": sorted(map(str, p.state.atoms)),
                        "landmarks": {
                            n: [l.type, [round(c, 3) for c in l.position]]
                            for n, l in p.landmarks.items()
                            if l.type != "position"
                        },
                        # the simulator's poses and what each gripper holds (a weld), logged for
                        # diagnosis only (never used): a CUBE that rose with an opened claw
                        "truth": {
                            n: [round(c, 3) for c in o["position"]] + [round(c, 3) for c in o["orientation"]]
                            for n, o in truth["objects"].items()
                        },
                        "grasped": truth.get("grasped", {}),
                        # and how far the claws are open and what touches the robot: a CUBE that
                        # rose with an opened claw was not welded (session 15)
                        "fingers": {n: round(v, 4) for n, v in (truth.get("joints") or {}).items() if "finger" in n},
                        "robot_contacts": [c for c in truth.get("contacts", []) if "robot" in c],
                        "robot_touches": truth.get("robot_touches", []),  # object, link, depth, force
                    }
                )
                + "\n"
            )
            log.flush()
            return p

        if os.environ.get(
            "IROPRO_TRACE"
        ):  # diagnosis: object poses and endpoints at ~10 Hz (sim time), every motion plan
            _start_trace(library_path.parent / "trace.jsonl", io)
            os.environ.setdefault("IROPRO_MOTION_LOG", str(library_path.parent / "motions.jsonl"))
        # the product as the GUI builds it: perception (logged) behind a clear-view move, one planner
        stack = _instrumented(compose.ros_stack(library_path, io=io, detect=detect_logged), library_path.parent)
        setup = [
            ["child: ROS and product imports", t_node - t_setup],
            ["child: ROS node, robot enabled", t_stack - t_node],
            ["child: the product's stack (planner, motion, perception client)", time.monotonic() - t_stack],
        ]
        try:
            session = Session(
                scenario,
                stack=stack,
                truth=lambda: perceived_from_truth(ground_truth(), **truth_kw),
                truth_raw=ground_truth,
                now=rospy.get_time,
                seed=seed,
                log=rospy.loginfo,
            )
            res = session.run().to_dict()
        finally:
            t_close = time.monotonic()
            stack.close()
            library = getattr(stack, "library", None)
            if library is not None:  # opened by ros_stack from the path: closed here, so SQLite ends
                library.close()  # its WAL cleanly (the process ends without interpreter clean-up)
        res["phases_s"] = [[k, round(v, 3)] for k, v in setup] + res["phases_s"]
        res["phases_s"].append(["child: close", round(time.monotonic() - t_close, 3)])
        return res


#: Environment variable ``FILE.py:FUNC`` (benchmarks only): FUNC(stack, run_dir) returns the
#: stack with its parts wrapped in timing proxies (benchmarks/bench_robot_time.py sets it).
INSTRUMENT = "IROPRO_RUN_INSTRUMENT"


def _instrumented(stack: Any, run_dir: Path) -> Any:
    """The stack, or when :data:`INSTRUMENT` is set what its FUNC makes of it (nothing else changes)."""
    spec = os.environ.get(INSTRUMENT)
    if not spec:
        return stack
    import importlib.util

    file, _, func = spec.rpartition(":")
    loader = importlib.util.spec_from_file_location("iropro_run_instrument", file)
    if loader is None or loader.loader is None:
        raise RuntimeError(f"{INSTRUMENT}={spec!r}: no Python file {file!r}; give FILE.py:FUNC")
    module = importlib.util.module_from_spec(loader)
    loader.loader.exec_module(module)
    return getattr(module, func)(stack, run_dir)


def _start_trace(out: Path, io: Any) -> None:
    """Log ground truth and both endpoints every 0.1 s of sim time to ``out`` (IROPRO_TRACE=1)."""
    import threading

    import rospy

    from iropro_testbed.sim_tools import ground_truth

    def loop() -> None:
        with open(out, "a") as f:
            while not rospy.is_shutdown():
                try:
                    objs = {n: [round(c, 4) for c in o["position"]] for n, o in ground_truth()["objects"].items()}
                    ends = {a: [round(c, 4) for c in io.endpoint_pose(a)[0]] for a in SIDES}
                    f.write(json.dumps({"t": round(rospy.get_time(), 2), "objects": objs, "endpoints": ends}) + "\n")
                    f.flush()
                    rospy.sleep(0.1)
                except Exception:  # the stack is going down
                    return

    threading.Thread(target=loop, daemon=True, name="trace").start()


#: m: default seeded xy jitter of the objects' start positions, so that each seed is a different
#: world (a person setting out the objects by hand is off by a few mm); a scene's `jitter` wins.
SCENARIO_JITTER = 0.004


def _scene_file(scenario: Scenario, seed: int, out: Path) -> Path:
    scene = dict(scenario.scene)
    scene["seed"] = seed
    scene.setdefault("jitter", SCENARIO_JITTER)
    out.write_text(yaml.safe_dump(scene))
    return out


def scene_positions(scenario: Scenario) -> dict[str, tuple[float, float]] | None:
    positions = scenario.scene.get("positions")
    return {p["name"]: (float(p["x"]), float(p["y"])) for p in positions} if positions else None


def run_scenario(
    path: Path,
    seed: int | None = None,
    realtime: bool = False,
    keep: bool = False,
    log: Any = None,
    stack: RunStack | None = None,
) -> dict[str, Any]:
    """One run on ``stack`` (reset for it), or on a stack of its own when None; returns the
    child's result (or an error result)."""
    scenario = load_scenario(path)
    seed = scenario.seed if seed is None else seed
    work = Path(tempfile.mkdtemp(prefix=f"iropro_{scenario.name}_"))
    t0 = time.monotonic()
    own = stack is None
    if stack is None:
        stack = RunStack(work, realtime, machine_env)
    try:
        scene = _scene_file(scenario, seed, work / "scene.yaml")
        env = stack.prepare(scene, perception_config(scenario, work / "perception.yaml"), scenario, seed)
        stack.link_logs(work)
        t_child = time.monotonic()
        prepare_s = t_child - t0
        argv = [str(path), str(seed), str(work / "library.db")]
        stdout, stderr = _run_child(stack, argv, env, work, forked=not own)
        (work / "child.log").write_text(stderr)  # the scenario process's own log, for diagnosis
        lines = [l for l in stdout.splitlines() if l.startswith("{")]
        if lines:
            result = json.loads(lines[-1])
            t_main, t_out = result.pop("monotonic", (t_child, t_child))  # CLOCK_MONOTONIC: one clock per machine
            result["phases_s"] = [
                ["stack: start or reset", round(prepare_s, 3)],
                ["child: Python start-up and imports", round(t_main - t_child, 3)],
                *result.get("phases_s", []),
                ["child: exit", round(time.monotonic() - t_out, 3)],
            ]
        else:
            result = {
                "scenario": scenario.name,
                "seed": seed,
                "ok": False,
                "checks": [],
                "error": f"the run crashed: {(stderr or stdout)[-1500:]}",
            }
    except subprocess.TimeoutExpired:
        result = {
            "scenario": scenario.name,
            "seed": seed,
            "ok": False,
            "checks": [],
            "error": f"timed out after {CHILD_TIMEOUT:.0f} s",
        }
        stack.close()  # a child that hung may have left the stack in any state: the next run starts afresh
    except (RuntimeError, TimeoutError) as e:  # the stack did not start, or the child was lost: a failed run
        result = {"scenario": scenario.name, "seed": seed, "ok": False, "checks": [], "error": str(e)[-1500:]}
    finally:
        t_end = time.monotonic()
        dead = stack.dead_parts()
        if own:
            stack.close()
    if "phases_s" in result:  # what is left: the health check, and stopping a stack of its own
        result["phases_s"].append(["stack: check" + (" and stop" if own else ""), round(time.monotonic() - t_end, 3)])
    if dead and not result.get("ok"):  # the likely cause, not its symptom ("timed out waiting for /robot/state")
        result["error"] = f"{' and '.join(dead)} died during the run; " + str(result.get("error") or "")
    result["wall_s"] = time.monotonic() - t0
    result["workdir"] = str(work)
    return result


def _run_child(stack: RunStack, argv: list[str], env: dict[str, str], work: Path, forked: bool) -> tuple[str, str]:
    """The scenario's process, its stdout and stderr: forked from the stack's fork server on a
    stack reused across runs (:mod:`.forkserver`: the imports are paid once per stack), else
    (a stack of its own, or a fork server that failed) started afresh as before. Raises
    ``subprocess.TimeoutExpired`` after :data:`CHILD_TIMEOUT` s (the child killed)."""
    if forked:
        server = stack.fork_server(env)
        if server is not None:
            out, err = work / "child.out", work / "child.err"
            try:
                server.run(argv, out, err, CHILD_TIMEOUT)
                text = out.read_text(errors="replace"), err.read_text(errors="replace")
                out.unlink(missing_ok=True)
                err.unlink(missing_ok=True)
                return text
            except ForkServerDied as e:  # lost mid-run: a failed run (never run twice on one reset)
                stack.drop_fork_server(str(e))
                raise RuntimeError(str(e)) from None
            except ForkServerError as e:  # before the child started: start it the old way
                stack.drop_fork_server(str(e))
    cmd = [sys.executable, "-m", "iropro_testbed.scenario.runner", "--child", *argv]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=CHILD_TIMEOUT)
    return done.stdout, done.stderr


#: Two-address mode, as on two machines (README "A real Baxter, or the simulator on another
#: machine"): ROS_IP of the simulator's processes, and of perception and the scenario process.
SIM_IP, STACK_IP = "IROPRO_RUN_SIM_IP", "IROPRO_RUN_STACK_IP"


def machine_env(env: dict[str, str], role: str) -> dict[str, str]:
    """``env`` for the processes of ``role`` ('sim' or 'stack'): with the address of
    :data:`SIM_IP` / :data:`STACK_IP` as ROS_IP (ROS_HOSTNAME, which would win, removed) when
    that variable is set; unchanged otherwise (everything on the master's 127.0.0.1)."""
    ip = os.environ.get(SIM_IP if role == "sim" else STACK_IP, "").strip()
    if not ip:
        return dict(env)
    out = {k: v for k, v in env.items() if k != "ROS_HOSTNAME"}
    out["ROS_IP"] = ip
    return out


def _name_of(path: Path) -> str:
    """The scenario's ``name:`` (what its passing runs' rows show), else the file's stem."""
    try:
        return str(load_scenario(path).name)
    except Exception:  # noqa: BLE001 - the file itself is what failed
        return path.stem


def _child_main(argv: list[str], t_main: float) -> int:
    path, seed, lib = Path(argv[0]), int(argv[1]), Path(argv[2])
    try:
        res = run_one(path, seed, lib)
    except Exception as e:  # reported as a failed run with the reason
        res = {"scenario": _name_of(path), "seed": seed, "ok": False, "checks": [], "error": f"{type(e).__name__}: {e}"}
    res["child_start"] = "forked" if os.environ.get(FORKED) == "1" else "started"
    res["monotonic"] = [t_main, time.monotonic()]  # the parent times start-up and exit from these
    print(json.dumps(res), flush=True)
    return 0


def _exit_now(code: int) -> None:
    """End the scenario process without rospy's shutdown, once its result is printed.

    Why: rospy's shutdown unregisters every topic and service from the master one XML-RPC call
    at a time, joins its threads and sleeps 0.1 s: 0.6-1.0 s of every run (issue 18). Nothing
    needs it here: the next run's process registers under the same node name, and the master
    then drops all of this one's registrations at once. What must happen does: the simulator
    clock lease is released (else the simulator would wait its grace period for this process),
    and the logs are flushed."""
    import logging

    lease_mod = sys.modules.get("iropro_baxter.robot.sim_lease")
    lease = lease_mod.current_lease() if lease_mod is not None else None
    if lease is not None:
        lease.release()
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--child"]:
        _exit_now(_child_main(sys.argv[2:], _T_MAIN))
    raise SystemExit("use `iropro run SCENARIO...`")
