"""A claw's grip is read once the fingers have stopped, not the instant a blocking close returns.

A blocking close ends when the fingers are within the dead zone (5 %) of closed. An object barely
wider than the closed claw (a ROOF's 4 cm side; closed 3.6 cm) is squeezed to there a few ticks
before the gripper reports ``gripping``; reading it at once said "missed" with the ROOF in the
claw (Table I task 6, about 1 run in 50). The gripper states here are played by a thread, in the
order and with the gaps the simulator produced them; the client code under test is the real one.
"""

from __future__ import annotations

import threading
import time

import pytest
from baxter_core_msgs.msg import EndEffectorState

from iropro_baxter.robot.gripper import Gripper
from iropro_baxter.robot.wait import Heartbeat

pytestmark = pytest.mark.ros


def _played(states: list[tuple[float, int, int]]) -> Gripper:
    """A left Gripper whose state follows ``states`` = [(seconds after start, moving, gripping)]."""
    g = Gripper.__new__(Gripper)
    g.side, g._lock, g.heartbeat = "left", threading.Lock(), Heartbeat("played")
    g._state = EndEffectorState(position=4.4, moving=1, gripping=0)

    def play() -> None:
        t0 = time.monotonic()
        for at, moving, gripping in states:
            time.sleep(max(0.0, t0 + at - time.monotonic()))
            with g._lock:
                g._state = EndEffectorState(position=4.4, moving=moving, gripping=gripping)
            g.heartbeat.beat()
        while time.monotonic() < t0 + 3.0:  # keep the heartbeat alive
            g.heartbeat.beat()
            time.sleep(0.02)

    threading.Thread(target=play, daemon=True).start()
    return g


def test_grip_reported_a_few_ticks_after_the_close_returned_counts(ros_node: str) -> None:
    g = _played([(0.03, 0, 0), (0.06, 0, 1)])
    assert not g.gripping()  # what the executor read before: "the gripper missed"
    assert g.settled_grip(timeout=1.0, still_for=0.2)


def test_fingers_stopped_on_nothing_is_a_miss(ros_node: str) -> None:
    g = _played([(0.03, 0, 0)])
    assert not g.settled_grip(timeout=1.0, still_for=0.1)
