"""What a gripper carries, in the planning scene: which objects a close holds, and where they are
set down again.

Why its own module: the program executor predicts the scene of a whole program before the first
move (a close at a grasp keyframe attaches the grasped landmark, the release detaches it), and
the motion service tracks what the user's grasps hold during a demonstration; both must agree on
one rule, or a motion planned in one scene is checked against another.

The rule (README "How motion works"): a close holds the landmark the grasp keyframe is relative
to when it is an object, else the object whose box (grown by :data:`GRASP_REACH`) contains the
gripper endpoint, nearest first; and everything resting on it (a side grasp of a pile's bottom
CUBE carries the pile: static friction holds it). The objects are attached at their perceived
pose relative to the gripper endpoint, so they move with it; a release detaches them where they
are then (the grasped one on the support it was put on, riders on what they stood on).

Pure: the planning scene's value type only (poses in ``base``, quaternions xyzw).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Optional, Sequence

import numpy as np

from .geometry import Pose, quat_to_matrix
from .planning_scene import Box, PlanningScene, grasp_transform

#: m the endpoint may lie outside an object's box for a close to count as holding it.
GRASP_REACH = 0.02
#: A rider's bottom is at most this far (m) from the top of what it rests on.
RIDER_GAP = 0.015
#: m (xy) from a marked position's centre within which an object on the table is on it.
ON_POSITION = 0.04


def _inside(box: Box, point: Sequence[float], grow: float) -> bool:
    local = quat_to_matrix(box.orientation).T @ (np.asarray(point, dtype=float) - np.asarray(box.center))
    return bool(np.all(np.abs(local) <= np.asarray(box.dims) / 2.0 + grow))


def _rests_on(upper: Box, lower: Box) -> bool:
    """``upper`` stands on ``lower``: its bottom at ``lower``'s top, its centre over its footprint."""
    bottom = float(upper.corners()[:, 2].min())
    if abs(bottom - lower.top_z) > RIDER_GAP:
        return False
    return _inside(lower, (upper.center[0], upper.center[1], lower.center[2]), 0.01)


def riders(scene: PlanningScene, name: str) -> list[str]:
    """Every object resting on ``name``, directly or on another rider (by the detection's ``on``
    atoms or by the boxes touching: perception may miss an ``on``)."""
    out: list[str] = []
    todo = [name]
    while todo:
        below = todo.pop()
        base = scene.objects.get(below)
        for n in sorted(scene.objects):
            if n == name or n in out:
                continue
            b = scene.objects[n]
            if b.support == below or (base is not None and _rests_on(b, base)):
                out.append(n)
                todo.append(n)
    return out


def support_of(scene: PlanningScene, name: str) -> Optional[str]:
    """What ``name`` stands on: the detection's support when it is in the scene, else the object
    under it, else ``table`` when its bottom is on the table (None: it is in the air)."""
    box = scene.objects.get(name) or (scene.attached[name].box if name in scene.attached else None)
    if box is None:
        return None
    if box.support is not None and (box.support in scene.objects or box.support in scene.positions):
        return box.support
    for n in sorted(scene.objects):
        if n != name and _rests_on(box, scene.objects[n]):
            return n
    if abs(float(box.corners()[:, 2].min()) - scene.table.top_z) <= RIDER_GAP:
        return "table"
    return None


def _support_below(scene: PlanningScene, box: Box) -> Optional[str]:
    """The object ``box`` rests on, else the marked position under it when it is on the table."""
    for n in sorted(scene.objects):
        if n != box.name and _rests_on(box, scene.objects[n]):
            return n
    if abs(float(box.corners()[:, 2].min()) - scene.table.top_z) > RIDER_GAP:
        return None
    near = [
        (float(np.hypot(m.center[0] - box.center[0], m.center[1] - box.center[1])), n)
        for n, m in scene.positions.items()
    ]
    best = min(near, default=None)
    return best[1] if best is not None and best[0] <= ON_POSITION else None


def grasped_object(
    scene: PlanningScene, ee_position: Sequence[float], reference: Optional[str] = None
) -> Optional[str]:
    """The object a close at ``ee_position`` holds: ``reference`` when it is an object of the scene,
    else the one whose grown box contains the endpoint (nearest centre), else None."""
    if reference is not None and reference in scene.objects:
        return reference
    near = [
        (float(np.linalg.norm(np.subtract(b.center, ee_position))), n)
        for n, b in scene.objects.items()
        if _inside(b, ee_position, GRASP_REACH)
    ]
    return min(near)[1] if near else None


def attach_held(scene: PlanningScene, arm: str, ee_pose: Pose, names: Sequence[str]) -> PlanningScene:
    """``names`` now move with ``arm``'s gripper, at their current pose relative to ``ee_pose``."""
    for n in names:
        b = scene.objects[n]
        scene = scene.attach(n, arm, grasp_transform(ee_pose, (b.center, b.orientation)))
    return scene


def pick_up(
    scene: PlanningScene, arm: str, ee_pose: Pose, reference: Optional[str] = None
) -> tuple[PlanningScene, list[str]]:
    """The scene after a close that holds something at ``ee_pose``, and what it holds (the grasped
    object first, then its riders; empty when nothing in the scene is there)."""
    name = grasped_object(scene, ee_pose[0], reference)
    if name is None:
        return scene, []
    names = [name] + riders(scene, name)
    return attach_held(scene, arm, ee_pose, names), names


def put_down(
    scene: PlanningScene, arm: str, ee_pose: Pose, support: Optional[str] = None
) -> tuple[PlanningScene, list[str]]:
    """The scene after ``arm`` lets go at ``ee_pose``: what it carried is an obstacle again where
    it is (the grasped object on ``support`` when that is in the scene, riders on what they stood
    on); returns the names released."""
    held = scene.held_by(arm)
    names = [a.box.name for a in held]
    known = support if support is not None and (support in scene.objects or support in scene.positions) else None
    pending = list(held)
    if known is None and held:  # where the grasped one is set down, by geometry (for messages)
        main = next((a for a in held if a.box.support not in names), held[0])
        here = replace(main.box, center=scene.attached_pose(main.box.name, ee_pose)[0])
        known = _support_below(scene, here)
    while pending:  # supports first: a rider is set down on something already in the scene
        ready = [a for a in pending if a.box.support not in {b.box.name for b in pending}] or pending[:1]
        for att in ready:
            own = att.box.support
            where = own if own in names and own in scene.objects else known
            scene = scene.detach(att.box.name, scene.attached_pose(att.box.name, ee_pose), support=where)
            pending.remove(att)
    return scene, names


__all__ = ["GRASP_REACH", "RIDER_GAP", "riders", "support_of", "grasped_object", "attach_held", "pick_up", "put_down"]
