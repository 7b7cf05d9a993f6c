"""The composition root: the one place that builds the product's parts and plugs them together.

Why one place: the GUI, the ROS nodes, the Python API and the test bed's ``iropro run`` all need
the same parts (library, robot IO, world source, planner, program executor, plan executor,
Teacher) wired the same way: one :class:`ProgramExecutor` shared by the Teacher and the plan
executor (so one STOP halts whichever runs), the perception client behind a clear-view move (an
arm over the table hides objects from the camera), one planner worker per process. Before, each
of them built its own, and the GUI and the planner node each started a Fast Downward worker.
Nobody else calls ``Planner()`` or ``PlanExecutor(...)`` (tests of those classes may).

Two levels: :func:`build_stack` composes parts it is given (pure: the unit tests pass fakes);
:func:`ros_stack` builds the ROS adapters (:mod:`iropro_baxter.robot`) and then composes them. A
world source is always injectable, which is how the test bed runs the product against the
simulator's ground truth without the product importing the test bed.

Every arm motion goes through one motion port (:func:`motion_service`, README "How motion
works"): the program executor's transits and lines, the clear-view moves before a detection, the
GUI's and the scripted user's teleoperation. Its planning scene is the stack world's latest
detection (the world remembers it) plus what the grippers hold: the robot IO given to every
part reports each gripper change to it. ``build_stack(..., motion=None)`` (kinematic fakes) plans
nothing: straight joint paths, unchecked.

Plans made for execution are reach-aware (:func:`reach_aware_planner`, README "Reach-aware
planning"): a stack's planner checks every binding of a taught action with the robot's IK at the
latest detection (the stack's world remembers it) and rules out those the arm cannot execute.
``build_stack(..., reach=False)`` and :func:`task_planner` plan without it (the planner node has
no robot).

>>> import rospy; rospy.init_node("my_program")
>>> stack = ros_stack("~/.ros/iropro/library.db")
>>> stack.teacher.begin_demonstration("house", "move-base", arm="right")
>>> ex = stack.plan_executor(domain, stack.library.actions("house"), mode="ff", timeout=20.0)
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Mapping, Optional, Sequence, Union

from .api import Teacher
from .core.actions.program import Program, TaughtAction
from .core.domain import Domain
from .core.library.store import Library
from .core.planning.reach import APPROACH, ReachChecker
from .core.planning.reach_task import ReachAwarePlanner, RememberingWorld, programs_of
from .core.ports import DemoRecorder, Detect, MotionPort, RobotIO, TaskPlanner, WorldSource
from .core.world import Landmark, Perceived
from .execution.plan_executor import Decision, Failure, PlanExecutor, action_programs
from .execution.program_executor import ProgramExecutor

if TYPE_CHECKING:
    from .motion.service import MotionService
    from .robot.io import RosRobotIO

#: s a detection may take before it fails (the perception node's own timeout is shorter).
DETECT_TIMEOUT = 10.0

Programs = Union[Mapping[str, Program], Sequence[TaughtAction]]


# ------------------------------------------------------------------ single parts


def open_library(path: Union[str, Path]) -> Library:
    """The library file at ``path`` (``~`` expanded, its folder created): fails now on a bad path."""
    p = Path(path).expanduser()
    p.parent.mkdir(parents=True, exist_ok=True)
    return Library(p)


def task_planner(mem_mb: Optional[int] = None) -> TaskPlanner:
    """A planner with one warm Fast Downward worker (started on first use); ``close()`` it."""
    from .core.planning.planner import Planner

    return Planner() if mem_mb is None else Planner(mem_mb)


def reach_aware_planner(
    planner: TaskPlanner,
    io: RobotIO,
    library: Union[Library, Callable[[], Library]],
    landmarks: Callable[[], Optional[Mapping[str, Landmark]]],
    approach: float = APPROACH,
    collides: Optional[Callable[[str, Mapping[str, float]], Optional[str]]] = None,
) -> ReachAwarePlanner:
    """``planner`` with reach facts: the programs of ``library``'s actions (or of the library a
    callable gives, e.g. this thread's) checked with ``io``'s IK at ``landmarks()`` (the latest
    detection; None: plan as ``planner`` does), and with ``collides`` (the motion port's check of
    the robot against itself and the table) when given."""
    checker = ReachChecker(io.solve_ik, collides=collides, approach=approach)
    return ReachAwarePlanner(planner, checker, programs_of(library), landmarks)


def program_executor(io: RobotIO, motion: Optional[MotionPort] = None) -> ProgramExecutor:
    """Runs taught programs on ``io``, every motion planned through ``motion`` (None: unchecked)."""
    return ProgramExecutor(io, motion=motion)


def motion_service(
    io: RobotIO, latest: Optional[Callable[[], Optional[Perceived]]] = None
) -> tuple[RobotIO, MotionService]:
    """The collision-checked motion port over ``io`` (scene: ``latest()``, the latest detection;
    set its ``latest`` later when the world is built after it), and ``io`` with every gripper
    change reported to it: give that IO to every part, so the scene knows what is held."""
    from .motion.service import MotionService, TrackedIO

    service = MotionService(io, latest=latest)
    return TrackedIO(io, service), service


def plan_executor(
    domain: Domain,
    programs: Programs,
    *,
    detect: Detect,
    runner: ProgramExecutor,
    planner: Optional[TaskPlanner],
    mode: str = "auto",
    timeout: float = 10.0,
    decide: Optional[Callable[[Failure], Decision]] = None,
    confirm: Optional[Callable[[int, int, str], bool]] = None,
    progress: Optional[Callable[[int, int, str], None]] = None,
    stop_robot: Optional[Callable[[], None]] = None,
    will_move: Optional[Callable[[str], bool]] = None,
) -> PlanExecutor:
    """A closed-loop executor of plans in ``domain``: programs run on ``runner``, replans go to
    ``planner`` (with ``mode`` and ``timeout``; None: no replanning), a cancel halts ``runner``
    (or calls ``stop_robot``). ``programs`` is action name → program, or the taught actions.
    ``will_move``: the world source's (``ClearViewWorld.will_move``), told each step's arm."""
    progs = dict(programs) if isinstance(programs, Mapping) else action_programs(programs)
    plan = None if planner is None else (lambda d, p: planner.plan(d, p, mode, timeout))
    kw: dict[str, Any] = {} if decide is None else {"decide": decide}
    return PlanExecutor(
        domain,
        progs,
        detect,
        runner.run,
        plan=plan,
        confirm=confirm,
        progress=progress,
        stop_robot=stop_robot or runner.stop,
        will_move=will_move,
        **kw,
    )


def ros_robot_io(enable: bool = True) -> RosRobotIO:
    """The robot over the Baxter SDK topics (a real Baxter or baxter_sim); needs ``rospy.init_node``.
    Under sim time this process also takes a lease on the simulator's clock (``robot/sim_lease.py``)."""
    from .robot.io import RosRobotIO
    from .robot.sim_lease import hold_sim_lease

    hold_sim_lease()
    return RosRobotIO(enable=enable)


#: Environment variable: "0" makes :func:`perception_world` park every arm over the table before
#: every detection, as before the self-filter; unset or "1": keep the arms where they are unless
#: they are in the way (the default since the shipped scenarios' 10-seed table passed with it).
KEEP_ARMS_ENV = "IROPRO_KEEP_ARMS"


def perception_world(
    io: RobotIO,
    detect: Optional[Detect] = None,
    timeout: float = DETECT_TIMEOUT,
    motion: Optional[MotionPort] = None,
    keep_arms: Optional[bool] = None,
) -> WorldSource:
    """The perception node's ``/iropro/detect`` (or ``detect``, e.g. a logging wrapper of it),
    after moving an arm that is over the table out of the camera's view (planned through
    ``motion`` when given).

    ``keep_arms=True`` (None, the default: unless the :data:`KEEP_ARMS_ENV` environment variable
    is "0") detects with the arms where they are and moves only an arm in the way (it holds
    something, both arms work, or it touches or hides a landmark that matters:
    :class:`ClearViewWorld`); the node's self-filter removes the arms' own points. ``False``
    parks every arm over the table before every detection (README Perception, "When an arm is
    still parked")."""
    import os

    from .robot.clear_view import ClearViewWorld

    if detect is None:
        from .robot.perception import detect_world

        detect = functools.partial(detect_world, timeout=timeout)
    from .robot.sim_lease import held

    detect = held(detect)  # the world stands still while it is perceived (baxter_sim renders while held)
    if keep_arms is None:
        keep_arms = os.environ.get(KEEP_ARMS_ENV, "1") != "0"
    view = None
    if keep_arms:
        from .robot.perception import arm_view

        view = arm_view
    return ClearViewWorld(io, detect, motion, view)


# ------------------------------------------------------------------ the whole stack


@dataclass
class Stack:
    """Everything one process needs to teach, plan and execute, wired together."""

    library: Library
    io: RobotIO
    world: WorldSource
    planner: TaskPlanner
    programs: ProgramExecutor
    teacher: Teacher
    motion: Optional[MotionPort] = None  # what teleoperation plans through (None: unchecked fakes)

    def detect(self) -> Perceived:
        return self.world.detect()

    def plan_executor(
        self,
        domain: Domain,
        programs: Programs,
        *,
        mode: str = "auto",
        timeout: float = 10.0,
        detect: Optional[Detect] = None,
        **callbacks: Any,
    ) -> PlanExecutor:
        """:func:`plan_executor` on this stack's world, program executor and planner; ``callbacks``:
        ``decide``, ``confirm``, ``progress``, ``stop_robot``."""
        return plan_executor(
            domain,
            programs,
            detect=detect or self.world.detect,
            runner=self.programs,
            planner=self.planner,
            mode=mode,
            timeout=timeout,
            will_move=getattr(self.world, "will_move", None) if detect is None else None,
            **callbacks,
        )

    def stop(self) -> None:
        """STOP: halt the running program (the arm holds) and cancel a running search."""
        self.programs.stop()
        self.planner.cancel()

    def close(self) -> None:
        """Stop the planner's worker (the library belongs to whoever opened it)."""
        self.planner.close()


def build_stack(
    library: Library,
    io: RobotIO,
    world: WorldSource,
    planner: Optional[TaskPlanner] = None,
    reach: bool = True,
    motion: Optional[MotionPort] = None,
    bags: Optional[DemoRecorder] = None,
) -> Stack:
    """Compose given parts: one program executor shared by the Teacher and plan execution, its
    motions planned through ``motion`` (its scene: the world's latest detection); a new planner
    unless one is given, reach-aware (at the world's latest detection) unless ``reach`` is False;
    every demonstration recorded by ``bags`` when given."""
    programs = program_executor(io, motion)
    programs.hides = getattr(world, "hides", None)  # end each program out of the camera's way when it can
    if reach or motion is not None:
        remembering = world if isinstance(world, RememberingWorld) else RememberingWorld(world)
        world = remembering
        if motion is not None and hasattr(motion, "latest"):
            motion.latest = lambda: remembering.last  # type: ignore[attr-defined]
    if reach:
        planner = reach_aware_planner(
            planner if planner is not None else task_planner(),
            io,
            library,
            remembering.landmarks,
            programs.approach,
            getattr(motion, "collides", None),
        )
    return Stack(
        library,
        io,
        world,
        planner if planner is not None else task_planner(),
        programs,
        Teacher(library, io, world, programs, bags),
        motion,
    )


def ros_stack(
    library: Union[Library, Any, str, Path],
    *,
    world: Optional[WorldSource] = None,
    detect: Optional[Detect] = None,
    enable: bool = True,
    detect_timeout: float = DETECT_TIMEOUT,
    io: Optional[RobotIO] = None,
    planner: Optional[TaskPlanner] = None,
    reach: bool = True,
    motion: bool = True,
    record: bool = True,
) -> Stack:
    """The product on ROS: :class:`~iropro_baxter.robot.io.RosRobotIO` (enabled), collision-checked
    motion (:func:`motion_service`; ``motion=False``: unchecked, for tests of the old paths only),
    perception behind a clear-view move (or the injected ``world``; ``detect`` replaces only the
    perception call), a planner. ``library`` is a path or a library object (e.g. the GUI's
    per-thread proxy). Every demonstration is recorded to a rosbag beside the library
    (:class:`~iropro_baxter.robot.demo_bag.BagRecorder`; ``record=False``: not). Needs
    ``rospy.init_node`` first."""
    lib = open_library(library) if isinstance(library, (str, Path)) else library
    io = io if io is not None else ros_robot_io(enable)
    port: Optional[MotionPort] = None
    if motion:
        io, port = motion_service(io)
    world = world if world is not None else perception_world(io, detect, detect_timeout, port)
    bags: Optional[DemoRecorder] = None
    if record:
        from .robot.demo_bag import BagRecorder

        bags = BagRecorder()
    stack = build_stack(lib, io, world, planner, reach, port, bags)
    _hold_clock_while_computing(stack)
    if planner is None:  # our own planner: its worker starts now, beside whatever comes first
        warm = getattr(stack.planner, "warm", None)
        if warm is not None:
            warm()
    return stack


def _hold_clock_while_computing(stack: Stack) -> None:
    """Under sim time, IK, motion planning and task planning run with the simulator's clock held
    (``robot/sim_lease.py`` :class:`Hold`): the world stands still while the product thinks, as
    it would if the product were infinitely fast, instead of the simulator stepping and publishing
    hundreds of times a second of wall clock for nobody. With the wall clock: nothing changes."""
    from .robot.sim_lease import hold_during

    hold_during(stack.io, "solve_ik")
    hold_during(stack.programs, "plan_with_grips", "plan_motions")  # a step's IK and motions: one hold, not dozens
    if stack.motion is not None:
        hold_during(stack.motion, "transit", "line")
    hold_during(stack.planner, "plan")


__all__ = [
    "DETECT_TIMEOUT",
    "Stack",
    "build_stack",
    "ros_stack",
    "open_library",
    "task_planner",
    "reach_aware_planner",
    "program_executor",
    "plan_executor",
    "ros_robot_io",
    "perception_world",
    "motion_service",
]
