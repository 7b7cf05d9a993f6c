"""How far the simulator's ``/clock`` may run ahead of its clients (sim-time mode): the lease book.

Why: in sim-time mode the simulator steps as fast as the machine allows. A client that gets no
CPU for a while (a loaded machine) then wakes up to find that seconds of sim time went by: every
wait it measures in sim time shrank, every stream it sends has a hole, and the outcome of a
scenario depends on how busy the machine was (issue 17 item 9). A client that matters therefore
holds a *lease* (:mod:`iropro_baxter.robot.sim_lease`): it publishes the sim time it has observed,
and the simulator does not step ``/clock`` more than ``lead`` seconds of sim time beyond the
slowest live lease. A starved client holds the world still until it has caught up; with no lease
the simulator runs free, as before.

A lease must never freeze the simulator for good, so it stops counting when

* it is **released** (the client shuts down cleanly),
* it **expired**: no message for ``grace`` seconds of wall clock (the client was killed or is
  frozen, e.g. SIGSTOP), or
* it is **stuck**: it has held the clock back for ``grace`` wall seconds without its observed time
  moving (the client still renews it, but its ``/clock`` subscription is wedged). It counts again
  as soon as its time moves.

**An awaited client** (``awaited``, the simulator's ``~lease_await``): the clock also stands while
that holder has no lease at all, at start and between two of its leases; a test bed that runs
one client after another (``iropro run``: one scenario process per run) sets it, so the world
does not run on, unwatched, while the next client starts (19 s of sim time before the first
run and 6-8 s between runs went that way: 20-25 % of a Table I task 1 run's ticks). Each wait
is logged as it starts, so a user who sees a standing clock reads why. After ``await_max`` s of
wall clock without it the simulator runs on (logged), until the holder has come and gone again.

Pure (no rospy): :class:`LeaseBook` is told the wall time by its caller, so it is unit-tested
with a fake clock; ``baxter_sim/node.py`` feeds it from the lease topic and asks it before each tick.
Thread-safe: renewals come from a rospy callback thread, questions from the physics thread.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field
from typing import Optional

#: The topic clients publish their leases on (``iropro_msgs/SimLease``).
LEASE_TOPIC = "/baxter_sim/lease"
#: s of sim time /clock may run beyond the slowest live lease (3 ticks of 10 ms + a margin).
DEFAULT_LEAD = 0.04
#: At most this many holders at once (one per client process; more is a flood of made-up names).
MAX_LEASES = 64
#: Holder names are cut to this many characters (node names are far shorter).
MAX_NAME = 200
#: s of wall clock after which a silent (or stuck) lease stops counting. Below the clients' 3 s
#: "robot lost" threshold, so a killed client never makes the others give the robot up.
DEFAULT_GRACE = 2.0
#: s of wall clock the clock stands for an awaited holder that has no lease before running on.
DEFAULT_AWAIT_MAX = 30.0


@dataclass
class _Lease:
    observed: float  # sim time the holder has seen
    renewed: float  # wall time of its last message
    moved: float  # wall time it last changed, or last did not hold the clock back
    stuck: bool = False


@dataclass
class LeaseBook:
    """The live leases and the rule: step to ``t`` only if ``t <= slowest observed + lead``."""

    lead: float = DEFAULT_LEAD
    grace: float = DEFAULT_GRACE
    awaited: str = ""  # a holder the clock waits for while it has no lease ('' = none)
    await_max: float = DEFAULT_AWAIT_MAX
    _absent_since: Optional[float] = None  # wall time since which the awaited holder has no lease
    _leases: dict[str, _Lease] = field(default_factory=dict)
    _notes: list[str] = field(default_factory=list)
    _lock: threading.Lock = field(default_factory=threading.Lock)

    def __post_init__(self) -> None:
        self.awaited = self.awaited[:MAX_NAME]
        for name, value in (("lead", self.lead), ("grace", self.grace), ("await_max", self.await_max)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"lease {name} must be a positive number of seconds, got {value!r}")

    # ------------------------------------------------------------------ from the clients
    def renew(self, holder: str, observed: float, wall: float) -> None:
        """``holder`` has seen sim time ``observed`` (a new lease, a step forward, a keep-alive,
        or a jump back after a simulator reset)."""
        holder = holder[:MAX_NAME]
        if not math.isfinite(observed):
            with self._lock:
                self._notes.append(f"lease of {holder} ignored: observed time {observed} is not a time")
            return
        with self._lock:
            lease = self._leases.get(holder)
            if lease is None:
                if len(self._leases) >= MAX_LEASES:
                    self._notes.append(f"lease of {holder} refused: {MAX_LEASES} holders already")
                    return
                self._leases[holder] = _Lease(observed, wall, wall)
                self._notes.append(f"lease taken by {holder} at sim time {observed:.3f}")
                return
            if observed != lease.observed:
                if lease.stuck:
                    self._notes.append(f"lease of {holder} moves again (sim time {observed:.3f}): it counts again")
                lease.observed, lease.moved, lease.stuck = observed, wall, False
            lease.renewed = wall

    def release(self, holder: str) -> None:
        """``holder`` is done: its lease ends at once."""
        with self._lock:
            if self._leases.pop(holder[:MAX_NAME], None) is not None:
                self._notes.append(f"lease released by {holder}")

    # ------------------------------------------------------------------ from the simulator
    def limit(self, wall: float, next_time: Optional[float] = None) -> float:
        """The latest sim time ``/clock`` may show now (``math.inf``: no live lease, run free;
        ``-math.inf``: no step at all, the awaited holder has no lease yet).

        ``next_time`` is the time the caller wants to step to: a lease holding that step back
        is timed for the *stuck* rule (None: only look). Expired leases are dropped here.
        """
        with self._lock:
            bound = self._awaiting(wall)
            for holder, lease in list(self._leases.items()):
                if wall - lease.renewed > self.grace:
                    del self._leases[holder]
                    self._notes.append(
                        f"lease of {holder} expired: no renewal for {wall - lease.renewed:.1f} s "
                        "(the client was killed or is frozen)"
                    )
                    continue
                if lease.stuck:
                    continue
                allowed = lease.observed + self.lead
                if next_time is None:
                    pass
                elif allowed >= next_time:
                    lease.moved = wall  # not holding the clock back: nothing to time
                elif wall - lease.moved > self.grace:
                    lease.stuck = True
                    self._notes.append(
                        f"lease of {holder} is stuck at sim time {lease.observed:.3f}: it held "
                        f"the clock for {wall - lease.moved:.1f} s without moving; running on "
                        "without it until it moves"
                    )
                    continue
                bound = min(bound, allowed)
            return bound

    def _awaiting(self, wall: float) -> float:
        """``-math.inf`` while the awaited holder has had no lease for less than ``await_max`` s of
        wall clock, else ``math.inf`` (caller holds the lock; expiry is checked first)."""
        if not self.awaited:
            return math.inf
        lease = self._leases.get(self.awaited)
        if lease is not None and wall - lease.renewed <= self.grace:
            self._absent_since = None
            return math.inf
        if self._absent_since is None:
            self._absent_since = wall
            self._notes.append(
                f"the clock stands: waiting for a lease from {self.awaited} (at most {self.await_max:.0f} s "
                "of wall clock)"
            )
        if wall - self._absent_since <= self.await_max:
            return -math.inf
        if self._absent_since != -math.inf:
            self._notes.append(
                f"no lease from {self.awaited} for {self.await_max:.0f} s of wall clock: running on without it"
            )
            self._absent_since = -math.inf  # given up until it comes and goes again
        return math.inf

    def may_step(self, next_time: float, wall: float) -> bool:
        """Whether the simulator may step ``/clock`` to ``next_time`` now."""
        return next_time <= self.limit(wall, next_time) + 1e-9

    def holders(self, wall: float) -> list[str]:
        """Holders of leases that count now (sorted)."""
        self.limit(wall)
        with self._lock:
            return sorted(h for h, lease in self._leases.items() if not lease.stuck)

    def drain_notes(self) -> list[str]:
        """What happened to the leases since the last call (for the simulator's log)."""
        with self._lock:
            notes, self._notes = self._notes, []
            return notes
