"""A private ROS master and nodes as subprocesses, for tests, benchmarks and the CLI.

Why a private master: another roscore may already own 11311 on a shared host, and tests must
not see each other's topics. Each pytest session gets ``roscore -p <free port>`` with ROS_HOME
and logs in a temporary folder; nodes under test run as subprocesses (rospy can only
``init_node`` once per process, so the test process is a single probe node).
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
from contextlib import closing
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parent.parent  # the checkout (build/ros_py, msgs/, launch/)


def free_port() -> int:
    """A TCP port that was free a moment ago on 127.0.0.1."""
    with closing(socket.socket(socket.AF_INET, socket.SOCK_STREAM)) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def wait_until(pred: Callable[[], bool], timeout: float, what: str, period: float = 0.02) -> None:
    """Poll ``pred`` until it holds; raise TimeoutError naming ``what`` otherwise."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if pred():
            return
        time.sleep(period)
    raise TimeoutError(f"timed out after {timeout:.1f} s waiting for {what}")


def ros_env(port: int, home: Path) -> dict[str, str]:
    """Environment for a private master on ``port`` (loopback only)."""
    env = dict(os.environ)
    env.update(
        ROS_MASTER_URI=f"http://127.0.0.1:{port}",
        ROS_HOSTNAME="127.0.0.1",
        ROS_HOME=str(home),
        ROS_LOG_DIR=str(home / "log"),
        ROS_PACKAGE_PATH=f"{ROOT}:{ROOT / 'msgs'}"
        + (":" + env["ROS_PACKAGE_PATH"] if env.get("ROS_PACKAGE_PATH") else ""),
        PYTHONPATH=f"{ROOT / 'build' / 'ros_py'}:{ROOT}:{ROOT / 'gui'}"
        + (":" + env["PYTHONPATH"] if env.get("PYTHONPATH") else ""),
        PATH=f"{ROOT / '.venv' / 'bin'}:{env.get('PATH', '')}",
        PYTHONUNBUFFERED="1",
        # the product's numpy work is small matrices: one BLAS thread (launch/perception.launch)
        OPENBLAS_NUM_THREADS=env.get("OPENBLAS_NUM_THREADS", "1"),
    )
    env.pop("ROS_IP", None)
    return env


class Proc:
    """A subprocess in its own process group, stopped (SIGINT, then SIGKILL) as a group."""

    def __init__(self, args: list[str], env: dict[str, str], log: Path) -> None:
        self.log_path = log
        # appended, not overwritten: a process started again in the same folder (a scenario
        # stack replacing a dead simulator) must not erase the traceback of the one that died
        self._log = open(log, "ab")
        self._log.write(f"=== {time.strftime('%H:%M:%S')} {' '.join(args)}\n".encode())
        self._log.flush()
        self.p = subprocess.Popen(args, env=env, stdout=self._log, stderr=subprocess.STDOUT, start_new_session=True)

    def alive(self) -> bool:
        return self.p.poll() is None

    def stop(self, timeout: float = 10.0) -> None:
        if self.alive():
            try:
                os.killpg(self.p.pid, signal.SIGINT)
                self.p.wait(timeout)
            except (subprocess.TimeoutExpired, ProcessLookupError):
                pass
        if self.alive():
            self._kill_all()
            self.p.wait(5)
        self._log.close()

    def kill9(self) -> None:
        """Crash the process and everything it started at once (fault-injection tests)."""
        self._kill_all()
        self.p.wait(5)

    def _kill_all(self) -> None:
        """SIGKILL the whole tree: roslaunch starts every node in a session of its own, so killing
        its process group alone would leave the nodes running as orphans."""
        from iropro_testbed.proctree import kill_tree

        kill_tree(self.p.pid)
        try:
            os.killpg(self.p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass

    def output(self) -> str:
        self._log.flush()
        return self.log_path.read_text(errors="replace")


class PrivateMaster:
    """``roscore -p <free port>`` with its own ROS_HOME; a context manager.

    Use :attr:`env` for subprocesses; :meth:`export` puts it into ``os.environ`` so that this
    process's rospy talks to the same master.
    """

    def __init__(self, home: Path, port: int | None = None) -> None:
        self.port = port or free_port()
        self.home = home
        home.mkdir(parents=True, exist_ok=True)
        self.env = ros_env(self.port, home)
        self.proc: Proc | None = None

    def __enter__(self) -> PrivateMaster:
        import rosgraph

        self.proc = Proc(["roscore", "-p", str(self.port)], self.env, self.home / "roscore.log")
        try:
            master = rosgraph.Master("/probe", master_uri=self.env["ROS_MASTER_URI"])
            wait_until(master.is_online, 20.0, f"roscore on port {self.port}")
            # roscore sets /run_id just after the master is up; a roslaunch started in between sets
            # its own and then dies with "run_id on parameter server does not match declared run_id".
            wait_until(lambda: _has_param(master, "/run_id"), 20.0, f"roscore on port {self.port} to set /run_id")
        except BaseException:  # a timeout, Ctrl-C or a stop signal while starting: no roscore left behind
            self.proc.stop()
            raise
        return self

    def wait_for_rosout(self, timeout: float = 10.0) -> bool:
        """Wait until roscore's ``/rosout`` node has registered (True), or ``timeout`` passed.

        Why: rosout reads ``/use_sim_time`` when it starts and then takes every ``/clock``
        message (100 a second of sim time) for nothing: it republishes each log with the stamp its
        node gave it. Setting ``/use_sim_time`` only after it started keeps it on the wall clock."""
        import rosgraph

        master = rosgraph.Master("/probe", master_uri=self.env["ROS_MASTER_URI"])

        def up() -> bool:
            try:
                return any(topic == "/rosout_agg" for topic, _nodes in master.getSystemState()[0])
            except Exception:  # the master is still starting
                return False

        try:
            wait_until(up, timeout, "rosout to start", period=0.05)
        except TimeoutError:
            return False
        return True

    def export(self) -> None:
        os.environ.update(self.env)

    def __exit__(self, *exc: object) -> None:
        if self.proc:
            self.proc.stop()


def _has_param(master: object, name: str) -> bool:
    try:
        return bool(master.hasParam(name))  # type: ignore[attr-defined]
    except Exception:  # the master is still starting
        return False


def first_message(topic: str, typ: type, timeout: float) -> object | None:
    """The next message on ``topic`` within ``timeout`` s, or None (needs an initialised node)."""
    import rospy

    try:
        return rospy.wait_for_message(topic, typ, timeout=timeout)
    except rospy.ROSException:
        return None
