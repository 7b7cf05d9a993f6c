"""The 3-D scene of the GUI: Baxter following its joint states, the table, marked positions,
detected objects as boxes coloured by type with labels, and an optional Kinect cloud.

Why a latest-value buffer: ROS delivers joint states at 100 Hz on its own threads, but a browser
needs at most ~30 updates a second. Setters only store the newest value (thread-safe, O(1));
:meth:`SceneView.render` — called by one render thread at ≤ 30 Hz — pushes whatever changed in
one ``server.atomic()`` batch.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from iropro_baxter.core.geometry import xyzw_to_wxyz
from iropro_baxter.core.tabletop import MARK_DIMS, TABLE
from iropro_baxter.core.world import Landmark

#: Box colours per type (RGB 0-255); anything else is grey.
TYPE_COLORS: dict[str, tuple[int, int, int]] = {
    "base": (40, 110, 230),
    "cube": (230, 160, 30),
    "roof": (200, 50, 50),
    "position": (245, 245, 245),
    "unknown": (130, 130, 130),
}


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
        self._lock = threading.Lock()
        self._joints: dict[str, float] = {}  # every joint seen so far (the real robot sends fingers apart)
        self._joints_dirty = False
        self._landmarks: list[Landmark] | None = None
        self._cloud: tuple[np.ndarray, np.ndarray] | None = None
        self._cloud_visible = False
        self._shown: dict[str, object] = {}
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
        self.cloud_handle = None

    # ------------------------------------------------------------ producers (any thread)
    def set_joints(self, names: Sequence[str], positions: Sequence[float]) -> None:
        """Store the newest joint state (mapped by name, never by index)."""
        with self._lock:
            self._joints.update(zip(names, positions))
            self._joints_dirty = True

    def set_landmarks(self, landmarks: Sequence[Landmark]) -> None:
        with self._lock:
            self._landmarks = list(landmarks)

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
            landmarks, self._landmarks = self._landmarks, None
            cloud, self._cloud = self._cloud, None
            cloud_visible = self._cloud_visible
        if joints is None and landmarks is None and cloud is None:
            return False
        with self.server.atomic():  # type: ignore[attr-defined]
            if joints is not None and self.urdf is not None:
                cfg = np.array([joints.get(n, 0.0) for n in self._actuated])
                self.urdf.update_cfg(cfg)
                self.renders += 1
            if landmarks is not None:
                self._render_landmarks(landmarks)
            if cloud is not None:
                pts, cols = cloud
                self.cloud_handle = self.server.scene.add_point_cloud(  # type: ignore[attr-defined]
                    "/world/cloud", points=pts, colors=cols, point_size=0.004, visible=cloud_visible
                )
        return True

    def _render_landmarks(self, landmarks: Sequence[Landmark]) -> None:
        scene = self.server.scene  # type: ignore[attr-defined]
        wanted = {lm.name for lm in landmarks}
        for name in list(self._shown):
            if name not in wanted:
                for suffix in ("", "/label"):
                    try:
                        scene.remove_by_name(f"/world/objects/{name}{suffix}")  # type: ignore[attr-defined]
                    except Exception:
                        pass
                del self._shown[name]
        for lm in landmarks:
            color = TYPE_COLORS.get(lm.type, TYPE_COLORS["unknown"])
            dims = tuple(max(d, 0.003) for d in lm.dims)
            box = scene.add_box(
                f"/world/objects/{lm.name}",
                color=color,
                dimensions=dims,
                position=lm.position,
                wxyz=xyzw_to_wxyz(lm.orientation),
                opacity=0.5 if lm.type == "position" else 0.9,
            )
            scene.add_label(
                f"/world/objects/{lm.name}/label",
                f"{lm.name} ({lm.type})",
                position=(0.0, 0.0, dims[2] / 2 + 0.02),
                anchor="bottom-center",
            )
            self._shown[lm.name] = box

    def shown_objects(self) -> list[str]:
        """Names of the landmarks currently drawn (tests and status)."""
        return sorted(self._shown)


def landmarks_from_positions(positions: Mapping[str, tuple[float, float]], table_top_z: float) -> list[Landmark]:
    """Marked table positions as flat landmarks of the tabletop's mark size, lying on the table
    (drawn before the first detection)."""
    return [
        Landmark(n, "position", (x, y, table_top_z + MARK_DIMS[2] / 2), dims=MARK_DIMS)
        for n, (x, y) in positions.items()
    ]
