"""``make demo``: a private ROS master plus the simulated Baxter stack, until Ctrl-C.

Prints the master URI to use from another shell (``source env.sh; export ROS_MASTER_URI=...``).
Runs ``iropro.launch``: the simulator, perception, the planner and the web GUI, whose URL it
prints (viser moves to the next free port when 8080 is taken, so the URL is read from its log).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
from pathlib import Path

from iropro_testbed.rosproc import PrivateMaster, Proc, first_message, wait_until


def library_arg() -> str:
    """The GUI's library under the user's ROS_HOME when set, else ~/.ros (the private master
    gives the stack its own ROS_HOME for logs, so the launch file's default cannot see the user's)."""
    ros_home = Path(os.environ.get("ROS_HOME") or Path.home() / ".ros")
    return f"library:={ros_home / 'iropro' / 'library.db'}"


class _Stopped(Exception):
    """SIGTERM or SIGHUP (a supervisor, ``kill``, a closed terminal): stop like Ctrl-C."""


def _on_stop_signal(signum: int, _frame: object) -> None:
    raise _Stopped(signal.Signals(signum).name)


def _ignore_stop_signals() -> None:
    """While stopping, a repeated signal (a process-group SIGTERM reaches us and make; a second
    Ctrl-C) must not cut the cleanup short and leave roslaunch and its nodes running."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_IGN)


def main(argv: list[str] | None = None) -> int:
    # before anything starts: a stop signal at any moment (even while roscore starts) cleans up
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _on_stop_signal)
    try:
        return _run(argv)
    except (KeyboardInterrupt, _Stopped):
        return 0


def _run(argv: list[str] | None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=None, help="scene YAML (default: baxter_sim/scenes/default.yaml)")
    ap.add_argument("--port", type=int, default=0, help="ROS master port (default: a free one)")
    ap.add_argument("--seconds", type=float, default=0.0, help="stop after this long (0: until Ctrl-C)")
    ap.add_argument("--gui-port", type=int, default=8080, help="web GUI port (default 8080)")
    args = ap.parse_args(argv)
    home = Path(os.environ.get("ROS_HOME", Path.home() / ".ros")) / "iropro_demo"
    with PrivateMaster(home, args.port or None) as master:
        cmd = ["roslaunch", "iropro_baxter", "iropro.launch", f"port:={args.gui_port}", library_arg()] + (
            [f"scene:={args.scene}"] if args.scene else []
        )
        master.export()
        import rospy
        from baxter_core_msgs.msg import AssemblyState

        stack: Proc | None = None
        try:
            stack = Proc(cmd, master.env, home / "demo.log")
            rospy.init_node("iropro_demo", anonymous=True, disable_signals=True)
            print(f"demo: starting the simulated Baxter (log: {home / 'demo.log'}) ...", flush=True)
            wait_until(
                lambda: first_message("/robot/state", AssemblyState, 0.5) is not None or not stack.alive(),
                90.0,
                "the simulator",
            )
            if not stack.alive():
                print(stack.output()[-3000:], file=sys.stderr)
                return 1
            uri = master.env["ROS_MASTER_URI"]
            import re

            url: list[str] = []

            def gui_up() -> bool:
                m = re.search(r"GUI: (http://\S+)", stack.output())
                if m:
                    url.append(m.group(1))
                return bool(m) or not stack.alive()

            try:
                wait_until(gui_up, 90.0, "the web GUI")
                print(f"demo: open {url[0]} in a browser", flush=True)
            except TimeoutError:
                print(f"demo: the GUI did not report its URL; see {home / 'demo.log'}", file=sys.stderr)
            print(
                f"demo: running. In another shell:\n  source env.sh && export ROS_MASTER_URI={uri}\n"
                "  rostopic echo -n1 /robot/state\n(Ctrl-C to stop)",
                flush=True,
            )
            deadline = time.monotonic() + args.seconds if args.seconds > 0 else None
            while stack.alive() and (deadline is None or time.monotonic() < deadline):
                time.sleep(0.5)
        except (KeyboardInterrupt, _Stopped):
            pass
        finally:
            _ignore_stop_signals()  # the master's exit below is covered too
            if stack is not None:
                stack.stop()  # first: whatever rospy's shutdown does, the launch and its nodes go
            rospy.signal_shutdown("demo stopped")
    return 0


if __name__ == "__main__":
    sys.exit(main())
