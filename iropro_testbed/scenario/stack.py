"""One ROS stack (master, simulator, perception) for a sequence of ``iropro run`` runs.

Why: starting a private roscore, the simulator and the perception node and stopping them again
cost ~20 s per run (issue 18 item 3: "a repeated run still costs ~13 s"), more than most runs'
execution. A :class:`RunStack` starts them once, the two launches side by side, and gets them
ready for each run instead:

* the simulator resets to the run's scene (``/baxter_sim/reset`` after setting ``~scene``,
  ``~kinect_noise`` and ``~kinect_seed``: objects, arms, grippers and the depth noise's random
  stream start afresh; its clock goes on, it never goes back);
* perception reloads its config (``/iropro/perception/reload``: the run's marked positions, no
  object names or clouds remembered);
* the scenario itself runs in a new child process with a new, empty library, as before; the
  child is forked from the stack's fork server (``forkserver.py``: the child's imports are paid
  once per stack, not per run);
* in sim time the simulator's clock stands while no scenario process holds a lease
  (``lease_await:=`` :data:`SCENARIO_NODE`): from the start until the first run's process takes
  its lease and between two runs, where it had run on for 7-19 s of sim time each time.

So every run starts from a fresh world and an empty library, whatever ran before
(``tests/ros/test_stack_reuse.py`` runs a scenario after a failing one and alone and compares).
A stack that died (a crashed simulator) or whose reset failed is replaced by a new one. Each
run's folder links the stack's logs (``sim.log``, ``perception.log``, ``ros/``).
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import yaml

from iropro_testbed.rosproc import PrivateMaster, Proc, wait_until
from iropro_testbed.scenario.forkserver import ForkServer, ForkServerError
from iropro_testbed.scenario.format import Scenario

IK_SERVICE = "/ExternalTools/left/PositionKinematicsNode/IKService"
DETECT_SERVICE = "/iropro/detect"
RESET_SERVICE = "/baxter_sim/reset"
RELOAD_SERVICE = "/iropro/perception/reload"
#: The scenario process's node name: in sim time the simulator's clock stands while it has no
#: lease (``~lease_await``): at the start and between runs nothing runs on unwatched.
SCENARIO_NODE = "/iropro_scenario"
#: s a launch may take to offer its service (a loaded 2-core machine takes ~30 s).
START_TIMEOUT = 120.0


class RunStack:
    """Master + ``sim.launch`` + ``perception.launch``, started on first use and reused.

    ``machine_env(env, role)`` gives each role's environment (two-address mode, runner.py).
    """

    def __init__(self, root: Path, realtime: bool, machine_env: Any) -> None:
        self.root, self.realtime, self._machine_env = root, realtime, machine_env
        self.master: PrivateMaster | None = None
        self.sim: Proc | None = None
        self.perception: Proc | None = None
        self.starts = 0  # how many times the stack was (re)started: 1 for a healthy sequence
        self._forks: ForkServer | None = None
        self._no_forks = os.environ.get("IROPRO_RUN_FORK", "1") == "0"  # 0: start every child afresh

    def fork_server(self, env: dict[str, str]) -> ForkServer | None:
        """The fork server for children with ``env`` (started on first use, again when the
        stack's environment changed: a new master); None when it cannot start or is turned off
        (``IROPRO_RUN_FORK=0``): the runner then starts each child afresh."""
        if self._no_forks:
            return None
        if self._forks is not None and self._forks.env != env:
            self._stop_forks()
        if self._forks is None:
            try:
                self._forks = ForkServer(env)
            except (ForkServerError, OSError) as e:
                self.drop_fork_server(f"it did not start: {e}")
                return None
        return self._forks

    def drop_fork_server(self, why: str) -> None:
        """Stop using the fork server (said in ``stack.log``); children start afresh from now on."""
        self._note(f"fork server: {why}; starting each run's process afresh")
        self._stop_forks()
        self._no_forks = True

    def _stop_forks(self) -> None:
        forks, self._forks = self._forks, None
        if forks is not None:
            forks.close()

    # ------------------------------------------------------------------ per run
    def prepare(self, scene: Path, perception_config: str, scenario: Scenario, seed: int) -> dict[str, str]:
        """Get the stack ready for one run; returns the environment of the run's child process.

        Raises RuntimeError/TimeoutError when the stack cannot be started (the run fails with it)."""
        if self.alive():
            try:
                self._reset(scene, perception_config, scenario, seed)
                return self._machine_env(self.master_env, "stack")
            except (RuntimeError, TimeoutError, OSError) as e:  # a broken stack: start a new one
                self._note(f"reset failed ({e}); starting a new stack")
        elif dead := self.dead_parts():  # the run before left a dead part: say so where the next reader looks
            self._note(f"{' and '.join(dead)} had died; starting a new stack (its log keeps the old output)")
        self.close()
        self._start(scene, perception_config, scenario, seed)
        return self._machine_env(self.master_env, "stack")

    def link_logs(self, work: Path) -> None:
        """Symlinks in a run's folder to the stack's shared logs (diagnosis reads them there)."""
        if self.master is None:
            return
        for name, target in (
            ("sim.log", self.root / "sim.log"),
            ("perception.log", self.root / "perception.log"),
            ("ros", self.master.home),
        ):
            link = work / name
            if not link.exists() and target.exists():
                link.symlink_to(target)

    # ------------------------------------------------------------------ lifecycle
    @property
    def master_env(self) -> dict[str, str]:
        assert self.master is not None
        return self.master.env

    def alive(self) -> bool:
        return all(p is not None and p.alive() for p in (self.sim, self.perception)) and self.master is not None

    def dead_parts(self) -> list[str]:
        """The parts started that are no longer running, with their log, in words ("the simulator (sim.log)")."""
        parts = (("the simulator", self.sim), ("perception", self.perception))
        return [f"{what} ({p.log_path.name})" for what, p in parts if p is not None and not p.alive()]

    def close(self) -> None:
        """Stop the fork server, perception, the simulator and the master (idempotent)."""
        self._stop_forks()
        for proc in (self.perception, self.sim):
            if proc is not None:
                proc.stop()
        self.perception = self.sim = None
        if self.master is not None:
            self.master.__exit__(None, None, None)
            self.master = None

    def __enter__(self) -> RunStack:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _start(self, scene: Path, perception_config: str, scenario: Scenario, seed: int) -> None:
        self.starts += 1
        self.root.mkdir(parents=True, exist_ok=True)
        self.master = PrivateMaster(self.root / "ros")
        self.master.__enter__()
        import rosgraph

        if not self.realtime:
            self.master.wait_for_rosout()  # rosout on the wall clock: no /clock for it (rosproc)
        # set before either launch: both read it when their nodes start, in either order
        rosgraph.Master("/iropro_run", master_uri=self.master_env["ROS_MASTER_URI"]).setParam(
            "/use_sim_time", not self.realtime
        )
        self.sim = Proc(
            [
                "roslaunch",
                "iropro_baxter",
                "sim.launch",
                f"scene:={scene}",
                f"sim_time:={str(not self.realtime).lower()}",
                f"lease_await:={'' if self.realtime else SCENARIO_NODE}",
                "tf:=false",
                "kinect_rate:=0",
                f"kinect_noise:={str(scenario.noise).lower()}",
                f"kinect_seed:={seed}",
            ],
            self._machine_env(self.master_env, "sim"),
            self.root / "sim.log",
        )
        self.perception = Proc(
            ["roslaunch", "iropro_baxter", "perception.launch", f"config:={perception_config}"],
            self._machine_env(self.master_env, "stack"),
            self.root / "perception.log",
        )
        self._wait_for(self.sim, IK_SERVICE, "the simulator")
        self._wait_for(self.perception, DETECT_SERVICE, "perception")

    def _reset(self, scene: Path, perception_config: str, scenario: Scenario, seed: int) -> None:
        import rosgraph

        master = rosgraph.Master("/iropro_run", master_uri=self.master_env["ROS_MASTER_URI"])
        master.setParam("/baxter_sim/scene", str(scene))
        master.setParam("/baxter_sim/kinect_noise", bool(scenario.noise))
        master.setParam("/baxter_sim/kinect_seed", int(seed))
        master.setParam("/perception/config", perception_config)
        self._trigger(RESET_SERVICE)
        self._trigger(RELOAD_SERVICE)
        self._note(f"reused for {scenario.name} seed {seed}")

    def _trigger(self, service: str) -> None:
        """Call a std_srvs/Trigger service of the stack; RuntimeError with its message if it refuses."""
        import rospy
        from std_srvs.srv import Trigger

        os.environ.update(self.master_env)
        rospy.wait_for_service(service, timeout=30.0)
        resp = rospy.ServiceProxy(service, Trigger)()
        if not resp.success:
            raise RuntimeError(f"{service}: {resp.message}")

    def _wait_for(self, proc: Proc, service: str, what: str) -> None:
        import rosgraph
        import rosservice

        os.environ.update(self.master_env)

        def up() -> bool:
            if not proc.alive():
                raise RuntimeError(f"{what} exited:\n{proc.output()[-2000:]}")
            try:
                return service in rosservice.get_service_list()
            except (rosservice.ROSServiceIOException, rosgraph.masterapi.Error):
                return False

        wait_until(up, START_TIMEOUT, f"{what} to start ({service})", period=0.2)

    def _note(self, text: str) -> None:
        with open(self.root / "stack.log", "a") as f:
            f.write(f"{time.strftime('%H:%M:%S')} {text}\n")


def perception_config(scenario: Scenario, out: Path) -> str:
    """The scene's marked positions, given to perception as a user would configure them
    ('' = perception's defaults)."""
    positions = scenario.scene.get("positions")
    if not positions:
        return ""
    out.write_text(yaml.safe_dump({"positions": [{"name": p["name"], "x": p["x"], "y": p["y"]} for p in positions]}))
    return str(out)
