"""What a demonstration will teach, said before it is stored: the steps in words, the objects
that moved by accident, and the inferred action as a sentence.

Why: in issue 16 a knocked ROOF became part of an action (a ROOF parameter and three positions)
and a drop off the target lost the action's main effect, with nothing said. Inference
(:mod:`iropro_baxter.core.actions.inference`) takes every change between the two detections as
intended; this module compares the detections first against what the program carried, with the
perception's noise as tolerance, so the GUI can ask "redo or accept?" instead.

Pure (no robot): landmarks and programs in, words and verdicts out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

from ..core.actions.program import BASE, GripperStep, JointKeyframe, PoseKeyframe, Step, held_reference
from ..core.actions.schema import ActionSchema
from ..core.poses import carry_anchor
from ..core.world import Landmark, Literal, Perceived, State
from .targets import cm, heading, wrap

#: m an object may seem to move between two detections of a still scene (perception noise is
#: 1-2 mm on a top, a few mm on a centre; 2 cm is far above it and far below a real move).
MOVE_TOLERANCE = 0.02
#: rad an object may seem to turn about the vertical between two detections of a still scene.
TURN_TOLERANCE = math.radians(15)


# ------------------------------------------------------------------ words


def type_word(t: str) -> str:
    """A type as the panels write it: objects in capitals (BASE), positions in lower case."""
    return "position" if t == "position" else t.upper()


def landmark_words(name: str, landmarks: Mapping[str, Landmark]) -> str:
    lm = landmarks.get(name)
    return f"{name} ({type_word(lm.type)})" if lm is not None else name


def step_words(steps: Sequence[Step], landmarks: Mapping[str, Landmark]) -> list[str]:
    """Each recorded step as the user would say it, with the landmark a pose is relative to.

    A place pose (saved while holding, relative to another landmark) is *stored* without the held
    object's height (:meth:`Program.append <iropro_baxter.core.actions.program.Program.append>`),
    so that a taller object bound at execution is put down just as high above the support. The
    words give the gripper's height as shown and say how it is kept, so the text and the stored
    number agree (issue 16 saw "4 cm lower than the Saved: message": that was this subtraction).
    """
    out: list[str] = []
    for i, s in enumerate(steps):
        if isinstance(s, PoseKeyframe):
            out.append(_pose_words(steps, i, landmarks))
        elif isinstance(s, GripperStep):
            held = held_reference(steps[: i + 1]) if s.close else held_reference(steps[:i])
            if s.close:
                out.append(f"close the gripper: pick up {held[0]}" if held else "close the gripper")
            else:
                out.append(f"open the gripper: let go of {held[0]}" if held else "open the gripper")
        elif isinstance(s, JointKeyframe):
            out.append(f"move the arm to a saved posture ({len(s.joints)} joint angles)")
        else:
            out.append(s.describe())
    return out


def _pose_words(steps: Sequence[Step], i: int, landmarks: Mapping[str, Landmark]) -> str:
    s = steps[i]
    assert isinstance(s, PoseKeyframe)
    (x, y, z), q = s.pose
    if s.reference == BASE:
        return f"relative to the robot base: gripper at ({x:.3f}, {y:.3f}, {z:.3f}) m (moves with no object)"
    what = landmark_words(s.reference, landmarks)
    side = cm(math.hypot(x, y))
    held = carry_anchor(steps, i)
    if held is not None:
        h = landmarks[held].dims[2] if held in landmarks else 0.0
        grip = next((t for t in reversed(steps[:i]) if isinstance(t, PoseKeyframe) and t.reference == held), None)
        g = float(grip.pose[0][2]) if grip is not None else 0.0
        gripper = z + h
        bottom = gripper - g - h
        return (
            f"relative to {what}: gripper {_updown(gripper)} it holding {held}, so {held}'s bottom is "
            f"{_updown(bottom)} it, "
            f"{side} off its centre (stored as {cm(z)} without {held}'s {cm(h)} height, which is added back "
            "for the object carried at execution)"
        )
    return f"relative to {what}: gripper {_updown(z)} its top, {side} off its centre"


def _updown(dz: float) -> str:
    return f"{cm(dz)} above" if dz >= -0.0005 else f"{cm(-dz)} below"


def action_sentence(schema: ActionSchema) -> str:
    """The inferred action as a sentence: "move-base: take a BASE from one position and put it on
    another position". One object changing support is said as take-and-put; anything else as the
    effects in words. Parameters beyond the move are named, so an extra one is noticed."""
    types = {p.name: p.type for p in schema.parameters}
    ons_add = [a for a in schema.add_effects if a.predicate == "on"]
    ons_del = [a for a in schema.del_effects if a.predicate == "on"]
    if len(ons_add) == 1 and len(ons_del) == 1 and ons_add[0].args[0] == ons_del[0].args[0]:
        obj, src, dst = ons_add[0].args[0], ons_del[0].args[1], ons_add[0].args[1]
        ts, td = types.get(src[1:], "?"), types.get(dst[1:], "?")
        one, other = ("one", "another") if ts == td else (_a(type_word(ts)), _a(type_word(td)))
        text = (
            f"{schema.name}: take {_a(type_word(types.get(obj[1:], '?')))} {type_word(types.get(obj[1:], '?'))} "
            f"from {one} {type_word(ts)} and put it on {other} {type_word(td)}"
        )
        extra = [p for p in schema.parameters if "?" + p.name not in (obj, src, dst)]
    else:
        effects = sorted(Literal(a).english() for a in schema.add_effects) + sorted(
            Literal(a, False).english() for a in schema.del_effects
        )
        text = f"{schema.name}: afterwards " + ("; ".join(effects) or "nothing changes")
        extra = []
    if extra:
        text += "; it also involves " + ", ".join(f"{p.name} ({type_word(p.type)})" for p in extra)
    return text


def _a(word: str) -> str:
    return "an" if word[:1].lower() in "aeiou" else "a"


# ------------------------------------------------------------------ accidental moves


@dataclass(frozen=True)
class Disturbance:
    """An object that changed without being carried: ``text`` says what happened, in words."""

    name: str
    text: str


@dataclass(frozen=True)
class Review:
    """The before/after comparison of one demonstration."""

    carried: tuple[str, ...]
    disturbed: tuple[Disturbance, ...] = ()
    #: The carried object rests on nothing after (dropped off its target), with where it is, in words.
    unsupported: tuple[str, ...] = ()
    new: tuple[str, ...] = field(default=())

    @property
    def ok(self) -> bool:
        return not self.disturbed and not self.unsupported

    def words(self) -> str:
        parts = [d.text for d in self.disturbed] + list(self.unsupported)
        return " ".join(parts)


def carried(steps: Sequence[Step], before: State) -> list[str]:
    """The objects the program picked up (the reference of the pose before each close), and what
    stood on them (moved along), in order."""
    out: list[str] = []
    for i, s in enumerate(steps):
        if isinstance(s, GripperStep) and s.close:
            held = held_reference(steps[: i + 1])
            if held is not None and held[0] not in out:
                out.append(held[0])
    grew = True
    while grew:
        grew = False
        for a in before.atoms:
            if a.predicate == "on" and a.args[1] in out and a.args[0] not in out:
                out.append(a.args[0])
                grew = True
    return out


def _turn(a: Landmark, b: Landmark) -> float:
    """Yaw change up to the object's symmetry (a square top: quarter turns, else half turns)."""
    sym = math.pi / 2 if abs(a.dims[0] - a.dims[1]) < 0.005 else math.pi
    d = abs(wrap(heading(b.orientation) - heading(a.orientation)))
    return min(d % sym, sym - d % sym)


def review(
    before: Perceived,
    after: Perceived,
    steps: Sequence[Step],
    move_tol: float = MOVE_TOLERANCE,
    turn_tol: float = TURN_TOLERANCE,
) -> Review:
    """Compare the two detections against what the program carried.

    Disturbed: an object not carried that moved more than ``move_tol`` or turned more than
    ``turn_tol``, that vanished, or a new one that appeared (perception names a knocked-over
    ROOF as a new ``unknown`` object). Unsupported: a carried object that rests on nothing after.
    """
    objs = lambda p: {n: lm for n, lm in p.landmarks.items() if lm.type != "position"}  # noqa: E731
    b, a = objs(before), objs(after)
    moved_along = carried(steps, before.state)
    out: list[Disturbance] = []
    new = sorted(n for n in a if n not in b)
    for n in sorted(b):
        if n in moved_along:
            continue
        if n not in a:
            near = min(new, key=lambda m: math.dist(a[m].position, b[n].position), default=None)
            now = f" (perception now sees {near}, {_a(type_word(a[near].type))} {type_word(a[near].type)}, near it)"
            out.append(Disturbance(n, f"{landmark_words(n, b)} is gone from where it was{now if near else ''}."))
            continue
        d = math.dist(a[n].position, b[n].position)
        t = _turn(b[n], a[n])
        if d > move_tol or t > turn_tol:
            how = f"moved {cm(d)}" + (f" and turned {math.degrees(t):.0f}°" if t > turn_tol else "")
            if d <= move_tol:
                how = f"turned {math.degrees(t):.0f}°"
            out.append(Disturbance(n, f"{landmark_words(n, b)} {how} but was not carried."))
    for n in new:
        if n not in moved_along:
            out.append(Disturbance(n, f"{landmark_words(n, a)} appeared (was something knocked over?)."))
    loose: list[str] = []
    supported = {x.args[0] for x in after.state.atoms if x.predicate == "on"}
    for n in moved_along:
        if n in a and n not in supported:
            lm = a[n]
            others = [o for o in after.landmarks.values() if o.name != n]
            near = min(others, key=lambda o: math.hypot(lm.position[0] - o.position[0], lm.position[1] - o.position[1]))
            off = math.hypot(lm.position[0] - near.position[0], lm.position[1] - near.position[1])
            loose.append(
                f"{n} is on nothing now: it landed {cm(off)} from the centre of {landmark_words(near.name, after.landmarks)}"
                f" (at most 7 cm counts as on it)."
            )
    return Review(tuple(moved_along), tuple(out), tuple(loose), tuple(new))


def ignoring(before: Perceived, after: Perceived, names: Sequence[str], keep: Sequence[str] = ()) -> Perceived:
    """``after`` with the objects ``names`` (disturbed by accident) as they were ``before``: an
    action accepted anyway is then learned from what the carried objects ``keep`` did only (no
    parameter for a knocked ROOF). Facts about what the disturbed objects stood on or carried
    are taken from ``before`` too, except those of the carried objects."""
    gone = set(names)
    touched = set(gone)
    for st in (before.state, after.state):
        touched |= {x.args[1] for x in st.atoms if x.predicate == "on" and x.args[0] in gone}
    kept = set(keep)
    new_only = {n for n in gone if n not in before.state.objects}
    atoms = {x for x in after.state.atoms if not (set(x.args) & touched) or set(x.args) & kept}
    atoms |= {
        x for x in before.state.atoms if set(x.args) & touched and not set(x.args) & kept and not set(x.args) & new_only
    }
    under = {x.args[1] for x in atoms if x.predicate == "on"}
    atoms = {x for x in atoms if not (x.predicate == "clear" and x.args[0] in under)}
    objects = {n: t for n, t in after.state.objects.items() if n not in new_only}
    landmarks = {n: lm for n, lm in after.landmarks.items() if n not in new_only}
    for n in gone - new_only:
        objects[n] = before.state.objects[n]
        landmarks[n] = before.landmarks[n]
    return Perceived(State(objects, frozenset(atoms)), landmarks, after.stamp)


__all__ = [
    "MOVE_TOLERANCE",
    "TURN_TOLERANCE",
    "Disturbance",
    "Review",
    "action_sentence",
    "carried",
    "ignoring",
    "review",
    "step_words",
    "type_word",
]
