"""The robot's enable / stop / reset state machine behind ``/robot/state``.

The Rethink SDK's ``RobotEnable`` never commands motion directly: it publishes on
``/robot/set_super_{enable,reset,stop}`` at 100 Hz and waits until ``/robot/state``
(``baxter_core_msgs/AssemblyState``) shows the requested condition. This module is that state,
free of ROS, so the bridge only maps topics to method calls and :meth:`RobotStateMachine.fields`
to a message.

Rules (baxter_sdk_contract.md §1.1):

* ``enable(True)`` enables the motors, **unless** the robot is stopped (software stop or e-stop)
  or in error: a stopped robot must be ``reset()`` first. The SDK's ``RobotEnable.enable()``
  does exactly that (it calls ``reset()`` when ``state.stopped``), so ignoring the request
  is what a real robot does and what the client expects.
* ``enable(False)`` always disables; it leaves ``stopped`` / e-stop fields alone.
* ``reset()`` clears error and stop and leaves the robot **disabled**, with
  ``estop_button = UNPRESSED`` and ``estop_source = NONE`` (the SDK's ``is_reset`` test).
  While the physical e-stop button is still pressed a reset cannot clear the stop; the SDK
  itself refuses (IOError) in that case, so the request is ignored here.
* ``stop()`` is the software e-stop: disabled, stopped, ``estop_source = UNKNOWN`` (2) and
  ``estop_button = UNPRESSED`` (0), as the Gazebo emulator reports it.
* ``ready`` mirrors ``enabled`` (the SDK never reads it).

The class is thread-safe (one lock) because ROS callbacks and the simulation tick run in
different threads.
"""

from __future__ import annotations

import threading
from dataclasses import asdict, dataclass
from typing import Callable

# AssemblyState constants (baxter_core_msgs/AssemblyState.msg).
ESTOP_BUTTON_UNPRESSED = 0
ESTOP_BUTTON_PRESSED = 1
ESTOP_BUTTON_UNKNOWN = 2
ESTOP_BUTTON_RELEASED = 3

ESTOP_SOURCE_NONE = 0
ESTOP_SOURCE_USER = 1
ESTOP_SOURCE_UNKNOWN = 2
ESTOP_SOURCE_FAULT = 3
ESTOP_SOURCE_BRAIN = 4


@dataclass
class AssemblyStateFields:
    """Plain mirror of ``baxter_core_msgs/AssemblyState`` (same field names and order)."""

    ready: bool = False
    enabled: bool = False
    stopped: bool = False
    error: bool = False
    estop_button: int = ESTOP_BUTTON_UNPRESSED
    estop_source: int = ESTOP_SOURCE_NONE


class RobotStateMachine:
    """Enable/stop/reset logic of the whole robot.

    The robot boots disabled and not stopped, like the real one after power-up: clients must
    enable it (``enable_robot.py -e`` or ``RobotEnable().enable()``) before arms move.

    Args:
        on_change: optional callback run (outside the lock) with the new fields after every
            transition that changed something, so the bridge can publish at once and the
            physics can drop motor torque on disable without polling.
    """

    def __init__(self, on_change: Callable[[dict[str, bool | int]], None] | None = None) -> None:
        self._lock = threading.Lock()
        self._s = AssemblyStateFields()
        self._on_change = on_change

    # -- queries -----------------------------------------------------------------------------

    @property
    def enabled(self) -> bool:
        """True when the motors may follow commands (the arm controllers check this)."""
        with self._lock:
            return self._s.enabled

    @property
    def stopped(self) -> bool:
        """True after a software stop or e-stop, until :meth:`reset`."""
        with self._lock:
            return self._s.stopped

    def fields(self) -> dict[str, bool | int]:
        """Every ``AssemblyState`` field by name, ready to splat into the ROS message."""
        with self._lock:
            return dict(vars(self._s))  # flat dataclass of primitives: a cheap copy (called at 100 Hz)

    # -- commands ----------------------------------------------------------------------------

    def enable(self, value: bool) -> bool:
        """Handle ``/robot/set_super_enable``.

        Returns:
            True if the request was applied, False if it was ignored (enable while stopped or
            in error). The SDK re-publishes at 100 Hz, so an ignored request is not an error.
        """

        def change(s: AssemblyStateFields) -> bool:
            if not value:
                s.enabled = False
                return True
            if s.stopped or s.error:
                return False
            s.enabled = True
            return True

        return self._transition(change)

    def reset(self) -> bool:
        """Handle ``/robot/set_super_reset``: clear error and stop, end disabled.

        Returns:
            False (and no change) while the e-stop button is physically pressed.
        """

        def change(s: AssemblyStateFields) -> bool:
            if s.estop_button == ESTOP_BUTTON_PRESSED:
                return False
            s.enabled = False
            s.stopped = False
            s.error = False
            s.estop_button = ESTOP_BUTTON_UNPRESSED
            s.estop_source = ESTOP_SOURCE_NONE
            return True

        return self._transition(change)

    def stop(self) -> bool:
        """Handle ``/robot/set_super_stop`` (software e-stop). Always applied."""

        def change(s: AssemblyStateFields) -> bool:
            s.enabled = False
            s.stopped = True
            # A software stop never touches the physical button; keep "pressed" if it is.
            if s.estop_button != ESTOP_BUTTON_PRESSED:
                s.estop_button = ESTOP_BUTTON_UNPRESSED
                s.estop_source = ESTOP_SOURCE_UNKNOWN
            return True

        return self._transition(change)

    def press_estop(self) -> None:
        """Simulate pressing the red e-stop button (GUI / tests): stop, source USER."""

        def change(s: AssemblyStateFields) -> bool:
            s.enabled = False
            s.stopped = True
            s.estop_button = ESTOP_BUTTON_PRESSED
            s.estop_source = ESTOP_SOURCE_USER
            return True

        self._transition(change)

    def release_estop(self) -> None:
        """Simulate twisting the e-stop button out.

        The robot stays stopped (button ``RELEASED``) until a :meth:`reset`, as on the real
        robot, so a released button alone never re-enables motion.
        """

        def change(s: AssemblyStateFields) -> bool:
            if s.estop_button != ESTOP_BUTTON_PRESSED:
                return False
            s.estop_button = ESTOP_BUTTON_RELEASED
            return True

        self._transition(change)

    def set_error(self, error: bool = True) -> None:
        """Raise (or clear) a fault, e.g. when the physics detects a blown-up simulation.

        An error disables the robot; only :meth:`reset` (or ``set_error(False)``) clears it.
        """

        def change(s: AssemblyStateFields) -> bool:
            s.error = error
            if error:
                s.enabled = False
            return True

        self._transition(change)

    # -- internals ---------------------------------------------------------------------------

    def _transition(self, change: Callable[[AssemblyStateFields], bool]) -> bool:
        with self._lock:
            before = asdict(self._s)
            applied = change(self._s)
            self._s.ready = self._s.enabled
            after = asdict(self._s)
        if after != before and self._on_change is not None:
            self._on_change(after)
        return applied
