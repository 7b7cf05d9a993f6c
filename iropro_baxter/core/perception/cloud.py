"""PointCloud2 bytes ↔ numpy, without rospy.

Why by hand: the core must run (and be tested) without ROS, and clouds from different drivers
lay their fields out differently (openni pads points to 32 bytes, others pack 16; ``rgb`` may be
a float32 or a uint32 holding 0x00RRGGBB). The parser reads the declared field names, offsets
and datatypes, honours ``row_step`` padding and byte order, and never assumes a layout.
Anything with PointCloud2's attributes (a genpy message, or :class:`CloudData`) is accepted.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from ..errors import IroproPerceptionError


class PerceptionError(IroproPerceptionError, ValueError):
    """Perception could not produce a world state; the message names the problem and the fix."""


#: sensor_msgs/PointField datatype codes → numpy scalar types.
DATATYPES: dict[int, str] = {1: "i1", 2: "u1", 3: "i2", 4: "u2", 5: "i4", 6: "u4", 7: "f4", 8: "f8"}
FLOAT32 = 7


@dataclass(frozen=True)
class Field:
    """One sensor_msgs/PointField (name, byte offset, datatype code, count)."""

    name: str
    offset: int
    datatype: int
    count: int = 1


@dataclass
class CloudData:
    """The parts of a PointCloud2 the core needs (duck-type compatible with the message)."""

    data: bytes
    width: int
    height: int
    point_step: int
    row_step: int
    fields: Sequence[Any]
    is_bigendian: bool = False
    frame_id: str = ""
    stamp: float = 0.0
    extra: dict = field(default_factory=dict)


def frame_of(cloud: Any) -> str:
    """The cloud's frame id, from a CloudData or a PointCloud2's header (leading '/' dropped)."""
    fid = getattr(cloud, "frame_id", None)
    if fid is None:
        fid = cloud.header.frame_id
    return str(fid).lstrip("/")


def unpack_xyzrgb(cloud: Any) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(xyz (N, 3) float32, rgb (N, 3) uint8)`` with N = width × height (NaNs kept).

    Clouds without a colour field get grey. Raises :class:`PerceptionError` for a cloud with no
    points or without x/y/z fields, or whose data is shorter than its header says.
    """
    if int(cloud.width) < 0 or int(cloud.height) < 0:
        raise PerceptionError(
            f"point cloud width {cloud.width} / height {cloud.height} must not be negative; "
            "the driver sent a broken header"
        )
    n = int(cloud.width) * int(cloud.height)
    if n == 0 or len(cloud.data) == 0:
        raise PerceptionError("empty point cloud (0 points); is the camera publishing? check the cloud topic")
    fields = {f.name: f for f in cloud.fields}
    missing = [k for k in ("x", "y", "z") if k not in fields]
    if missing:
        raise PerceptionError(f"point cloud has no field(s) {missing}; got {sorted(fields)}; need an XYZ(RGB) cloud")
    step, row_step, h, w = int(cloud.point_step), int(cloud.row_step), int(cloud.height), int(cloud.width)
    if row_step < w * step or len(cloud.data) < row_step * (h - 1) + w * step:
        raise PerceptionError(
            f"point cloud data is {len(cloud.data)} bytes, too short for {h}×{w} points of "
            f"{step} bytes (row_step {row_step})"
        )
    order = ">" if cloud.is_bigendian else "<"
    names, formats, offsets = [], [], []
    for key in ("x", "y", "z", "rgb", "rgba"):
        if key in fields:
            f = fields[key]
            if int(f.datatype) not in DATATYPES:
                raise PerceptionError(
                    f"point cloud field {key!r} has unknown datatype {f.datatype}; "
                    "sensor_msgs/PointField datatypes are 1..8"
                )
            end = int(f.offset) + np.dtype(DATATYPES[int(f.datatype)]).itemsize
            if int(f.offset) < 0 or end > step:
                raise PerceptionError(
                    f"point cloud field {key!r} ends at byte {end}, beyond point_step {step}; "
                    "the cloud's header is inconsistent (fix point_step or the field offsets)"
                )
            names.append(key)
            formats.append(order + DATATYPES[int(f.datatype)])
            offsets.append(int(f.offset))
    dtype = np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": step})
    raw = np.frombuffer(cloud.data, dtype=np.uint8, count=row_step * (h - 1) + w * step)
    if row_step != w * step:  # drop row padding
        raw = np.concatenate([raw[r * row_step : r * row_step + w * step] for r in range(h)])
    pts = raw.view(dtype)
    xyz = np.stack([pts["x"], pts["y"], pts["z"]], axis=-1).astype(np.float32)
    ckey = "rgb" if "rgb" in names else ("rgba" if "rgba" in names else None)
    if ckey is None:
        rgb = np.full((n, 3), 128, dtype=np.uint8)
    else:
        packed = np.ascontiguousarray(pts[ckey]).astype(pts[ckey].dtype.newbyteorder("="))
        packed = packed.view(np.uint32) if packed.dtype.itemsize == 4 else packed.astype(np.uint32)
        rgb = np.stack([(packed >> 16) & 255, (packed >> 8) & 255, packed & 255], axis=-1).astype(np.uint8)
    return xyz, rgb


def pack_xyzrgb(xyz: np.ndarray, rgb: np.ndarray) -> tuple[bytes, list[Field], int]:
    """Pack (…, 3) points and colours as little-endian x, y, z, rgb float32 (16 bytes a point).

    Returns ``(data, fields, point_step)``; ``rgb`` is a float32 whose bits are 0x00RRGGBB, as
    PCL and openni write it.
    """
    xyz = np.asarray(xyz, dtype=np.float32).reshape(-1, 3)
    c = np.asarray(rgb, dtype=np.uint32).reshape(-1, 3)
    out = np.empty((xyz.shape[0], 4), dtype="<f4")
    out[:, :3] = xyz
    out[:, 3] = ((c[:, 0] << 16) | (c[:, 1] << 8) | c[:, 2]).astype("<u4").view("<f4")
    fields = [Field("x", 0, FLOAT32), Field("y", 4, FLOAT32), Field("z", 8, FLOAT32), Field("rgb", 12, FLOAT32)]
    return out.tobytes(), fields, 16


def make_cloud(xyz: np.ndarray, rgb: np.ndarray, frame_id: str, stamp: float = 0.0) -> CloudData:
    """A :class:`CloudData` from an organised (H, W, 3) or flat (N, 3) array."""
    h, w = (xyz.shape[0], xyz.shape[1]) if xyz.ndim == 3 else (1, xyz.shape[0])
    data, fields, step = pack_xyzrgb(xyz, rgb)
    return CloudData(data, w, h, step, w * step, fields, False, frame_id, stamp)
