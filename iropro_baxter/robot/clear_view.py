"""Keep the arms out of the Kinect's way before a detection, only when they are in the way.

Why: the camera sees the robot's own arm as well as the objects. The perception node removes
the arms' own points (its self-filter, :mod:`iropro_baxter.core.perception.self_filter`), so an
arm may stay where it is, unless it hides what the detection must see or lies against it
(:mod:`iropro_baxter.core.perception.occlusion` states the rule: a marked position or an object
of the previous or the current detection). Such an arm is moved to its neutral pose (outside
the table crop), safely: a planned, collision-checked joint motion through the motion port, and
the detection is made again. When the arm cannot start from where it is (its gripper still
touches what it just let go), it first leaves that contact along a checked straight line: up
10 cm, else back along a tilted tool or back a little and up (as a retreat leaves a grasp
point), then goes. An arm that holds something is always moved (the self-filter knows the
arm, not what it carries). Without a view of the arms (kinematic fakes, no camera TF) every arm
over the table is moved, as iRoPro's "sense steps" did.
"""

from __future__ import annotations

from typing import Callable, Collection, Iterable, Mapping, Optional, Sequence

import rospy

from ..core.baxter import ARM_SUFFIXES, NEUTRAL, SIDES, joint_limits
from ..core.errors import IroproError
from ..core.moves import leave_contact, resume_arm, retreat_paths, teleop_to
from ..core.perception.occlusion import ArmView, Occlusion
from ..core.ports import MotionPort, RobotIO
from ..core.world import Landmark, Perceived
from .sim_lease import held

#: Region above the table in which an arm endpoint hides objects from the camera (base frame, m).
TABLE_REGION = ((0.25, 1.2), (-0.7, 0.7), (-0.4, 0.35))
LIFT = 0.10
#: rad: how close to neutral the arm must come (it only has to be out of the camera's view).
NEAR_NEUTRAL = 0.02
#: rad: a joint that changed more than this between two detections means the arm was used.
MOVED = 0.01
#: How an arm that hides or touches a landmark first swings aside before it is parked at neutral:
#: its shoulder yaw (``s0``) turned by k × SWING_STEP rad, k = 1..SWING_STEPS, outwards first,
#: the rest of the arm as it is (so the swing is a short, predictable joint move, with no IK
#: branch to jump). Measured (tests/motion/test_swing_aside.py): 0.1-0.2 rad clears the claw 10 cm above
#: posC or posB, a 0.45-0.7 s move where neutral is 2.7-3.2 s away.
SWING_STEP = 0.1
SWING_STEPS = 8
#: rad: how close to the swing's goal the arm must come (the rule is asked again at its joints).
NEAR_SWING = 0.01


def arm_over_table(position: tuple[float, float, float]) -> bool:
    """Whether an endpoint at ``position`` (base) is above the table, in the camera's view."""
    return all(lo <= c <= hi for c, (lo, hi) in zip(position, TABLE_REGION))


def _neutral(arm: str) -> dict[str, float]:
    return {f"{arm}_{j}": v for j, v in zip(ARM_SUFFIXES, NEUTRAL)}


def clear_view(io: RobotIO, arms: tuple[str, ...] = SIDES, motion: Optional[MotionPort] = None) -> list[str]:
    """Move every arm that is over the table to neutral; returns the arms moved. With ``motion``
    the move is planned and checked first (a blocked one raises its error naming the obstacle,
    before moving); without (kinematic fakes) it is a lift and a joint move, unchecked."""
    moved = []
    for arm in arms:
        pos, _ = io.endpoint_pose(arm)
        if arm_over_table((pos[0], pos[1], pos[2])):
            park(io, arm, motion)
            moved.append(arm)
    return moved


def park(io: RobotIO, arm: str, motion: Optional[MotionPort] = None) -> None:
    """Move ``arm`` to its neutral pose, out of the camera's view (see :func:`clear_view`)."""
    pos, quat = io.endpoint_pose(arm)
    resume_arm(io, arm)  # a detection the user asked for after a STOP may move the arm again
    if motion is None:
        try:
            teleop_to(io, arm, (pos[0], pos[1], pos[2] + LIFT), quat, linear_steps=3)
        except Exception:
            pass  # no straight way up (e.g. at the top of the workspace): go to neutral directly
        io.move_joints(arm, _neutral(arm), 15.0, NEAR_NEUTRAL)
    else:
        _planned_to_neutral(io, motion, arm, (pos[0], pos[1], pos[2] + LIFT), quat)


def _planned_to_neutral(
    io: RobotIO, motion: MotionPort, arm: str, up: tuple[float, float, float], quat: tuple[float, ...]
) -> None:
    label = "the neutral pose (out of the camera's view)"
    try:
        plan = motion.transit(arm, io.joint_angles(arm), _neutral(arm), motion.scene(), label=label)
    except IroproError as blocked:
        # leave a contact first: straight up, else as a retreat leaves a grasp point (back along a
        # tilted tool, back a little and up); the transit's error when there is no way out
        here = io.endpoint_pose(arm)
        if not leave_contact(io, motion, arm, [[(up, quat)], *retreat_paths(here, LIFT, holding=False)]):
            raise blocked
        plan = motion.transit(arm, io.joint_angles(arm), _neutral(arm), motion.scene(), label=label)
    io.follow_trajectory(arm, plan, 15.0, NEAR_NEUTRAL)


class ClearViewWorld:
    """A world source that moves an arm out of the camera's way before a detection when it must.

    ``view`` gives the camera's position and the arms' model (called once, at the first
    detection; None, or a view that cannot be had, parks every arm over the table before every
    detection, as before the self-filter). With a view, a detection is made with the arms where
    they are; an arm that holds something, or occludes a landmark that matters
    (:meth:`ArmView.occlusions` over the marked positions and the objects of the previous and of
    this detection), is parked (:func:`park`, through ``motion`` when given) and the detection
    repeated. An arm that already occludes one of the previous detection's landmarks is parked
    before the first detection, which saves a perception call. An arm that only hides or touches landmarks first
    swings aside at the shoulder (:data:`SWING_STEP`), checked by the same rule before it moves:
    a fraction of the way to neutral. One that is still in the way after the detection is parked.

    Two arms: an arm left over the table may be in the other arm's way (the suction arm above
    posB blocked the claw's path to posA in Table I task 5), and which arm moves next is not
    known here. So an arm stays over the table only while the other one has not moved since this
    world's first detection (a demonstration or a plan step with the other arm moves it); once
    both arms work, every arm over the table is parked as before. ``parked`` holds the last
    detection's reasons (tests, logs).
    """

    def __init__(
        self,
        io: RobotIO,
        detect: Callable[[], Perceived],
        motion: Optional[MotionPort] = None,
        view: Optional[Callable[[], ArmView]] = None,
    ) -> None:
        self.io, self._detect, self.motion = io, detect, motion
        self._view_of, self._view = view, None  # type: Optional[Callable[[], ArmView]], Optional[ArmView]
        self._last: Optional[Perceived] = None
        self.parked: list[Occlusion | str] = []
        self._joints: dict[str, dict[str, float]] = {}  # both arms after the last detection
        self.used: set[str] = set()  # arms that moved between two detections

    def view(self) -> Optional[ArmView]:
        """The arm view, fetched once (None: park every arm over the table)."""
        if self._view is None and self._view_of is not None:
            try:
                self._view = self._view_of()
            except Exception as e:  # no camera TF, no robot model: the old, always-safe way
                rospy.logwarn(f"clear view: parking every arm over the table before every detection ({e})")
                self._view_of = None
        return self._view

    def detect(self) -> Perceived:
        view = self.view()
        if view is None:
            self.parked = [f"{a} arm over the table" for a in clear_view(self.io, motion=self.motion)]
            return self._remember(self._detect())
        self.parked = []
        self._note_moves()
        before = list(self._last.landmarks.values()) if self._last is not None else []
        first = self._in_the_way(view, before, ())
        neutral = self._park(first, view, before, swing=True) if first else set()
        p = self._detect()
        lms = [*before, *p.landmarks.values()]
        again = self._in_the_way(view, lms, neutral)  # an arm that swung aside is asked again
        if not again:
            return self._remember(p)
        self._park(again, view, lms, swing=not first)  # swung and still in the way: neutral
        return self._remember(self._detect())

    __call__ = detect

    def will_move(self, arm: str) -> bool:
        """``arm`` is about to be used (a demonstration or a plan step with it): from now on it
        counts as working, so the next detection parks the other arm if it is over the table,
        where it may be in this arm's way (h9: the suction arm left above posM blocked the
        claw's demonstration onto it). True when that will happen: the other arm is over the
        table now, so a detection kept from before must not be reused."""
        self.used.add(arm)
        if self.view() is None:
            return False
        for other in (a for a in SIDES if a != arm):
            pos, _ = self.io.endpoint_pose(other)
            if arm_over_table((pos[0], pos[1], pos[2])):
                return True
        return False

    def hides(self, arm: str, joints: Mapping[str, float], landmarks: Sequence[Landmark]) -> bool:
        """Whether ``arm`` at ``joints`` would hide or touch one of ``landmarks`` (the rule a
        detection moves an arm by; False without a view of the arms): what a program executor
        asks to end its program out of the camera's way
        (:mod:`iropro_baxter.execution.view_end`)."""
        view = self.view()
        return view is not None and bool(view.occlusions(joints, landmarks, arms=(arm,)))

    def _remember(self, p: Perceived) -> Perceived:
        self._last = p
        self._joints = {arm: dict(self.io.joint_angles(arm)) for arm in SIDES}  # after any park of ours
        return p

    def _note_moves(self) -> None:
        """Add the arms that moved since the last detection (more than :data:`MOVED` rad) to ``used``."""
        for arm, before in self._joints.items():
            now = self.io.joint_angles(arm)
            if any(abs(float(now.get(n, v)) - v) > MOVED for n, v in before.items()):
                self.used.add(arm)

    @held  # the occlusion rule is pure computation: the world stands still meanwhile
    def _in_the_way(
        self, view: ArmView, landmarks: Iterable[Landmark], parked: Collection[str]
    ) -> list[Occlusion | str]:
        """Why each arm not ``parked`` already must move (it holds something, or its first occlusion)."""
        lms = list(landmarks)
        scene = self.motion.scene() if self.motion is not None else None
        held = scene.held_by if scene is not None else None
        why: list[Occlusion | str] = []
        for arm in (a for a in SIDES if a not in parked):
            if held is not None and held(arm):
                why.append(f"the {arm} arm holds {', '.join(a.box.name for a in held(arm))}")
                continue
            others = sorted(self.used - {arm})
            pos, _ = self.io.endpoint_pose(arm)
            if others and arm_over_table((pos[0], pos[1], pos[2])):
                why.append(f"the {arm} arm is over the table and the {others[0]} arm works too (it may need the space)")
                continue
            if lms:
                why += view.occlusions(self.io.joint_angles(arm), lms, arms=(arm,))[:1]
        return why

    def _park(self, why: list[Occlusion | str], view: ArmView, landmarks: list[Landmark], swing: bool) -> set[str]:
        """Move each arm of ``why`` out of the way: an arm that only hides or touches landmarks
        swings aside when it can (``swing``; :meth:`_swing_aside`), any other is parked at
        neutral. Returns the arms parked at neutral."""
        neutral: set[str] = set()
        for arm in [a for a in SIDES if any(_arm_of(w) == a for w in why)]:
            reasons = [w for w in why if _arm_of(w) == arm]
            text = "; ".join(str(w) for w in reasons)
            if swing and all(isinstance(w, Occlusion) for w in reasons) and self._swing_aside(arm, view, landmarks):
                rospy.loginfo(f"clear view: the {arm} arm swung aside ({text})")
                continue
            rospy.loginfo(f"clear view: parking the {arm} arm ({text})")
            park(self.io, arm, self.motion)
            neutral.add(arm)
        self.parked += why
        return neutral

    def _swing_aside(self, arm: str, view: ArmView, landmarks: list[Landmark]) -> bool:
        """Turn ``arm``'s shoulder yaw by the smallest swing (see :data:`SWING_STEP`) at which the
        rule finds it occludes none of ``landmarks`` and a checked transit gets there from here.
        False (nothing moved) when none does, or without a motion port (fakes park as before)."""
        if self.motion is None or not landmarks:
            return False
        here = self.io.joint_angles(arm)
        s0 = f"{arm}_s0"
        lo, hi = joint_limits(s0)[:2]
        outwards = 1.0 if arm == "left" else -1.0  # the left arm's own side is +y
        scene = self.motion.scene()
        for k in range(1, SWING_STEPS + 1):
            for sign in (outwards, -outwards):
                goal = {**here, s0: here[s0] + sign * k * SWING_STEP}
                if not lo <= goal[s0] <= hi or view.occlusions(goal, landmarks, arms=(arm,)):
                    continue
                try:
                    plan = self.motion.transit(arm, here, goal, scene, label="a pose out of the camera's view")
                except IroproError:
                    continue  # blocked that way (or the gripper still touches what it let go)
                resume_arm(self.io, arm)
                self.io.follow_trajectory(arm, plan, 15.0, NEAR_SWING)
                return True
        return False


def _arm_of(why: Occlusion | str) -> str:
    return why.arm if isinstance(why, Occlusion) else why.split()[1]
