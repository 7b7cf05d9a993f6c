"""The GUI's robot port, connected when the robot is there: the GUI starts without a robot.

Why: ``gui.launch`` started before the simulator or the robot (or with the robot switched off)
used to build the robot adapter at once, wait 2 s for ``/robot/state`` and exit with a
``RobotTimeout`` traceback (issue 17 item 8). The GUI is useful without a robot (users, actions,
problems, the library), and the status line already says *disconnected* and recovers when the
robot goes away; it must also start that way. :class:`RobotWhenUp` stands in for
:class:`~iropro_baxter.robot.io.RosRobotIO` until the first connection:

* :class:`~iropro_gui.ros_link.RosLink` calls :meth:`RobotWhenUp.connect` in the background as
  soon as ``/robot/state`` arrives (it enables the robot, as the GUI did at start before);
* a job that needs the robot before that connects then, or fails with the robot adapter's own
  message ("timed out after 2.0 s waiting for /robot/state (is the robot or baxter_sim running ...)");
* STOP with no robot connected has nothing to halt (``halt``/``resume``/``hold`` do nothing).

Once connected every attribute is the adapter's own; its subscriptions survive a restart of
the robot (the status line then offers "Enable robot").
"""

from __future__ import annotations

import inspect
import threading
from typing import Any, Callable, Optional

#: Calls that only stop or hold a moving arm: without a robot nothing moves, so they do nothing.
NOTHING_TO_STOP = ("halt", "resume", "hold")


class RobotWhenUp:
    """A robot port that builds the real one (``connect``) on first need; see the module doc."""

    def __init__(self, connect: Callable[[], Any], cls: Optional[type] = None) -> None:
        """``connect`` builds the adapter (raising when the robot is not there); ``cls`` is its
        class (default :class:`~iropro_baxter.robot.io.RosRobotIO`), whose methods are offered
        before the connection."""
        if cls is None:
            from iropro_baxter.robot.io import RosRobotIO

            cls = RosRobotIO
        self._connect, self._cls = connect, cls
        self._io: Any = None
        self._lock = threading.Lock()

    @property
    def connected(self) -> bool:
        return self._io is not None

    def connect(self) -> Any:
        """The adapter, built now if it is not yet (raises what building it raises)."""
        with self._lock:
            if self._io is None:
                self._io = self._connect()
            return self._io

    @property
    def speed_ratio(self) -> float:
        """The adapter's speed ratio; before the connection, its constructor's default (what it
        will move at), so parts built at start plan for the right speed."""
        if self._io is not None:
            return float(self._io.speed_ratio)
        param = inspect.signature(self._cls).parameters.get("speed_ratio")
        if param is None or param.default is inspect.Parameter.empty:
            raise AttributeError("speed_ratio: the robot is not connected yet")
        return float(param.default)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        io = self._io
        if io is not None:
            return getattr(io, name)
        member = inspect.getattr_static(self._cls, name, None)
        if not inspect.isfunction(member):  # instance data (``robot``, ``ik``): only once connected
            raise AttributeError(f"{name}: the robot is not connected yet")

        def call(*args: Any, **kwargs: Any) -> Any:
            if name in NOTHING_TO_STOP and self._io is None:
                return None
            return getattr(self.connect(), name)(*args, **kwargs)

        call.__name__ = name
        return call
