"""A process that has imported the scenario child's code and forks one fresh child per run.

Why: every run of ``iropro run`` plays its scenario in a process of its own (a fresh library,
fresh ROS node, nothing left from the run before). Starting that process cost 0.6-0.7 s on a
quiet machine and 3-3.5 s at load 8 (the interpreter, then rospy, numpy and the product
imported again for every run; issue 18). The fork server imports all of it once per stack and
then forks: each child starts from the same just-imported state, so runs stay independent.
The child never shares a ROS node with anything: ``rospy.init_node`` runs in the child only
(the server itself never touches ROS), and it ends with the runner's ``_exit_now``.

Protocol (one JSON object per line): the runner writes ``{"argv": [...], "stdout": path,
"stderr": path}``; the server forks, answers ``{"pid": n}``, waits for the child and answers
``{"exit": code}`` (a negative code: killed by that signal). One run at a time. A server that
did not start, or died before the child started, makes :class:`ForkServer` raise
:class:`ForkServerError` and the runner starts the child the old way; one that dies while its
child runs raises :class:`ForkServerDied` (the child killed, the run reported as failed).
"""

from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import IO, Any, Optional

from iropro_baxter.core.errors import IroproError

#: What the child imports (``runner.run_one``'s imports and what they pull in), loaded once here.
PRELOAD = (
    "numpy",
    "rospy",
    "iropro_baxter.compose",
    "iropro_baxter.robot",
    "iropro_baxter.robot.perception",
    "iropro_baxter.motion.service",
    "iropro_testbed.ground_truth_world",
    "iropro_testbed.sim_tools",
    "iropro_testbed.scenario.session",
    "iropro_testbed.scenario.runner",
)


#: Set in a forked child's environment (the run's ``child_start`` says "forked").
FORKED = "IROPRO_RUN_FORKED"


class ForkServerError(IroproError, RuntimeError):
    """The fork server is not usable (start-up failed, or it died before the child started):
    run the child the old way."""


class ForkServerDied(ForkServerError):
    """The fork server died while its child ran: the child was killed, the run is lost (it
    must not be run again on a world the lost child may have changed)."""


def _serve(inp: IO[str], out: IO[str]) -> None:
    import importlib

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a Ctrl-C is the runner's to handle: it stops us
    for name in PRELOAD:
        importlib.import_module(name)
    out.write(json.dumps({"ready": True}) + "\n")
    out.flush()
    for line in inp:
        req = json.loads(line)
        pid = os.fork()
        if pid == 0:  # the child: the run's own process from here on
            _child(req)
        out.write(json.dumps({"pid": pid}) + "\n")
        out.flush()
        _, status = os.waitpid(pid, 0)
        code = os.waitstatus_to_exitcode(status)
        out.write(json.dumps({"exit": code}) + "\n")
        out.flush()


def _child(req: dict[str, Any]) -> None:
    """Become the run's process: own session (the runner kills it alone), stdin closed, stdout
    and stderr to the run's files, then the runner's child main; never returns."""
    code = 1
    try:
        os.setsid()
        signal.signal(signal.SIGINT, signal.default_int_handler)
        devnull = os.open(os.devnull, os.O_RDONLY)
        os.dup2(devnull, 0)
        for fd, path in ((1, req["stdout"]), (2, req["stderr"])):
            f = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            os.dup2(f, fd)
            os.close(f)
        from iropro_testbed.scenario import runner

        sys.argv = [runner.__file__, "--child", *req["argv"]]
        os.environ[FORKED] = "1"
        code = runner._child_main(list(req["argv"]), time.monotonic())
        runner._exit_now(code)
    except BaseException as e:  # noqa: BLE001 - a child must never return into the server's loop
        try:
            sys.stderr.write(f"fork server child: {type(e).__name__}: {e}\n")
            sys.stderr.flush()
        finally:
            os._exit(code or 1)
    os._exit(code)


class ForkServer:
    """The runner's side: start the server with ``env`` (the stack's ROS environment), then
    :meth:`run` one child at a time. ``close`` stops it (idempotent)."""

    def __init__(self, env: dict[str, str], start_timeout: float = 120.0) -> None:
        self.env = dict(env)
        self._child: Optional[int] = None  # the child running now (its pid = its process group)
        self.proc: Optional[subprocess.Popen[str]] = subprocess.Popen(
            [sys.executable, "-m", "iropro_testbed.scenario.forkserver"],
            env=self.env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        self._read(start_timeout, "ready")

    def _read(self, timeout: float, key: str, on_timeout: str = "fail") -> Any:
        """The value of ``key`` in the server's next line; on timeout None when ``on_timeout`` is
        "none", else the server is stopped and :class:`ForkServerError` raised."""
        assert self.proc is not None and self.proc.stdout is not None
        ready, _, _ = select.select([self.proc.stdout], [], [], timeout)
        if not ready and on_timeout == "none":
            return None
        line = self.proc.stdout.readline() if ready else ""
        msg = json.loads(line) if line.strip() else {}
        if key not in msg:
            self.close()
            raise ForkServerError(f"the fork server gave no '{key}' within {timeout:.0f} s (got {line.strip()!r})")
        return msg[key]

    def run(self, argv: list[str], stdout: Path, stderr: Path, timeout: float) -> int:
        """One child with ``argv`` (the runner's ``--child`` arguments); its output goes to the
        two files. Returns its exit code; after ``timeout`` s kills it and raises
        ``subprocess.TimeoutExpired``; raises :class:`ForkServerError` when the server failed."""
        if self.proc is None or self.proc.poll() is not None or self.proc.stdin is None:
            raise ForkServerError("the fork server is not running")
        try:
            self.proc.stdin.write(json.dumps({"argv": argv, "stdout": str(stdout), "stderr": str(stderr)}) + "\n")
            self.proc.stdin.flush()
        except OSError as e:
            self.close()
            raise ForkServerError(f"the fork server is gone ({e})") from None
        pid = self._child = int(self._read(30.0, "pid"))
        try:
            code = self._read(timeout, "exit", on_timeout="none")
            if code is None:
                _kill(pid)
                self._read(30.0, "exit")  # the server reaps it
                raise subprocess.TimeoutExpired(argv, timeout)
        except ForkServerError as e:
            _kill(pid)
            raise ForkServerDied(f"the fork server died during the run ({e}); its process was killed") from None
        except BaseException:  # a timeout, Ctrl-C or SIGTERM of the runner: the child goes too
            _kill(pid)
            raise
        finally:
            self._child = None
        return int(code)

    def close(self) -> None:
        """Stop the server (and a child still running: it has its own session)."""
        if self._child is not None:
            _kill(self._child)
            self._child = None
        proc, self.proc = self.proc, None
        if proc is None:
            return
        try:
            if proc.stdin is not None:
                proc.stdin.close()
            proc.wait(timeout=5.0)
        except (OSError, subprocess.TimeoutExpired):
            proc.kill()
            proc.wait()


def _kill(pid: int) -> None:
    """SIGKILL the child's process group (it and what it started), and the child itself (it may
    not have called ``setsid`` yet)."""
    for kill in (os.killpg, os.kill):
        try:
            kill(pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass


if __name__ == "__main__":
    _serve(sys.stdin, sys.stdout)
