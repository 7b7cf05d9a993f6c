"""A lease on the simulator's clock: in sim-time mode, the simulator does not run ahead of this process.

Why: under ``/use_sim_time`` baxter_sim steps as fast as the machine allows. On a loaded machine
a client may get no CPU for a while and then find that seconds of sim time went by: its waits
shrank, its command streams had holes, a grasp was tried too late ("the gripper missed"). Results
must depend on the scenario and seed only. So a client that waits in sim time takes a lease: it
publishes, on ``/baxter_sim/lease`` (``iropro_msgs/SimLease``), the sim time it has observed
(``rospy.get_time()``), each time its ``/clock`` moves by ``step`` and as a keep-alive every
``keepalive`` s of wall clock; the simulator does not step ``/clock`` more than a small lead
(40 ms) beyond the slowest live lease. A starved client thus holds the world still until it has
caught up. The simulator's side (expiry of a silent lease after 2 s of wall clock, so a killed
client never freezes it) is ``baxter_sim/clock_lease.py``.

**Pacing a stream** (:meth:`SimLease.pace`): a set-point stream (``robot/io.py``
``stream_trajectory``) must see every tick of the robot's clock, or its motion runs slower in sim
time than it was planned (the simulator ran up to ~16x real time past a loop that sends a
set-point every 10 ms of wall clock). While a :class:`Pacer` is held, the lease reports the time
the stream has acted on, less the simulator's lead plus one tick, instead of the time this process
has seen: the simulator steps one tick past each set-point and waits for the next. A lockstep
only while a stream runs, so waits elsewhere keep the free-running clock.

Only in sim-time mode: with wall-clock time (a real robot, ``sim.launch`` by default) taking a
lease does nothing, and nothing is published. A lease is per process (:func:`hold_sim_lease` is
idempotent) and released when ROS shuts down.

>>> rospy.init_node("my_program")
>>> hold_sim_lease()            # after init_node; None under wall-clock time
"""

from __future__ import annotations

import contextlib
import functools
import threading
import time
import warnings
from typing import Any, Callable, Iterator, Optional, TypeVar

import rospy
from rosgraph_msgs.msg import Clock

T = TypeVar("T")

LEASE_TOPIC = "/baxter_sim/lease"
#: s of sim time the observed clock must move before the next renewal (two 10 ms ticks, half the lead).
STEP = 0.02
#: s of wall clock between keep-alives while the clock stands still (the simulator's grace is 2 s).
KEEPALIVE = 0.25
#: s of sim time the simulator may run beyond a lease (its ``~lease_lead``; read from
#: ``/baxter_sim/lease_lead`` when the simulator set it, else this default).
LEAD = 0.04
#: s of sim time of one simulator tick (100 Hz physics and control).
TICK = 0.01


class SimLease:
    """This process's lease; renewed from its ``/clock`` callback and a keep-alive thread."""

    def __init__(
        self, holder: Optional[str] = None, topic: str = LEASE_TOPIC, step: float = STEP, keepalive: float = KEEPALIVE
    ) -> None:
        from iropro_msgs.msg import SimLease as LeaseMsg

        self._msg_type = LeaseMsg
        self.holder = holder or rospy.get_name()
        self.step, self.keepalive = step, keepalive
        self._lock = threading.Lock()
        self._sent: Optional[float] = None  # observed time of the last renewal
        self._released = False
        self._caps: dict[int, float] = {}  # pacer id -> sim time it lets the simulator reach
        self._holds: dict[int, float] = {}  # hold id -> the same, for a Hold (a stream comes first)
        self._waits = 0  # threads of this process waiting for the robot: holds do not count meanwhile
        self._next_cap = 0
        self.lead = float(rospy.get_param("/baxter_sim/lease_lead", LEAD))
        with warnings.catch_warnings():  # queue_size=None: published in the calling thread, no thread hop
            warnings.simplefilter("ignore", SyntaxWarning)
            self._pub = rospy.Publisher(topic, LeaseMsg, queue_size=None, tcp_nodelay=True)
        self._sub = rospy.Subscriber("/clock", Clock, self._on_clock, queue_size=1, tcp_nodelay=True)
        self._thread = threading.Thread(target=self._keep_alive, name="sim-lease", daemon=True)
        self._thread.start()
        rospy.on_shutdown(self.release)

    def _publish(self, observed: float, release: bool = False) -> None:
        self._pub.publish(
            self._msg_type(holder=self.holder, observed=rospy.Time.from_sec(max(0.0, observed)), release=release)
        )

    def _on_clock(self, msg: Any) -> None:
        """Renew when the observed time moved by ``step`` (or back: the simulator restarted).

        The time is the ``/clock`` message this process just received, the one ``rospy.get_time()``
        returns from now on (rospy's own subscriber shares this connection and runs first)."""
        now = msg.clock.to_sec()
        with self._lock:
            if self._released:
                return
            if self._sent is not None and self._sent <= now < self._sent + self.step:
                return
            self._report(now)  # a pacer's or hold's limit when lower than what was seen

    def _keep_alive(self) -> None:
        while not rospy.is_shutdown():
            time.sleep(self.keepalive)
            with self._lock:
                if self._released:
                    return
                if self._sent is not None:  # only once /clock has been seen: no lease before that
                    try:
                        self._publish(self._sent)
                    except rospy.ROSException:  # shutting down
                        return

    def pace(self) -> Pacer:
        """A :class:`Pacer` for one set-point stream (use as a context manager)."""
        with self._lock:
            self._next_cap += 1
            return Pacer(self, self._next_cap)

    def hold(self) -> Hold:
        """A :class:`Hold` on the clock for one computation (use as a context manager)."""
        with self._lock:
            self._next_cap += 1
            return Hold(self, self._next_cap)

    @contextlib.contextmanager
    def waiting(self) -> Iterator[None]:
        """This process waits for the robot (sim time must pass): its holds do not count meanwhile.

        Why: a hold is for pure computation, but computation may reach a wait it did not know of
        (the first use of a gripper waits for its state topic). Held, that wait would stand until
        the simulator gave the lease up as stuck (2 s of wall clock)."""
        with self._lock:
            self._waits += 1
            self._report()
        try:
            yield
        finally:
            with self._lock:
                self._waits -= 1
                if not self._waits:
                    self._anchor_holds()
                self._report()

    def _anchor_holds(self) -> None:
        """Holds count again from the time seen now (caller holds the lock; after a wait or a
        motion). Why: a hold stands the clock for a computation; time that passed while this
        process waited or moved was meant to pass, and from here the clock stands where it got to
        (a hold taken before the wait would otherwise report its entry time, long gone)."""
        if self._holds:
            reach = rospy.get_time() + self.lead
            for key, cap in self._holds.items():
                self._holds[key] = max(cap, reach)

    def _set_cap(self, key: int, reach: Optional[float], hold: bool = False) -> None:
        """Let the simulator reach sim time ``reach`` for pacer (or ``hold``) ``key`` (None: it is done).

        While a stream runs or a motion plays, holds do not count: a computation held on another
        thread (the GUI plans while the arm moves) must not stop the motion's clock."""
        with self._lock:
            if self._released:
                return
            caps = self._holds if hold else self._caps
            if reach is None:
                caps.pop(key, None)
                if not hold and not self._caps and not self._waits:
                    self._anchor_holds()  # the motion is over: a hold stands the clock at its end
            else:
                caps[key] = reach
            self._report()

    def _report(self, now: Optional[float] = None) -> None:
        """Publish how far the simulator may run (caller holds the lock): the time seen here
        (``now``, else ``rospy.get_time()``), or less: to the slowest pacer, else the earliest hold
        (while a motion streams or plays, its pacer counts, not holds; while a thread waits for
        the robot, no hold counts). Never more than the time seen: a motion the simulator
        plays up to a pacer's ``reach`` still keeps within the lead of this process's clock."""
        if self._released:
            return
        seen = rospy.get_time() if now is None else now
        active = self._caps or ({} if self._waits else self._holds)
        observed = min(min(active.values()) - self.lead, seen) if active else seen
        if observed == self._sent:
            return
        self._sent = observed
        try:
            self._publish(observed)
        except rospy.ROSException:  # shutting down
            pass

    def release(self) -> None:
        """End the lease now (the simulator runs free of this process); idempotent."""
        with self._lock:
            if self._released:
                return
            self._released = True
            try:
                self._publish(self._sent or 0.0, release=True)
            except rospy.ROSException:
                pass
        try:
            self._sub.unregister()
        except Exception:  # rospy already tore its topics down
            pass


class Pacer:
    """Holds the simulator's clock to one stream's progress; see :meth:`SimLease.pace`.

    >>> with lease.pace() as pacer:
    ...     while streaming:
    ...         send_set_point(); pacer.acted(rospy.get_time())  # the simulator may step one tick
    """

    def __init__(self, lease: SimLease, key: int) -> None:
        self._lease, self._key = lease, key

    def acted(self, at: float) -> None:
        """The stream has sent what it had to send at sim time ``at``: one more tick may pass."""
        self._lease._set_cap(self._key, at + TICK + 1e-6)

    def reach(self, until: float) -> None:
        """The simulator may step up to sim time ``until`` and then waits (a motion it plays
        itself ends there, ``robot/sim_stream.py``)."""
        self._lease._set_cap(self._key, until + 1e-6)

    def close(self) -> None:
        self._lease._set_cap(self._key, None)

    def __enter__(self) -> Pacer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Hold:
    """Holds the simulator's clock at the time this process has seen while a computation runs.

    Why: a free-running simulator steps and publishes ``/clock`` and the robot's state topics
    hundreds of times a second of wall clock. While a process only computes (the perception
    pipeline on a cloud it already has), that is work nobody waits for: it took a core from the
    computation and filled every subscriber's receive threads (a detection let 2.7 s of sim time
    pass). Held, the simulator goes at most its lead (40 ms) beyond the time seen at entry and then
    waits, repeating its state topics on the wall clock so no one takes it for a lost robot.
    Time passes again while this process waits for the robot (``robot/wait.py`` ``wait_for``,
    :meth:`SimLease.waiting`) or moves it (a :class:`Pacer`); after that the hold counts from the
    time reached. So a hold may span a whole program (``iropro run`` holds its scenario: the world
    moves only while the program waits or moves, never while it computes). A wait of another
    kind (``rospy.sleep``, a loop on ``rospy.get_time``) inside a hold stands until the simulator
    gives the lease up as stuck (2 s of wall clock).

    >>> with lease.hold():
    ...     result = pipeline(cloud)
    """

    def __init__(self, lease: SimLease, key: int) -> None:
        self._lease, self._key = lease, key

    def __enter__(self) -> Hold:
        self._lease._set_cap(self._key, rospy.get_time() + self._lease.lead, hold=True)
        return self

    def __exit__(self, *exc: object) -> None:
        self._lease._set_cap(self._key, None, hold=True)


@contextlib.contextmanager
def clock_held() -> Iterator[None]:
    """:meth:`SimLease.hold` of this process's lease, or nothing (no lease: wall clock, a real robot)."""
    lease = current_lease()
    if lease is None:
        yield
        return
    with lease.hold():
        yield


@contextlib.contextmanager
def time_passing() -> Iterator[None]:
    """:meth:`SimLease.waiting` of this process's lease, or nothing (no lease)."""
    lease = current_lease()
    if lease is None:
        yield
        return
    with lease.waiting():
        yield


def held(fn: Callable[..., T]) -> Callable[..., T]:
    """``fn`` run with the clock held (:func:`clock_held`, looked up at each call: nothing is
    held without a lease). Only for calls that never wait for sim time to pass (see :class:`Hold`)."""

    @functools.wraps(fn)
    def run_held(*args: Any, **kwargs: Any) -> T:
        with clock_held():
            return fn(*args, **kwargs)

    return run_held


def hold_during(obj: Any, *names: str) -> None:
    """Run ``obj``'s methods ``names`` with the clock held (:func:`held`), on this instance.

    For the product's pure computations behind a port (IK, motion and task planning: they call
    services and workers on the wall clock, never wait for sim time). Nothing happens without a
    lease (wall clock). A name ``obj`` does not have is an error: the caller's list is stale."""
    if current_lease() is None:
        return
    for name in names:
        setattr(obj, name, held(getattr(obj, name)))  # AttributeError names the stale entry


_lease: Optional[SimLease] = None
_lease_lock = threading.Lock()


def hold_sim_lease() -> Optional[SimLease]:
    """This process's lease (taken on the first call), or None when ROS time is the wall clock.

    Call after ``rospy.init_node``; the robot adapter (``compose.ros_robot_io``), the perception
    node and the GUI call it, so a program built on them holds one already.
    """
    global _lease
    if rospy.rostime.is_wallclock():  # rospy read /use_sim_time at init_node: false, a robot's wall clock
        return None
    with _lease_lock:
        if _lease is None:
            _lease = SimLease()
        return _lease


def current_lease() -> Optional[SimLease]:
    """This process's lease if it took one (:func:`hold_sim_lease`), else None; never takes one."""
    return _lease
