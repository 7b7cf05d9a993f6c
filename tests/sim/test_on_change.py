"""``baxter_sim.ros_bridge.OnChange``: slow state topics go out on change, else every 50 ms of sim time."""

from __future__ import annotations

from baxter_sim.ros_bridge import UNCHANGED_PERIOD, OnChange, endpoint_content


def _sent(gate: OnChange, contents: list[object], dt: float = 0.01) -> list[int]:
    return [k for k, c in enumerate(contents) if gate.due(c, round(k * dt, 6))]


def test_unchanged_content_goes_out_every_period_and_a_change_at_once() -> None:
    gate = OnChange()
    ticks = ["a"] * 23 + ["b"] + ["b"] * 11
    sent = _sent(gate, ticks)
    assert sent[:3] == [0, 5, 10], sent  # the first at once, then every 50 ms (5 ticks)
    assert 23 in sent, sent  # the change at its own tick
    assert sent[sent.index(23) + 1] == 28, sent  # and the period restarts from it
    assert UNCHANGED_PERIOD == 0.05


def test_forced_and_backwards_time_publish() -> None:
    gate = OnChange()
    assert gate.due("x", 1.0)
    assert not gate.due("x", 1.01)
    assert gate.due("x", 1.01, force=True)  # a held repeat: same time, same content, sent
    assert gate.due("x", 0.2)  # the clock went back (a restarted simulator): sent, not held for 0.8 s
    assert not gate.due("x", 0.21)


def test_an_endpoint_state_changes_with_its_pose_not_with_rest_jitter() -> None:
    from baxter_sim.world import EndpointReading

    def reading(x: float, vx: float = 0.0, fz: float = 0.0) -> EndpointReading:
        return EndpointReading(
            (x, 0.2, 0.1), (0.0, 1.0, 0.0, 0.0), (vx, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, fz), (0.0,) * 3
        )

    rest = endpoint_content(reading(0.5))
    assert endpoint_content(reading(0.5 + 2e-7, vx=3e-6)) == rest  # a holding arm's tick-to-tick jitter
    assert endpoint_content(reading(0.5 + 3e-5)) != rest  # 30 um: it moved
    assert endpoint_content(reading(0.5, vx=0.001)) != rest  # starting to move
    assert endpoint_content(reading(0.5, fz=-1.5)) != rest  # picked something up
