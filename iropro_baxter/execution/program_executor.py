"""Execute a keyframe program for a binding of its landmarks to perceived landmarks.

For each pose keyframe: ``T_base_ee = T_base_landmark · T_landmark_ee`` with the landmark bound at
run time, (frames are landmarks' top faces; place poses add the held object's height, see
:func:`~iropro_baxter.core.poses.target_pose`), IK through the robot port seeded with the
demonstrated joints (so the arm takes the demonstrated configuration), then a joint move and wait
for arrival. A *grasp point* (a pose
followed by a gripper step) is approached from above and left upwards along straight lines:
iRoPro moved point to point in joint space (§D.2), which sweeps the gripper through objects near
the table.

Every target is resolved and solved *before* the arm moves, so a missing landmark or an
unreachable pose fails without a half-executed program. Errors name the keyframe and the cause.
:meth:`ProgramExecutor.stop` sets a flag checked between motions (and between straight-line
waypoints); the arm then holds where it is.

All pose maths (target, approach and retreat poses, the turns an object's symmetry allows, straight
lines, joint-space substeps) is in :mod:`iropro_baxter.core.poses`; this module is the control
flow over the :class:`~iropro_baxter.core.ports.RobotIO` port only.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Callable, Mapping, Optional

from ..core.actions.program import BASE, GripperStep, JointKeyframe, PoseKeyframe, Program, ProgramError
from ..core.errors import Cancelled as StoppedByUser
from ..core.errors import IroproExecutionError
from ..core.geometry import Pose
from ..core.moves import gripper_kind, halt_arm, resume_arm, settle_arm
from ..core.ports import RobotIO
from ..core.poses import (
    approach_pose,
    grip_candidates,
    grip_turns,
    is_vertical,
    joint_substeps,
    largest_joint_step,
    line_waypoints,
    midpoint,
    pivot_of,
    raised,
    retreat_pose,
    target_pose,
    upright,
)
from ..core.world import Landmark

APPROACH_HEIGHT = 0.10
#: Extra depths (m) a suction cup is pressed to when it does not seal at the demonstrated pose.
SUCTION_PRESS = (0.004, 0.008)
#: Approach points closer than this (m, in XY) are reached on a straight line at constant height.
LINEAR_TRANSIT = 0.45
#: ...only below this height (m in base); higher up (e.g. from neutral) a joint move is safe.
TRANSIT_MAX_Z = 0.05
#: Straight transits near the table happen at least this high (m in base, ~22 cm above the table):
#: high enough that the forearm, not only the gripper, clears objects standing nearby.
TRAVEL_Z = 0.0
#: A straight-line waypoint whose IK solution is further than this (rad, in any joint) from the
#: previous one has jumped to another arm configuration: the joint move between the two sweeps
#: the arm through the workspace (seen knocking a CUBE off a stack), so the segment is split.
MAX_JOINT_JUMP = 0.5
#: Height (m in base, ~37 cm above the table) at which a carried object changes arm configuration
#: when a straight transit cannot: above a 4-CUBE tower with room for a joint move's sag.
SAFE_Z = 0.15
#: A side grasp's gripper tilts this high (m) above its approach point, after travelling upright.
TILT_ABOVE = 0.08
#: Largest distance (m) between the waypoints of a straight-line move.
LINE_SPACING = 0.04
#: How many times a jumping segment is halved before the arm changes configuration on purpose,
#: in joint steps of at most JOINT_SUBSTEP (rad).
MAX_SPLITS = 3
JOINT_SUBSTEP = 0.1


class ExecutionError(IroproExecutionError, RuntimeError):
    """A keyframe could not be executed; ``keyframe`` is 1-based (0: before the first)."""

    def __init__(self, keyframe: int, cause: str, step: str = "") -> None:
        where = f"keyframe {keyframe}" + (f" ({step})" if step else "") if keyframe else "program"
        super().__init__(f"{where}: {cause}")
        self.keyframe, self.cause = keyframe, cause


class _Discontinuous(IroproExecutionError):
    """A straight line that needs another arm configuration part-way (raised before moving there)."""

    def __init__(self, joint: str, jump: float) -> None:
        super().__init__(f"{joint} jumps {jump:.2f} rad")


class Cancelled(ExecutionError, StoppedByUser):
    """Stopped by :meth:`ProgramExecutor.stop`; the arm holds its position. The program
    executor's form of :class:`iropro_baxter.core.errors.Cancelled` (it also carries the
    keyframe), so ``except core.errors.Cancelled`` (the GUI's job runner) catches it too."""


@dataclass(frozen=True)
class _Target:
    pose: Pose
    joints: dict[str, float]
    above: Optional[tuple[Pose, dict[str, float]]]  # approach point of a grasp point


class ProgramExecutor:
    """Runs programs on one :class:`RobotIO`; one program at a time."""

    def __init__(
        self, io: RobotIO, approach: float = APPROACH_HEIGHT, linear_steps: int = 5, timeout: float = 15.0
    ) -> None:
        self.io, self.approach, self.linear_steps, self.timeout = io, approach, linear_steps, timeout
        self._stop = threading.Event()

    def stop(self) -> None:
        """Request cancellation: an IO that can ``halt`` holds the arm at once, even mid-move (the
        SDK client's halt); otherwise it takes effect at the next motion boundary."""
        self._stop.set()
        arm = getattr(self, "_arm", None)
        if arm is not None:
            halt_arm(self.io, arm)

    # ---------------------------------------------------------------- planning
    def resolve(
        self, program: Program, landmarks: Mapping[str, Landmark], binding: Optional[Mapping[str, str]] = None
    ) -> dict[str, Landmark]:
        """Program reference → landmark; ``binding`` maps references (parameters) to landmark names."""
        binding = binding or {}
        out: dict[str, Landmark] = {}
        for i, s in enumerate(program.steps):
            if not isinstance(s, PoseKeyframe) or s.reference == BASE or s.reference in out:
                continue
            name = binding.get(s.reference, s.reference)
            lm = landmarks.get(name)
            if lm is None:
                raise ExecutionError(
                    i + 1,
                    f"landmark missing: {s.reference!r} is bound to {name!r}, which is "
                    f"not in the scene (seen: {sorted(landmarks) or 'nothing'}); detect the "
                    "scene again or bind another landmark",
                    s.describe(),
                )
            out[s.reference] = lm
        return out

    def plan(self, program: Program, frames: Mapping[str, Landmark]) -> dict[int, _Target]:
        """IK for every pose keyframe (and its approach point), seeded with the demonstrated joints."""
        targets: dict[int, _Target] = {}
        steps = program.steps
        reference = self.io.joint_angles(program.arm)  # the wrist turns as little as it can from here
        for i, s in enumerate(steps):
            if not isinstance(s, PoseKeyframe):
                continue
            try:
                pose = target_pose(steps, i, frames)
            except ProgramError as e:
                raise ExecutionError(i + 1, f"landmark missing: {e}", s.describe()) from None
            best = self._solve_pose(
                program.arm,
                pose,
                s.seed or None,
                reference,
                grip_turns(steps, i, frames),
                pivot_of(s.reference, frames),
            )
            if best is None:
                raise ExecutionError(
                    i + 1,
                    f"no IK solution: the {program.arm} arm cannot reach "
                    f"{tuple(round(c, 3) for c in pose[0])}; move the object closer to the "
                    "robot or teach the pose again",
                    s.describe(),
                )
            pose, sol = best
            reference = sol
            above = None
            grasp_point = i + 1 < len(steps) and isinstance(steps[i + 1], GripperStep)
            if grasp_point and s.reference != BASE and self.approach > 0:
                # a grasp is approached along the tool axis (from the side for a side grasp), a
                # release from above (the held object comes down onto its support)
                up = approach_pose(pose, self.approach, closes=steps[i + 1].close)  # type: ignore[union-attr]
                usol = self.io.solve_ik(program.arm, up, sol)
                if usol is None:
                    raise ExecutionError(
                        i + 1,
                        f"no IK solution for the approach point {self.approach:.2f} m above "
                        f"{tuple(round(c, 3) for c in pose[0])}",
                        s.describe(),
                    )
                above = (up, usol)
            targets[i] = _Target(pose, sol, above)
        return targets

    def _solve_pose(
        self,
        arm: str,
        pose: Pose,
        seed: Optional[Mapping[str, float]],
        reference: Mapping[str, float],
        turns: tuple[float, ...],
        pivot: tuple[float, float],
    ) -> Optional[tuple[Pose, dict[str, float]]]:
        """IK for ``pose`` turned about the vertical through ``pivot`` by each of ``turns``, keeping
        the solution that moves the joints least from ``reference``.

        The turns are the symmetries of the object gripped (see :func:`~iropro_baxter.core.poses.grip_turns`): a CUBE gripped
        from any of its four sides, a box or ROOF from either of two, is gripped the same way.
        Without this choice a perceived yaw near ±90° from the demonstration makes the wrist turn
        most of a revolution (past its limit it unwinds the long way round, sweeping the arm
        through the scene), and a side grasp would have to come from wherever the CUBE's frame
        happens to point.
        """
        best: Optional[tuple[float, Pose, dict[str, float]]] = None
        for c in grip_candidates(pose, turns, pivot):  # a side grasp: only from the robot's side, as shown
            sol = self.io.solve_ik(arm, c, seed)
            if sol is None and seed:  # far from the demonstration: the shown elbow pose may not fit
                sol = self.io.solve_ik(arm, c, None)
            if sol is None:
                continue
            cost = largest_joint_step(reference, sol)[1]
            if best is None or cost < best[0] - 1e-6:
                best = (cost, c, sol)
        return None if best is None else (best[1], best[2])

    # --------------------------------------------------------------- execution
    def run(
        self,
        program: Program,
        landmarks: Mapping[str, Landmark],
        binding: Optional[Mapping[str, str]] = None,
        on_step: Optional[Callable[[int, str], None]] = None,
    ) -> None:
        """Execute ``program``; raises :class:`ExecutionError` (or :class:`Cancelled`)."""
        self._stop.clear()
        self._arm = program.arm
        resume_arm(self.io, program.arm)  # a previous stop halted this arm
        self._holding = False  # a held object is carried on straight lines, high (see _transit)
        program.validate()
        targets = self.plan(program, self.resolve(program, landmarks, binding))
        arm = program.arm
        retreat: Optional[tuple[int, Pose, dict[str, float]]] = None  # leave a grasp point upwards
        for i, s in enumerate(program.steps):
            k = i + 1
            self._check(arm, k)
            if on_step:
                on_step(k, s.describe())
            if not isinstance(s, GripperStep) and retreat is not None:
                self._retreat(arm, retreat)
                retreat = None
            if isinstance(s, PoseKeyframe):
                t = targets[i]
                if t.above is not None:
                    self._transit(arm, k, s.describe(), t.above)
                    # from the joints the arm arrived with: the planned solution at the approach
                    # point may be another configuration, and the first waypoint then swept the
                    # arm (and a carried pile) 8 cm aside with no jump detected
                    self._linear(arm, k, s.describe(), t.above[0], t.pose, self.io.joint_angles(arm))
                    retreat = (k, t.pose, self.io.joint_angles(arm))
                else:
                    self._move(arm, k, s.describe(), t.joints, threshold=0.005)
            elif isinstance(s, JointKeyframe):
                self._move(arm, k, s.describe(), dict(s.joints), threshold=0.005)
            elif isinstance(s, GripperStep):
                if i > 0 and isinstance(program.steps[i - 1], PoseKeyframe):
                    settle_arm(self.io, arm)  # grasp or let go where the arm is, not a few mm into its swing
                holding = self.io.gripper(arm, s.close)
                self._holding = bool(s.close and holding)
                if s.close and not holding and retreat is not None:
                    holding = self._press_for_suction(arm, k, retreat)
                    self._holding = holding
                if s.close and not holding:
                    raise ExecutionError(
                        k,
                        "the gripper missed: nothing is held after closing (is the object "
                        "where perception saw it, and does this gripper suit it?)",
                        s.describe(),
                    )
        if retreat is not None:
            self._retreat(arm, retreat)
        if targets:  # poses were visited: a side grasp may have left the gripper tilted
            self._upright_again(arm, len(program.steps))

    def _press_for_suction(self, arm: str, k: int, retreat: tuple[int, Pose, dict[str, float]]) -> bool:
        """A suction cup that did not seal is pressed down a few millimetres and tried again.

        Perception's top-face height is off by a millimetre or two; a person demonstrating would
        press the cup onto the object. A claw gains nothing from this, so only suction does it.
        """
        if gripper_kind(self.io, arm) != "suction":
            return False
        _, pose, joints = retreat
        for dz in SUCTION_PRESS:
            lower = raised(pose, -dz)
            self._linear(arm, k, "press the suction cup", self.io.endpoint_pose(arm), lower, joints)
            if self.io.gripper(arm, True):
                return True
        return False

    def _check(self, arm: str, k: int) -> None:
        if self._stop.is_set():
            self.io.hold(arm)
            raise Cancelled(k, "stopped by the user; the arm holds its position")

    def _move(self, arm: str, k: int, what: str, joints: Mapping[str, float], threshold: float = 0.01) -> None:
        try:
            self.io.move_joints(arm, joints, self.timeout, threshold)
        except TimeoutError as e:
            if self._stop.is_set():  # halted mid-move by stop()
                raise Cancelled(k, "stopped by the user; the arm holds its position") from None
            if getattr(e, "robot_lost", False):  # the robot is gone, not slow: say just that
                raise ExecutionError(k, str(e), what) from e
            raise ExecutionError(k, f"the arm did not arrive: {e}", what) from None

    def _linear(
        self,
        arm: str,
        k: int,
        what: str,
        start: Pose,
        end: Pose,
        seed: Mapping[str, float],
        raise_on_jump: bool = False,
    ) -> None:
        """Move the endpoint along the straight line ``start`` → ``end`` in ``linear_steps``
        waypoints, each solved from the previous solution and checked for continuity; a jump that
        halving does not remove is crossed in small joint steps, or (``raise_on_jump``) raises
        :class:`_Discontinuous` before any move towards it."""
        # at least linear_steps waypoints, and no more than LINE_SPACING apart: between two
        # waypoints the arm moves in joint space and strays from the line (a carried CUBE was
        # seen dipping 4 cm and swinging 6 cm aside on an 8 cm step)
        waypoints = line_waypoints(start, end, self.linear_steps, LINE_SPACING)
        sol = dict(seed)
        prev = start[0]
        for j, (p, q) in enumerate(waypoints, 1):
            self._check(arm, k)
            for sol in self._continuous(arm, k, what, prev, p, q, sol, 0, raise_on_jump):
                self._check(arm, k)
                self._move(arm, k, what, sol, threshold=0.004 if j == len(waypoints) else 0.012)
            prev = p

    def _continuous(
        self,
        arm: str,
        k: int,
        what: str,
        a: tuple[float, ...],
        b: tuple[float, ...],
        q: tuple[float, float, float, float],
        sol: Mapping[str, float],
        depth: int,
        raise_on_jump: bool = False,
    ) -> list[dict[str, float]]:
        """Joint targets from ``a`` to ``b`` with no joint jumping more than MAX_JOINT_JUMP between
        consecutive ones: the segment is halved up to MAX_SPLITS times, then a remaining jump is
        crossed in JOINT_SUBSTEP steps (or raises :class:`_Discontinuous`). No IK at ``b``:
        ExecutionError."""
        nxt = self.io.solve_ik(arm, (b, q), sol)  # type: ignore[arg-type]
        if nxt is None:
            raise ExecutionError(k, f"no IK solution on the straight line at {tuple(round(c, 3) for c in b)}", what)
        joint, jump = largest_joint_step(sol, nxt)
        if jump <= MAX_JOINT_JUMP:
            return [nxt]
        if depth >= MAX_SPLITS and raise_on_jump:
            raise _Discontinuous(joint, jump)
        if depth >= MAX_SPLITS:
            # The line itself needs another arm configuration here (a joint limit or the elbow):
            # change over in small synchronous joint steps, so the arm follows the straight path in
            # joint space instead of each joint racing to its target on its own.
            return joint_substeps(sol, nxt, JOINT_SUBSTEP)
        mid = midpoint(a, b)
        first = self._continuous(arm, k, what, a, mid, q, sol, depth + 1, raise_on_jump)
        return first + self._continuous(arm, k, what, mid, b, q, first[-1], depth + 1, raise_on_jump)

    def _transit(self, arm: str, k: int, what: str, above: tuple[Pose, dict[str, float]]) -> None:
        """Transit to an approach point without sweeping through objects.

        Empty gripper: across at the current height when that is higher, then straight down (a
        joint move from high up straight to a low point can sweep the forearm through objects).
        Holding an object: a joint move between two poses near the table can dip and shove what
        stands nearby with the held object, so rise to >= TRAVEL_Z, go across on a straight line
        when the target is near, and descend on a straight line.
        """
        (ax, ay, az), q = above[0]
        here, q_here = self.io.endpoint_pose(arm)
        cx, cy, cz = here
        if not self._holding:  # empty gripper: across at the current height if higher, then down
            self._across_then_down(arm, k, what, above, cz)
            return
        top = max(cz, az, TRAVEL_Z)
        seed = self.io.joint_angles(arm)
        if cz < top - 0.005:
            self._linear(arm, k, what, ((cx, cy, cz), q_here), ((cx, cy, top), q_here), seed)
            seed = self.io.joint_angles(arm)
        if math.hypot(ax - cx, ay - cy) < LINEAR_TRANSIT and top < TRANSIT_MAX_Z:
            try:
                self._linear(arm, k, what, ((cx, cy, top), q_here), ((ax, ay, top), q), seed, raise_on_jump=True)
            except _Discontinuous:
                # The straight line needs another arm configuration on the way (the elbow or a
                # joint limit): change it high above everything instead of next to the objects.
                (hx, hy, hz), hq = self.io.endpoint_pose(arm)
                self._linear(arm, k, what, ((hx, hy, hz), hq), ((hx, hy, SAFE_Z), hq), self.io.joint_angles(arm))
                self._across_then_down(arm, k, what, above, SAFE_Z)
                return
            if top > az + 0.005:
                self._linear(arm, k, what, ((ax, ay, top), q), above[0], self.io.joint_angles(arm))
            return
        self._across_then_down(arm, k, what, above, top)

    def _across_then_down(
        self, arm: str, k: int, what: str, above: tuple[Pose, dict[str, float]], height: float
    ) -> None:
        """Joint move to above the approach point at ``height``, then straight down to it; a plain
        joint move to the approach point when it is not lower than ``height`` or IK fails there."""
        (ax, ay, az), q = above[0]
        if height > az + 0.02:
            # A tilted gripper (side grasp) travels pointing down and tilts above its target: a
            # joint move straight into a tilted posture swings the elbow low through the scene.
            tilted = not is_vertical(q)
            travel = upright(q) if tilted else q
            high = ((ax, ay, height), travel)
            sol = self.io.solve_ik(arm, high, above[1])
            if sol is not None:
                self._move(arm, k, what, sol)
                if tilted:  # down upright, tilt a little above the approach point
                    tilt_z = min(height, az + TILT_ABOVE)
                    self._linear(arm, k, what, high, ((ax, ay, tilt_z), travel), sol)
                    high = ((ax, ay, tilt_z), q)
                    self._linear(arm, k, what, ((ax, ay, tilt_z), travel), high, self.io.joint_angles(arm))
                    sol = self.io.joint_angles(arm)
                self._linear(arm, k, what, high, above[0], sol)
                return
        self._move(arm, k, what, above[1])

    def _upright_again(self, arm: str, k: int) -> None:
        """After a side grasp's last retreat: rise to travel height, then turn the gripper back to
        pointing down, so the next joint move (e.g. out of the camera's view) starts upright."""
        (x, y, z), q = self.io.endpoint_pose(arm)
        if is_vertical(q):
            return
        # rise first, then turn: turning on the way up swung the fingers back into the pile just
        # put down (the wrist turns between waypoints and the fingertips leave the line by cm)
        high = max(z, TRAVEL_Z) + 0.05
        self._linear(arm, k, "rise", ((x, y, z), q), ((x, y, high), q), self.io.joint_angles(arm))
        self._linear(
            arm, k, "turn the gripper down", ((x, y, high), q), ((x, y, high), upright(q)), self.io.joint_angles(arm)
        )

    def _retreat(self, arm: str, retreat: tuple[int, Pose, dict[str, float]]) -> None:
        """Leave a grasp point: straight up with the object, back along the tool axis without."""
        k, pose, joints = retreat
        away = retreat_pose(pose, self.approach, holding=self._holding)
        self._linear(arm, k, "retreat", pose, away, joints)
