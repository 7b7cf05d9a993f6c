"""Entry points of the action server nodes (``scripts/*_action_server``), with upstream's options.

Each option can also be given as a private parameter (``_mode:=velocity``, or ``<param>`` in a
launch file); the command line wins. Bad values exit with a message naming the option.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, Callable, Optional

import rospy

from ..sim_lease import hold_sim_lease

SIDES_OF = {"both": ["right", "left"], "left": ["left"], "right": ["right"]}


def _option(cli: Optional[Any], name: str, default: Any, cast: Callable[[Any], Any]) -> Any:
    """The command-line value, else the private parameter ``~name``, else ``default``."""
    value = cli if cli is not None else rospy.get_param(f"~{name}", default)
    try:
        return cast(value)
    except (TypeError, ValueError):
        rospy.logfatal(f"{rospy.get_name()}: ~{name} / --{name} has a bad value {value!r}")
        sys.exit(2)


def _sides(value: str) -> list[str]:
    if value not in SIDES_OF:
        raise ValueError(value)
    return SIDES_OF[value]


#: s to wait for the robot's first /robot/state (a simulator launched together may still be loading)
ROBOT_WAIT = 60.0


def _start(what: str, make: Callable[[], Any]) -> None:
    from baxter_core_msgs.msg import AssemblyState

    try:
        rospy.wait_for_message("/robot/state", AssemblyState, timeout=ROBOT_WAIT)
    except rospy.ROSException:
        rospy.logfatal(f"{rospy.get_name()}: {what} not started: no /robot/state within {ROBOT_WAIT:.0f} s")
        sys.exit(2)
    hold_sim_lease()  # sim time: the simulator does not run ahead of this node (robot/sim_lease.py)
    try:
        make()
    except (ValueError, TimeoutError) as e:
        rospy.logfatal(f"{rospy.get_name()}: {what} not started: {e}")
        sys.exit(2)
    rospy.loginfo(f"{rospy.get_name()}: {what} running")
    rospy.spin()


def trajectory_main(argv: Optional[list[str]] = None) -> None:
    """``joint_trajectory_action_server [-l both|left|right] [-r HZ] [-m MODE] [-i INTERPOLATION]``."""
    from .interpolation import METHODS
    from .tolerances import MODES

    ap = argparse.ArgumentParser(description="Baxter joint trajectory action server (Python 3)")
    ap.add_argument("-l", "--limb", choices=list(SIDES_OF), help="arm(s) to serve (default both)")
    ap.add_argument("-r", "--rate", type=float, help="control rate in Hz (default 100)")
    ap.add_argument("-m", "--mode", choices=list(MODES), help="joint command mode (default position_w_id)")
    ap.add_argument("-i", "--interpolation", choices=list(METHODS), help="interpolation (default bezier)")
    args = ap.parse_args(rospy.myargv(argv if argv is not None else sys.argv)[1:])
    mode = args.mode or "position_w_id"
    rospy.init_node(
        f"rsdk_{mode}_joint_trajectory_action_server" + ("" if args.limb in (None, "both") else f"_{args.limb}")
    )
    from .trajectory_server import serve

    sides = _option(args.limb, "limb", "both", _sides)
    rate = _option(args.rate, "rate", 100.0, float)
    mode = _option(args.mode, "mode", "position_w_id", str)
    interpolation = _option(args.interpolation, "interpolation", "bezier", str)
    _start(
        f"joint trajectory action server ({mode}, {interpolation}, {rate:g} Hz) for {sides}",
        lambda: serve(sides, mode, rate, interpolation),
    )


def gripper_main(argv: Optional[list[str]] = None) -> None:
    """``gripper_action_server [-g both|left|right]``."""
    ap = argparse.ArgumentParser(description="Baxter gripper action server (Python 3)")
    ap.add_argument("-g", "--gripper", choices=list(SIDES_OF), help="gripper(s) to serve (default both)")
    args = ap.parse_args(rospy.myargv(argv if argv is not None else sys.argv)[1:])
    rospy.init_node("rsdk_gripper_action_server" + ("" if args.gripper in (None, "both") else f"_{args.gripper}"))
    from .gripper_server import serve

    sides = _option(args.gripper, "gripper", "both", _sides)

    def make() -> None:
        if not serve(sides):
            raise ValueError(f"no gripper of {sides} can serve gripper actions")

    _start(f"gripper action server for {sides}", make)


def head_main(argv: Optional[list[str]] = None) -> None:
    """``head_action_server``."""
    argparse.ArgumentParser(description="Baxter head action server (Python 3)").parse_args(
        rospy.myargv(argv if argv is not None else sys.argv)[1:]
    )
    rospy.init_node("rsdk_head_action_server")
    from .head_server import HeadActionServer

    _start("head action server", HeadActionServer)
