"""Viser nodes for :class:`~iropro_baxter.core.scene_model.SceneObject` values: the live scene's
objects, the preview's ghosts and the arrangement's proxies all draw through :func:`draw`.

Why one drawing function: the three must show an object the same way (a ROOF as its prism, a
position as a flat mark) or the user would not recognise the ghost of what they see.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

from iropro_baxter.core.geometry import xyzw_to_wxyz
from iropro_baxter.core.label_layout import Placement
from iropro_baxter.core.scene_model import TYPE_COLORS, SceneObject, roof_mesh


def color_of(obj: SceneObject) -> tuple[int, int, int]:
    return TYPE_COLORS.get(obj.type, TYPE_COLORS["unknown"])


def draw(
    scene: Any,
    node: str,
    obj: SceneObject,
    *,
    color: Optional[tuple[int, int, int]] = None,
    opacity: Optional[float] = None,
    at_origin: bool = False,
) -> Any:
    """Add ``obj`` as scene node ``node`` (a box, a ROOF prism or a flat mark) and return its
    handle. ``at_origin``: draw it at its parent's origin (a proxy under transform controls)."""
    col = color or color_of(obj)
    pos = (0.0, 0.0, 0.0) if at_origin else obj.center
    wxyz = (1.0, 0.0, 0.0, 0.0) if at_origin else xyzw_to_wxyz(obj.orientation)
    if obj.shape == "roof":
        v, f = roof_mesh(obj.dims)
        return scene.add_mesh_simple(
            node, v, f, color=col, flat_shading=True, opacity=opacity, position=pos, wxyz=wxyz, side="double"
        )
    if obj.shape == "mark":
        return scene.add_box(
            node,
            color=col,
            dimensions=tuple(max(d, 0.003) for d in obj.dims),
            position=pos,
            wxyz=wxyz,
            opacity=0.9 if opacity is None else opacity,
            cast_shadow=False,
        )
    return scene.add_box(
        node, color=col, dimensions=tuple(max(d, 0.003) for d in obj.dims), position=pos, wxyz=wxyz, opacity=opacity
    )


def draw_label(scene: Any, node: str, pl: Placement, *, font_scale: float = 1.0) -> list[Any]:
    """A label at its layout place and, when the layout moved it, a thin leader line from the
    object's top to it. Returns the handles."""
    out = [
        scene.add_label(
            node, pl.text, position=pl.position, anchor="bottom-center", font_screen_scale=font_scale, depth_test=False
        )
    ]
    if pl.moved:
        pts = np.array([[pl.anchor, pl.position]], dtype=np.float32)
        out.append(
            scene.add_line_segments(f"{node}_leader", pts, colors=(60, 60, 60), thickness=1.5, thickness_units="screen")
        )
    return out
