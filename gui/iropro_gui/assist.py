"""Assisted teaching in the GUI (no viser import): pick a landmark, then "move above it", "go down
to grasp height", "place on it", nudge by 1 cm or turn by a quarter about the vertical.

Why: dragging a gizmo onto a 4 cm object took a first-time user tens of minutes (issue 16). The
poses come from :mod:`iropro_baxter.teaching.targets`; here each move tries the candidate poses
with IK (the first the arm reaches wins, e.g. another heading for a suction cup) and moves through
the same collision-checked teleoperation as the gizmo
(:func:`~iropro_baxter.core.moves.teleop_to` with the stack's motion port). Every failure becomes
the demonstration area's message, in words, at once (the controller's guard). Robot work: call
from a job.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Mapping, Optional, Sequence

from iropro_baxter.core.geometry import Pose
from iropro_baxter.core.world import Landmark
from iropro_baxter.teaching import targets as T
from iropro_baxter.teaching.review import type_word

from .controller import Topic

if TYPE_CHECKING:
    from .controller import Controller

#: The gripper each arm carries when the robot does not say (iRoPro's Baxter; GuiConfig's defaults).
DEFAULT_KIND = {"left": "electric", "right": "suction"}
#: The assisted moves, as the buttons name them.
ABOVE, DOWN, PLACE = "Move above it", "Go down to grasp height", "Place on it"


def label(lm: Landmark) -> str:
    """A landmark as the target dropdown shows it: ``base1 (BASE)``, ``posM (position)``."""
    return f"{lm.name} ({type_word(lm.type)})"


def pick(origin: Sequence[float], direction: Sequence[float], landmarks: Mapping[str, Landmark]) -> Optional[str]:
    """The landmark a click's ray hits first (its axis-aligned box in the table plane, yaw
    ignored; flat marks are given 1 cm of height so they can be hit), or None."""
    best: tuple[float, str] | None = None
    for lm in landmarks.values():
        half = [max(d, 0.01) / 2 for d in lm.dims]
        t0, t1 = 0.0, math.inf
        for o, d, c, h in zip(origin, direction, lm.position, half):
            if abs(d) < 1e-12:
                if abs(o - c) > h:
                    break
                continue
            a, b = (c - h - o) / d, (c + h - o) / d
            t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
        else:
            if t0 <= t1 and (best is None or t0 < best[0]):
                best = (t0, lm.name)
    return best[1] if best else None


class Assist:
    """The assisted moves of the demonstration in progress."""

    def __init__(self, ctl: Controller) -> None:
        self.ctl = ctl
        self.target: Optional[str] = None

    # ------------------------------------------------------------ state (quick)
    def landmarks(self) -> dict[str, Landmark]:
        demo = self.ctl.teacher.demo
        if demo is not None:
            return dict(demo.before.landmarks)
        return dict(self.ctl.detected.landmarks) if self.ctl.detected is not None else {}

    def choices(self) -> list[str]:
        """Objects first (what a user picks up), then positions; names as the panels use them."""
        lms = self.landmarks()
        return [label(lm) for lm in sorted(lms.values(), key=lambda l: (l.type == "position", l.name))]

    def choose(self, text: str) -> Optional[str]:
        """Set the target from a dropdown label or a name; returns the name (None: not a landmark)."""
        name = text.split(" (", 1)[0]
        self.target = name if name in self.landmarks() else None
        return self.target

    @property
    def arm(self) -> str:
        return self.ctl.actions_ed.arm

    def kind(self) -> str:
        from iropro_baxter.core.moves import gripper_kind

        return gripper_kind(self.ctl.teacher.io, self.arm) or DEFAULT_KIND[self.arm]

    def held(self) -> Optional[T.Held]:
        demo = self.ctl.teacher.demo
        return T.held_now(demo.recorder.program.steps, demo.before.landmarks) if demo else None

    def where(self, point: Optional[Sequence[float]] = None) -> str:
        """The live distance to the nearest landmark, in words (the gripper's, or the carried object's)."""
        if self.ctl.teacher.demo is None:
            return ""
        try:
            p = point if point is not None else self.ctl.teacher.io.endpoint_pose(self.arm)[0]
        except Exception:  # no robot: nothing to say here (the move itself reports its error)
            return ""
        return T.where_in_words(p, self.landmarks(), self.held())

    # ------------------------------------------------------------ moves (jobs)
    def go(self, what: str, target: Optional[str] = None) -> bool:
        """One of the assisted moves (ABOVE, DOWN, PLACE) to ``target`` (default: the chosen one)."""
        name = target or self.target
        with self.ctl.guard("demo", locked=False):
            lm = self._landmark(name)
            here = self.ctl.teacher.io.endpoint_pose(self.arm)
            held = self.held()
            if what == ABOVE:
                cands, steps, said = T.above_targets(lm, self.kind(), here[1], held), 0, f"above {label(lm)}"
            elif what == DOWN:
                if held is not None:
                    raise T.TargetError(
                        f"the gripper holds {held.name}: choose where to put it and press '{PLACE}', "
                        "or open the gripper first"
                    )
                cands, steps, said = T.grasp_targets(lm, self.kind(), here[1]), 3, f"at {label(lm)}'s grasp height"
            elif what == PLACE:
                cands, steps, said = T.place_targets(lm, self.kind(), here[1], held), 3, f"to put it on {label(lm)}"
            else:
                raise T.TargetError(f"unknown move {what!r}; use {ABOVE!r}, {DOWN!r} or {PLACE!r}")
            self._move(cands, steps, f"the gripper {said}")
            return True
        self.ctl.emit(Topic.DEMO)
        return False

    def nudge(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0, turn: float = 0.0) -> bool:
        """Move by a nudge along the table's axes, or turn about the vertical (the ± buttons)."""
        with self.ctl.guard("demo", locked=False):
            self._need_demo()
            here = self.ctl.teacher.io.endpoint_pose(self.arm)
            pose = T.turned(here, turn) if turn else T.nudged(here, dx, dy, dz)
            what = f"turning the gripper {math.degrees(turn):+.0f}°" if turn else "the nudge"
            self._move([pose], 0 if turn else 1, what)
            return True
        self.ctl.emit(Topic.DEMO)
        return False

    def point_down(self) -> bool:
        """'Point the gripper straight down' where it is: the first heading the arm reaches."""
        with self.ctl.guard("demo", locked=False):
            self._need_demo()
            here = self.ctl.teacher.io.endpoint_pose(self.arm)
            pose = self._move(
                T.down_targets(here), 0, "pointing the gripper down", "move it over the table with the gizmo first"
            )
            d = math.dist(pose[0], here[0])
            if d > 0.005:
                self.ctl.say(
                    "demo", f"The gripper points down {T.cm(d)} nearer the table: it cannot point down where it was."
                )
            return True
        self.ctl.emit(Topic.DEMO)
        return False

    def to_pose(self, pose: Pose, linear_steps: int, what: str) -> bool:
        """Move to one pose (the gizmo's release, redo from the last pose)."""
        with self.ctl.guard("demo", locked=False):
            self._need_demo()
            self._move([pose], linear_steps, what)
            return True
        self.ctl.emit(Topic.DEMO)
        return False

    # ------------------------------------------------------------ helpers
    def _need_demo(self) -> None:
        if self.ctl.teacher.demo is None:
            raise T.TargetError("press 'Start demonstration' first")

    def _landmark(self, name: Optional[str]) -> Landmark:
        self._need_demo()
        lms = self.landmarks()
        if not name or name not in lms:
            raise T.TargetError("choose a target first (the 'Target' list, or click an object in the 3D view)")
        return lms[name]

    def _move(
        self,
        cands: Sequence[Pose],
        linear_steps: int,
        what: str,
        advice: str = "move the object nearer the robot or use the other arm",
    ) -> Pose:
        """IK on each candidate (the first one reached wins), then the checked teleoperation;
        returns the pose moved to."""
        from iropro_baxter.core.moves import resume_arm, teleop_to

        io = self.ctl.teacher.io
        seed = io.joint_angles(self.arm)
        pose = next((p for p in cands if io.solve_ik(self.arm, p, seed) is not None), None)
        if pose is None:
            (x, y, z), _ = cands[0]
            raise T.TargetError(
                f"{what}: the {self.arm} arm cannot reach ({x:.3f}, {y:.3f}, {z:.3f}) m "
                f"(tried {len(cands)} gripper pose(s) pointing down); {advice}"
            )
        resume_arm(io, self.arm)  # the user moves the arm again: an earlier STOP's halt ends here
        motion = getattr(self.ctl.teacher.executor, "motion", None)  # planned and checked (compose)
        teleop_to(io, self.arm, pose[0], pose[1], linear_steps=linear_steps, motion=motion)
        self.ctl.emit(Topic.DEMO)
        return pose
