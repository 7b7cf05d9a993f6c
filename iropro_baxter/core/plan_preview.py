"""A plan as ghost frames for the 3-D view's preview: where every object is before each step and
after it, from the plan's symbolic effects, and the path of a moved object in between.

Why from the effects: a plan is a list of action names and arguments whose meaning for the scene
is its ``on`` facts (``on obj posB`` after a move). Before the user presses Execute the preview
shows where that puts things (issue 16 item 4). When the motion layer can plan the programs (the
GUI's preview, :mod:`iropro_gui.preview`), the ghost robot's joints come from those motions;
these frames are what the ghost objects do either way, and the fallback when there are no motions.

Pure: numpy only; the frame of :mod:`iropro_baxter.core.scene_model` objects.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

from .errors import IroproInputError
from .geometry import Vec3
from .scene_model import SceneObject
from .world import State

#: m a moved object rises above the higher of its start and end on its way (the ghost's carry).
CARRY_LIFT = 0.12


class PreviewError(IroproInputError, ValueError):
    """Invalid preview input; the message names the field and the fix."""


@dataclass(frozen=True)
class GhostFrame:
    """The scene after ``step`` steps (0: before the plan): every object, those the step moved,
    and the words the preview shows ("Step 1 of 2: move-base(base1, posA, posB)")."""

    step: int
    text: str
    objects: tuple[SceneObject, ...]
    moved: tuple[str, ...] = ()

    def by_name(self) -> dict[str, SceneObject]:
        return {o.name: o for o in self.objects}


def supports(state: State) -> dict[str, str]:
    """What each object is on in ``state`` (its ``on`` facts)."""
    return {a.args[0]: a.args[1] for a in state.atoms if a.predicate == "on" and len(a.args) == 2}


def place_by_effects(objects: Sequence[SceneObject], before: State, after: State, table_z: float) -> list[SceneObject]:
    """``objects`` (as they are in ``before``) moved to what ``after`` says they are on: an object
    whose support changed, or stands on something that moved, is centred on its new support's
    top (a position: on the table at the mark); everything else stays where it is."""
    now = {o.name: o for o in objects}
    was, will = supports(before), supports(after)
    done: dict[str, SceneObject] = {}

    def resolve(name: str, seen: tuple[str, ...]) -> SceneObject:
        if name in done:
            return done[name]
        if name in seen:
            raise PreviewError(f"state: {' on '.join(seen + (name,))} is a cycle of 'on' facts; fix the plan's effects")
        o = now[name]
        s = will.get(name)
        out = o
        if s is not None and s in now:
            base = resolve(s, seen + (name,))
            if s != was.get(name) or base is not now[s]:
                if base.shape == "mark":
                    z = table_z + o.dims[2] / 2
                else:
                    z = base.center[2] + base.dims[2] / 2 + o.dims[2] / 2
                out = replace(o, center=(base.center[0], base.center[1], z), held_by=None)
        done[name] = out
        return out

    return [resolve(o.name, ()) for o in objects]


def effect_frames(
    objects: Sequence[SceneObject], states: Sequence[State], labels: Sequence[str], table_z: float
) -> list[GhostFrame]:
    """One frame per state: ``states[0]`` is the scene as drawn (``objects``), ``states[k]`` the
    state after step k, ``labels[k-1]`` that step's words."""
    if not states:
        raise PreviewError("states: give at least the initial state")
    if len(labels) != len(states) - 1:
        raise PreviewError(f"labels: {len(labels)} step labels for {len(states) - 1} steps; give one per step")
    n = len(labels)
    frames = [GhostFrame(0, f"Before the plan ({n} step{'s' * (n != 1)})", tuple(objects))]
    for k in range(1, len(states)):
        prev = frames[-1].objects
        nxt = place_by_effects(prev, states[k - 1], states[k], table_z)
        moved = tuple(a.name for a, b in zip(prev, nxt) if a.center != b.center)
        frames.append(GhostFrame(k, f"Step {k} of {n}: {labels[k - 1]}", tuple(nxt), moved))
    return frames


def carry_point(a: Vec3, b: Vec3, t: float, lift: float = CARRY_LIFT) -> Vec3:
    """Where an object carried from ``a`` to ``b`` is at ``t`` in [0, 1]: up, across, down (a
    third of the time each), so that a preview never shows it sliding through another object."""
    t = min(1.0, max(0.0, float(t)))
    top = max(a[2], b[2]) + lift
    if t < 1 / 3:
        s = t * 3
        return (a[0], a[1], a[2] + (top - a[2]) * s)
    if t < 2 / 3:
        s = (t - 1 / 3) * 3
        return (a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s, top)
    s = (t - 2 / 3) * 3
    return (b[0], b[1], top + (b[2] - top) * s)


def between(a: GhostFrame, b: GhostFrame, t: float, lift: float = CARRY_LIFT) -> list[SceneObject]:
    """The objects at ``t`` in [0, 1] from frame ``a`` to frame ``b`` (the carry of
    :func:`carry_point` for what moved)."""
    nb = b.by_name()
    out = []
    for o in a.objects:
        o2 = nb.get(o.name, o)
        out.append(o if o2.center == o.center else replace(o, center=carry_point(o.center, o2.center, t, lift)))
    return out


def frame_at(frames: Sequence[GhostFrame], step: int, t: float = 1.0) -> list[SceneObject]:
    """The objects ``t`` of the way through step ``step`` (1-based); step 0 is the start."""
    if not frames:
        raise PreviewError("frames: no frames; compute them with effect_frames")
    if step <= 0:
        return list(frames[0].objects)
    step = min(step, len(frames) - 1)
    return between(frames[step - 1], frames[step], t)
