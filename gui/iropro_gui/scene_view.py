"""The 3-D scene of the GUI: Baxter following its joint states, the table, the marked positions
as flat marks, the objects as their perceived shapes in their type's colour (where the motion
layer has them now: a carried object in the gripper), name labels laid out so that none
overlaps another, the teaching arm's gripper frame, and an optional Kinect cloud.

Why a latest-value buffer: ROS delivers joint states at 100 Hz on its own threads, but a browser
needs at most ~30 updates a second. Setters only store the newest value (thread-safe, O(1));
:meth:`SceneView.render` — called by one render thread at ≤ 30 Hz — pushes whatever changed in
one ``server.atomic()`` batch.

What is drawn comes from :func:`iropro_baxter.core.scene_model.scene_objects` (the latest
detection, moved by the planning scene the GUI's motion port tracks), the labels' places from
:func:`iropro_baxter.core.label_layout.layout_labels` for the view last chosen with a view
button (the default camera's otherwise).
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from iropro_baxter.core.geometry import Pose, xyzw_to_wxyz
from iropro_baxter.core.label_layout import DEFAULT_VIEW, GAP, Placement, View, label_size, layout_labels, overlaps
from iropro_baxter.core.planning_scene import PlanningScene
from iropro_baxter.core.scene_model import TYPE_COLORS, SceneObject, scene_objects
from iropro_baxter.core.tabletop import MARK_DIMS, TABLE
from iropro_baxter.core.world import Landmark

from .shapes import draw, draw_label

Vec = tuple[float, float, float]

__all__ = ["SceneView", "TYPE_COLORS", "landmarks_from_positions", "apply_default_camera"]

#: Length (m) of the teaching arm's gripper frame axes.
FRAME_AXES = 0.09


def apply_default_camera(server: Any, view: View = DEFAULT_VIEW) -> None:
    """The camera every new browser tab starts with: the table from the user's side."""
    server.initial_camera.position = view.position
    server.initial_camera.look_at = view.look_at
    server.initial_camera.up = view.up


class SceneView:
    """Owns the viser scene nodes under ``/world``; thread-safe setters, one render thread."""

    def __init__(
        self,
        server: object,
        urdf_path: Path | None,
        *,
        table_top_z: float = TABLE.top_z,
        table_size: tuple[float, float] = TABLE.size,
        table_center_xy: tuple[float, float] = TABLE.center_xy,
        robot_meshes: str = "light",
    ) -> None:
        """The table defaults to the tabletop model's (:mod:`iropro_baxter.core.tabletop`).

        ``robot_meshes``: "light" draws Baxter with its collision meshes (~19 k triangles,
        grey), "full" with its visual meshes (~390 k): a browser without a GPU draws the full
        model at well under 1 frame/s."""
        if robot_meshes not in ("light", "full"):
            raise ValueError(f"robot_meshes: {robot_meshes!r}; use light (fast without a GPU) or full")
        self.server = server
        self.table_top_z = table_top_z
        self._lock = threading.Lock()
        self._joints: dict[str, float] = {}  # every joint seen so far (the real robot sends fingers apart)
        self._joints_dirty = False
        self._landmarks: dict[str, Landmark] = {}
        self._live: tuple[Optional[PlanningScene], dict[str, Pose]] = (None, {})
        self._objects_dirty = False
        self._view = DEFAULT_VIEW
        self._hidden: set[str] = set()
        self._frame_arm: Optional[str] = None
        self._frame_dirty = False
        self._cloud: tuple[np.ndarray, np.ndarray] | None = None
        self._cloud_visible = False
        self._drawn: dict[str, tuple[SceneObject, Any]] = {}
        self._labels: dict[str, list[Any]] = {}
        self.objects: list[SceneObject] = []  # what is drawn now (tests, the arrangement's start)
        self.placements: dict[str, Placement] = {}
        self.renders = 0  # joint updates pushed to the browser (for the refresh-rate figure)
        scene = server.scene  # type: ignore[attr-defined]
        scene.add_frame("/world", show_axes=False)
        thickness = 0.02
        self.table = scene.add_box(
            "/world/table",
            color=(150, 120, 90),
            dimensions=(*table_size, thickness),
            position=(*table_center_xy, table_top_z - thickness / 2),
        )
        self.urdf = None
        self._actuated: list[str] = []
        if urdf_path is not None:
            from viser.extras import ViserUrdf

            scene.add_frame("/world/baxter", show_axes=False)
            light = robot_meshes == "light"
            self.urdf = ViserUrdf(
                server,
                Path(urdf_path),
                root_node_name="/world/baxter",
                load_meshes=not light,
                load_collision_meshes=light,
                collision_mesh_color_override=(0.62, 0.64, 0.68, 1.0),
            )
            self._actuated = list(self.urdf.get_actuated_joint_names())
        self._light = robot_meshes == "light"
        self.gripper_frame = scene.add_frame(
            "/world/gripper_frame", axes_length=FRAME_AXES, axes_radius=0.004, origin_radius=0.008, visible=False
        )
        self.cloud_handle = None

    # ------------------------------------------------------------ producers (any thread)
    def set_joints(self, names: Sequence[str], positions: Sequence[float]) -> None:
        """Store the newest joint state (mapped by name, never by index)."""
        with self._lock:
            self._joints.update(zip(names, positions))
            self._joints_dirty = True

    def joints(self) -> dict[str, float]:
        """The newest joint state (a copy: the preview's ghost starts from it)."""
        with self._lock:
            return dict(self._joints)

    def set_landmarks(self, landmarks: Sequence[Landmark]) -> None:
        """A new detection (or the marked positions before the first): drawn as it is, until the
        planning scene (:meth:`set_live`) says something moved."""
        with self._lock:
            self._landmarks = {lm.name: lm for lm in landmarks}
            self._objects_dirty = True

    def set_live(self, scene: Optional[PlanningScene], ee_poses: Mapping[str, Pose]) -> None:
        """The motion layer's planning scene now and the endpoint pose of each arm carrying
        something: a held object is drawn in its gripper, a put-down one where it was put."""
        with self._lock:
            live = (scene, dict(ee_poses))
            if live[0] is self._live[0] and live[1] == self._live[1]:
                return
            self._live = live
            self._objects_dirty = True

    def set_label_view(self, view: View) -> None:
        """Lay the labels out for ``view`` (the standard view a user just chose)."""
        with self._lock:
            if view != self._view:
                self._view = view
                self._objects_dirty = True

    def set_hidden(self, names: set[str]) -> None:
        """Hide these objects and their labels (the goal arrangement's proxies stand in for them)."""
        with self._lock:
            self._hidden = set(names)
            self._objects_dirty = True

    def show_gripper_frame(self, arm: Optional[str]) -> None:
        """Show ``arm``'s gripper frame (its axes: x red, y green, z blue; None hides it)."""
        with self._lock:
            self._frame_arm = arm
            self._frame_dirty = True

    def set_cloud(self, points: np.ndarray, colors: np.ndarray) -> None:
        with self._lock:
            self._cloud = (np.asarray(points, np.float32), np.asarray(colors, np.uint8))

    def show_cloud(self, visible: bool) -> None:
        with self._lock:
            self._cloud_visible = visible
            if self.cloud_handle is not None:
                self.cloud_handle.visible = visible  # type: ignore[attr-defined]

    # ------------------------------------------------------------ consumer (render thread)
    def render(self) -> bool:
        """Push pending changes in one batch; returns True if anything was sent."""
        with self._lock:
            joints = dict(self._joints) if self._joints_dirty else None
            self._joints_dirty = False
            objects = (
                (dict(self._landmarks), self._live, self._view, set(self._hidden)) if self._objects_dirty else None
            )
            self._objects_dirty = False
            frame = (self._frame_arm,) if self._frame_dirty or joints is not None else None
            self._frame_dirty = False
            cloud, self._cloud = self._cloud, None
            cloud_visible = self._cloud_visible
        if joints is None and objects is None and cloud is None and frame is None:
            return False
        with self.server.atomic():  # type: ignore[attr-defined]
            if joints is not None and self.urdf is not None:
                cfg = np.array([joints.get(n, 0.0) for n in self._actuated])
                self.urdf.update_cfg(cfg)
                self.renders += 1
            if frame is not None:
                self._render_frame(frame[0])
            if objects is not None:
                lms, (live, ee), view, hidden = objects
                self._render_objects(scene_objects(lms, live, ee), view, hidden)
            if cloud is not None:
                pts, cols = cloud
                self.cloud_handle = self.server.scene.add_point_cloud(  # type: ignore[attr-defined]
                    "/world/cloud", points=pts, colors=cols, point_size=0.004, visible=cloud_visible
                )
        return True

    def gripper_pose(self, arm: str) -> Optional[np.ndarray]:
        """The 4x4 pose of ``arm``'s gripper (``<arm>_gripper``) in base from the drawn robot's
        joints (None without a robot model)."""
        if self.urdf is None:
            return None
        return np.asarray(self.urdf._urdf.get_transform(f"{arm}_gripper", collision_geometry=self._light))

    def _render_frame(self, arm: Optional[str]) -> None:
        T = self.gripper_pose(arm) if arm is not None else None
        if T is None:
            if self.gripper_frame.visible:
                self.gripper_frame.visible = False
            return
        from viser import transforms as vtf

        self.gripper_frame.position = tuple(float(c) for c in T[:3, 3])
        self.gripper_frame.wxyz = tuple(float(c) for c in vtf.SO3.from_matrix(T[:3, :3]).wxyz)
        if not self.gripper_frame.visible:
            self.gripper_frame.visible = True

    def _render_objects(self, objects: list[SceneObject], view: View, hidden: set[str]) -> None:
        scene = self.server.scene  # type: ignore[attr-defined]
        wanted = {o.name for o in objects}
        for name in list(self._drawn):
            if name not in wanted:
                self._drawn.pop(name)[1].remove()
        for o in objects:
            old = self._drawn.get(o.name)
            if old is not None and old[1].visible != (o.name not in hidden):
                old[1].visible = o.name not in hidden
            if old is not None and old[0] == o:
                continue
            if old is not None and (old[0].shape, old[0].dims, old[0].type) == (o.shape, o.dims, o.type):
                old[1].position, old[1].wxyz = o.center, xyzw_to_wxyz(o.orientation)  # a move: no new mesh
                self._drawn[o.name] = (o, old[1])
                continue
            h = draw(scene, f"/world/objects/{o.name}", o)
            if o.name in hidden:
                h.visible = False
            self._drawn[o.name] = (o, h)
        self._render_labels([o for o in objects if o.name not in hidden], view)
        self.objects = list(objects)  # after the labels: a reader sees both of one render

    def _render_labels(self, objects: list[SceneObject], view: View) -> None:
        scene = self.server.scene  # type: ignore[attr-defined]
        for hs in self._labels.values():
            for h in hs:
                h.remove()
        self._labels = {}
        try:
            places = layout_labels({o.name: (o.top, o.label()) for o in objects}, view)
        except Exception:  # e.g. an object behind the camera of a view: plain labels then
            places = layout_labels({o.name: (o.top, o.label()) for o in objects}, DEFAULT_VIEW)
        self.placements = places
        for name, pl in places.items():
            self._labels[name] = draw_label(scene, f"/world/labels/{name}", pl)

    def label_spot(self, bottom: Sequence[float], top: Sequence[float], text: str, steps: int = 12) -> Optional[Vec]:
        """The lowest point of the segment ``bottom`` → ``top`` where a label of ``text`` hanging
        below it (anchored at its top centre) overlaps none of the laid-out labels, in the
        layout's view; None when every point would.

        Why: the teaching gizmo's drop label ("4.5 cm down to posM") moves with the gripper, so it
        is not part of the layout; at the surface it covered the label of what lies there or
        next to it (posB's, while placing on posM).
        """
        with self._lock:
            view, placed = self._view, [pl.box for pl in self.placements.values()]
        w, h = label_size(text)
        b, t = np.asarray(bottom, float), np.asarray(top, float)
        for k in range(steps + 1):
            p = b + (t - b) * k / steps
            try:
                u, v, _ = view.project(p)
            except Exception:  # behind this view's camera: no place on screen to check
                return None
            box = (u - w / 2, v - h, u + w / 2, v)
            if not any(overlaps(box, q, GAP) for q in placed):
                return (float(p[0]), float(p[1]), float(p[2]))
        return None

    def label_places(self) -> dict[str, Placement]:
        """Name → where its label is drawn (tests compare them on screen)."""
        return dict(self.placements)

    def shown_objects(self) -> list[str]:
        """Names of the landmarks currently drawn (tests and status)."""
        return sorted(self._drawn)


def landmarks_from_positions(positions: Mapping[str, tuple[float, float]], table_top_z: float) -> list[Landmark]:
    """Marked table positions as flat landmarks of the tabletop's mark size, lying on the table
    (drawn before the first detection)."""
    return [
        Landmark(n, "position", (x, y, table_top_z + MARK_DIMS[2] / 2), dims=MARK_DIMS)
        for n, (x, y) in positions.items()
    ]
