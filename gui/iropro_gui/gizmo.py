"""The demonstration gizmo a novice can use: world axes on the gripper, arrows only, a turn about
the vertical only when asked, and a drop line from the gripper to what is below it.

Why: the old gizmo followed the gripper's own frame, which points diagonally in the world when
the gripper points down (its arrows went "down-left" and "back-right"), and its rotation rings
overlapped the arrows, so a user rotated the gripper by accident (issue 16). Here the gizmo's
frame is always the table's (x away from the robot, y to its left, z up) and carries only the
position; the gripper's orientation is kept aside (:attr:`TeachGizmo.grip_q`) and changes only
through "Turn" mode (a single ring about the vertical) or the panel's buttons.

The gizmo sits on the *measured* endpoint (``<side>_gripper``, the point the recorder saves), and
is put back there after every move, so it never drifts from the drawn gripper by what a move
did not reach.

The drop line's label moves with the gripper, so the scene's label layout does not place it: it
hangs below the line's lowest point where it covers no laid-out label, else higher up the line
(:meth:`~iropro_gui.scene_view.SceneView.label_spot`), else it is not shown (the tab says the
distance anyway).
"""

from __future__ import annotations

import math
from typing import Any, Callable, Optional, Sequence

import numpy as np

from iropro_baxter.core.geometry import Pose, turned_about_vertical, wxyz_to_xyzw
from iropro_baxter.teaching.targets import cm, heading

NAME = "/world/teleop"
SCALE = 0.18
#: The drop line's colour (orange: seen on the grey robot, the brown table and every object colour).
DROP_COLOR = (255, 140, 0)

Surface = Callable[[Sequence[float]], tuple[float, Optional[str]]]
#: What the gripper at a point carries: (its name, the z of its bottom), or None.
HeldBottom = Callable[[Sequence[float]], Optional[tuple[str, float]]]
#: Where on the drop line (bottom, top, text) its label overlaps no other label; None: nowhere.
LabelSpot = Callable[[Sequence[float], Sequence[float], str], Optional[Sequence[float]]]


class TeachGizmo:
    """One transform control in world axes plus a drop line; ``on_release(pose)`` gets the target."""

    def __init__(self, scene: Any, on_release: Callable[[Pose], None], on_drag: Callable[[Sequence[float]], None]):
        self.scene, self.on_release, self.on_drag = scene, on_release, on_drag
        self.handle = scene.add_transform_controls(
            NAME,
            scale=SCALE,
            visible=False,
            depth_test=False,
            line_width=3.0,
            disable_sliders=True,
            disable_rotations=True,
        )
        self.grip_q: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
        self.turning = False
        self.surface: Surface = lambda p: (p[2], None)
        self.held_bottom: HeldBottom = lambda p: None
        self.label_spot: LabelSpot = lambda bottom, top, text: bottom
        self._label_free = False
        self.drop = scene.add_line_segments(
            "/world/teach_drop",
            points=np.zeros((1, 2, 3), np.float32),
            colors=DROP_COLOR,
            thickness=3.0,
            thickness_units="screen",
            visible=False,
        )
        self.drop_label = scene.add_label("/world/teach_drop/label", "", visible=False, anchor="top-center")
        self.handle.on_update(self._update)

    # ------------------------------------------------------------ state
    @property
    def visible(self) -> bool:
        return bool(self.handle.visible)

    @visible.setter
    def visible(self, on: bool) -> None:
        self.handle.visible = on
        self.drop.visible = on
        self.drop_label.visible = on and self._label_free

    def set_turning(self, on: bool) -> None:
        """Turn mode: the arrows go and one ring about the vertical appears (and back)."""
        self.turning = on
        self.handle.disable_axes = on
        self.handle.disable_rotations = not on
        self.handle.active_axes = (not on, not on, True)
        self.handle.wxyz = (1.0, 0.0, 0.0, 0.0)

    def place(self, pose: Pose) -> None:
        """Put the gizmo on the gripper (world axes) and remember its orientation."""
        self.grip_q = tuple(float(c) for c in pose[1])  # type: ignore[assignment]
        self.handle.position = tuple(float(c) for c in pose[0])
        self.handle.wxyz = (1.0, 0.0, 0.0, 0.0)
        self.show_drop(pose[0])
        self.visible = True

    def target(self) -> Pose:
        """Where the user asks the gripper to go: the gizmo's position; the kept orientation,
        turned about the vertical by the ring in turn mode."""
        p = tuple(float(c) for c in self.handle.position)
        q = self.grip_q
        if self.turning:
            yaw = heading(wxyz_to_xyzw(tuple(self.handle.wxyz)))
            q = turned_about_vertical(q, yaw) if abs(yaw) > 1e-4 else q
        return p, q  # type: ignore[return-value]

    def show_drop(self, p: Sequence[float]) -> str:
        """Draw the line straight down from ``p`` to the surface below; returns its words. Holding
        something, the line starts at the carried object's bottom and says its height, as the
        tab does ("obj2 0.4 cm above posB"): the gripper's own height (3.4 cm, a claw holding a
        CUBE 2 cm below its top) beside the tab's 0.4 cm read as a contradiction."""
        z, name = self.surface(p)
        held = self.held_bottom(p)
        top = float(p[2]) if held is None else float(held[1])
        d = top - z
        self.drop.points = np.array([[[p[0], p[1], top], [p[0], p[1], z]]], np.float32)
        where = name or "the table"
        who = "" if held is None else f"{held[0]} "
        if d < 0:  # the tab's words: a claw round a CUBE is "2.1 cm below the top of obj2", not "0.0 cm down"
            text = f"{who}{cm(-d)} below the top of {where}"
        else:
            text = f"{cm(d)} down to {where}" if held is None else f"{who}{cm(d)} above {where}"
        spot = self.label_spot((float(p[0]), float(p[1]), float(z)), tuple(float(c) for c in p[:3]), text)
        if spot is not None:  # the label goes up the line as far as it must to cover no other label
            self.drop_label.position = tuple(float(c) for c in spot)
            self.drop_label.text = text
        self._label_free = spot is not None  # nowhere free: no label (the tab says the distance)
        self.drop_label.visible = self._label_free and self.handle.visible
        return text

    # ------------------------------------------------------------ events (viser threads)
    def _update(self, e: Any) -> None:
        phase = getattr(e, "phase", "end")
        p = tuple(float(c) for c in self.handle.position)
        if phase == "end":
            self.on_release(self.target())
        elif math.isfinite(sum(p)):
            self.show_drop(p)
            self.on_drag(p)
