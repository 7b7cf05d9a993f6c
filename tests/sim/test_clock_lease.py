"""The simulator's lease book (baxter_sim/clock_lease.py): how far /clock may run ahead of its clients.

Pure: the wall clock is a number the test passes, so every rule (the lead, expiry, release, the
stuck rule, a simulator reset) is checked exactly and fast.
"""

from __future__ import annotations

import math

import pytest

from baxter_sim.clock_lease import MAX_LEASES, LeaseBook
from baxter_sim.config import SimConfig

DT = 0.01


def test_no_lease_runs_free() -> None:
    book = LeaseBook(lead=0.04, grace=2.0)
    assert book.limit(wall=0.0) == math.inf
    assert book.may_step(1e6, wall=0.0)


def test_clock_stops_at_lead_beyond_the_slowest_lease() -> None:
    book = LeaseBook(lead=0.04, grace=2.0)
    book.renew("/fast", 10.0, wall=0.0)
    book.renew("/slow", 5.0, wall=0.0)
    assert book.limit(wall=0.1) == pytest.approx(5.04)
    assert book.may_step(5.04, wall=0.1)
    assert not book.may_step(5.05, wall=0.1)
    book.renew("/slow", 5.03, wall=0.2)  # the slow one caught up a little
    assert book.may_step(5.07, wall=0.2) and not book.may_step(5.08, wall=0.2)
    book.renew("/slow", 12.0, wall=0.3)  # now the fast one is the slowest
    assert book.limit(wall=0.3) == pytest.approx(10.04)


def test_a_simulated_run_never_gets_more_than_lead_ahead_of_a_starved_client() -> None:
    """A client that sees every 3rd tick late: the clock waits for it and never runs away."""
    book = LeaseBook(lead=0.04, grace=2.0)
    sim, wall, seen = 0.0, 0.0, 0.0
    book.renew("/client", seen, wall)
    worst = 0.0
    for i in range(3000):
        wall += 0.001
        if i % 7 == 0:  # the client gets CPU now and then and reports what it has seen
            seen = sim
            book.renew("/client", seen, wall)
        if book.may_step(sim + DT, wall):
            sim += DT
        worst = max(worst, sim - seen)
    assert worst <= 0.04 + 1e-9
    assert sim > 3.0  # and it did advance (about a tick per client renewal)


def test_a_silent_lease_expires_after_grace() -> None:
    book = LeaseBook(lead=0.04, grace=2.0)
    book.renew("/killed", 1.0, wall=0.0)
    assert not book.may_step(2.0, wall=1.9)
    assert book.may_step(2.0, wall=2.01)
    assert book.holders(wall=2.01) == []
    assert any("expired" in n and "/killed" in n for n in book.drain_notes())


def test_keep_alives_keep_a_lease_that_does_not_hold_the_clock() -> None:
    """A client that is up to date but whose clock stands still (another holds it) renews with
    the same time: its lease must stay, and not count as stuck."""
    book = LeaseBook(lead=0.04, grace=2.0)
    book.renew("/idle", 1.0, wall=0.0)
    book.renew("/holder", 0.98, wall=0.0)
    for k in range(1, 20):  # 5 s of keep-alives, sim at 1.0 waiting for /holder
        wall = 0.25 * k
        book.renew("/idle", 1.0, wall)
        book.renew("/holder", 0.98 + 0.001 * k, wall)
        assert not book.may_step(1.03, wall) or 0.98 + 0.001 * k + 0.04 >= 1.03
    assert book.holders(wall=5.0) == ["/holder", "/idle"]


def test_a_stuck_lease_stops_counting_until_it_moves() -> None:
    """Renewed (keep-alive) but never moving while it holds the clock back: a wedged /clock
    subscription. After grace the simulator runs on; when the lease moves it counts again."""
    book = LeaseBook(lead=0.04, grace=2.0)
    book.renew("/wedged", 1.0, wall=0.0)
    wall = 0.0
    while wall < 1.9:
        wall += 0.25
        book.renew("/wedged", 1.0, wall)
        assert not book.may_step(1.05, wall)
    wall = 2.3
    book.renew("/wedged", 1.0, wall)
    assert book.may_step(1.05, wall)
    assert any("stuck" in n for n in book.drain_notes())
    assert book.holders(wall) == []
    book.renew("/wedged", 1.2, wall + 0.1)  # it moves: counts again
    assert book.holders(wall + 0.1) == ["/wedged"]
    assert not book.may_step(5.0, wall + 0.1)
    assert book.may_step(1.24, wall + 0.1)


def test_a_lease_not_holding_the_clock_is_not_timed_as_stuck() -> None:
    """Held still for 5 s by another lease, then released: the first lease did not hold the
    clock back during those 5 s, so it is not declared stuck the moment the clock moves on."""
    book = LeaseBook(lead=0.04, grace=2.0)
    book.renew("/a", 1.0, wall=0.0)
    book.renew("/b", 0.96, wall=0.0)
    for k in range(1, 21):
        wall = 0.25 * k
        book.renew("/a", 1.0, wall)
        book.renew("/b", 0.96, wall)
        book.may_step(1.01, wall)  # /b holds (0.96 + 0.04 < 1.01), /a does not
    book.release("/b")
    assert not book.may_step(1.05, wall=5.01)  # /a holds now, and counts
    assert book.holders(5.01) == ["/a"]


def test_release_ends_a_lease_at_once() -> None:
    book = LeaseBook(lead=0.04, grace=2.0)
    book.renew("/done", 0.0, wall=0.0)
    assert not book.may_step(1.0, wall=0.1)
    book.release("/done")
    assert book.may_step(1.0, wall=0.1)
    book.release("/never-held")  # harmless
    notes = book.drain_notes()
    assert notes[0].startswith("lease taken by /done") and "released by /done" in notes[1]
    assert book.drain_notes() == []


def test_simulator_reset_to_zero_is_not_held_by_old_leases() -> None:
    book = LeaseBook(lead=0.04, grace=2.0)
    book.renew("/client", 100.0, wall=0.0)
    assert book.may_step(0.01, wall=0.1)  # the world restarted at t = 0
    book.renew("/client", 0.01, wall=0.2)  # the client saw the jump back
    assert book.may_step(0.05, wall=0.2) and not book.may_step(0.06, wall=0.2)


def test_bad_values_are_refused_or_ignored() -> None:
    with pytest.raises(ValueError, match="lead"):
        LeaseBook(lead=0.0)
    with pytest.raises(ValueError, match="grace"):
        LeaseBook(grace=math.nan)
    book = LeaseBook()
    book.renew("/x", math.nan, wall=0.0)
    assert book.limit(wall=0.0) == math.inf
    assert "not a time" in book.drain_notes()[0]


def test_a_flood_of_holders_is_bounded() -> None:
    """Made-up holder names cannot grow the book without bound (each would hold the clock)."""
    book = LeaseBook()
    for i in range(MAX_LEASES + 10):
        book.renew(f"/flood{i}" + "x" * 10_000, 1.0, wall=0.0)
    assert len(book.holders(wall=0.0)) == MAX_LEASES
    assert all(len(h) <= 200 for h in book.holders(wall=0.0))
    assert sum("refused" in n for n in book.drain_notes()) == 10
    assert book.may_step(5.0, wall=2.5)  # and they all expire


@pytest.mark.parametrize(
    "param,value",
    [
        ("lease_lead", 0.001),
        ("lease_lead", "nan"),
        ("lease_grace", 0.0),
        ("lease_grace", 1e9),
        ("lease_await_max", 0.0),
        ("lease_await_max", "nan"),
    ],
)
def test_simulator_parameters_are_checked(param: str, value: object) -> None:
    with pytest.raises(ValueError, match=f"~{param}=.*: give"):
        SimConfig.from_params({param: value})
    cfg = SimConfig.from_params({"lease_lead": 0.02, "lease_grace": 1.0, "lease_await_max": 5})
    assert (cfg.lease_lead, cfg.lease_grace, cfg.lease_await_max) == (0.02, 1.0, 5.0)


def test_the_clock_stands_for_an_awaited_client_until_it_has_a_lease_and_between_two() -> None:
    """``~lease_await``: no step at all while the named client has no lease (other leases or
    none); it counts as any lease once taken; released, the clock stands again; expired too."""
    book = LeaseBook(lead=0.04, grace=2.0, awaited="/scenario")
    assert not book.may_step(0.01, wall=0.0)  # at start: nobody yet
    book.renew("/perception", 0.0, wall=0.1)
    assert not book.may_step(0.01, wall=0.2)  # another client's lease does not do
    book.renew("/scenario", 0.0, wall=0.3)
    assert book.may_step(0.04, wall=0.3) and not book.may_step(0.05, wall=0.3)  # an ordinary lease now
    book.renew("/perception", 50.0, wall=0.4)
    book.renew("/scenario", 50.0, wall=0.4)
    book.release("/scenario")
    assert not book.may_step(50.01, wall=0.5)  # between two runs
    book.renew("/scenario", 50.0, wall=1.0)  # the next run's process
    assert book.may_step(50.01, wall=1.0)
    assert not book.may_step(50.01, wall=3.1)  # it went silent: expired after the grace...
    assert not book.may_step(50.01, wall=10.0)  # ...and the clock waits for it again
    notes = book.drain_notes()
    assert any("expired" in n for n in notes)
    # one note per wait: at start, between the runs, after the expiry; none while it lasts
    assert sum(n.startswith("the clock stands: waiting for a lease from /scenario") for n in notes) == 3, notes


def test_an_awaited_client_that_never_comes_holds_the_clock_at_most_await_max() -> None:
    book = LeaseBook(lead=0.04, grace=2.0, awaited="/scenario", await_max=30.0)
    assert not book.may_step(0.01, wall=100.0)
    assert not book.may_step(0.01, wall=129.9)
    assert book.may_step(0.01, wall=130.1)  # given up on it: runs free
    assert book.may_step(1e6, wall=131.0)
    notes = book.drain_notes()
    assert len(notes) == 2, notes  # the wait as it starts (a standing clock says why), its end
    assert "the clock stands: waiting for a lease from /scenario (at most 30 s" in notes[0], notes
    assert "no lease from /scenario for 30 s" in notes[1], notes
    book.renew("/scenario", 7.0, wall=140.0)  # it came after all: an ordinary lease
    assert not book.may_step(7.05, wall=140.0)
    book.release("/scenario")
    assert not book.may_step(7.01, wall=141.0)  # and waited for again once it has gone


def test_lease_await_must_be_a_node_name() -> None:
    assert SimConfig.from_params({"lease_await": "/iropro_scenario"}).lease_await == "/iropro_scenario"
    assert SimConfig.from_params({}).lease_await == ""
    with pytest.raises(ValueError, match="lease_await"):
        SimConfig.from_params({"lease_await": "iropro_scenario"})
    with pytest.raises(ValueError, match="await_max"):
        LeaseBook(awaited="/x", await_max=0.0)
