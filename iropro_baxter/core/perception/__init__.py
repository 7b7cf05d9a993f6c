"""Tabletop perception core (numpy/OpenCV, no ROS): cloud → table → boxes → typed world state.

>>> from iropro_baxter.core.perception import Perceiver
>>> perceived = Perceiver().detect(cloud, {"camera_rgb_optical_frame": T_base_camera})
"""

from .bounds import FUTURE_TOLERANCE_S, MAX_CLUSTERS, MAX_TIMEOUT_S, future_reason, request_timeout
from .cloud import CloudData, Field, PerceptionError, make_cloud, pack_xyzrgb, unpack_xyzrgb
from .model import DEFAULT_POSITIONS, DEFAULT_TYPE_TABLE, POSITION, UNKNOWN, PerceptionConfig, TypeSpec, classify
from .pipeline import Perceiver, Timings
from .state import property_atoms

__all__ = [
    "CloudData",
    "Field",
    "PerceptionError",
    "make_cloud",
    "pack_xyzrgb",
    "unpack_xyzrgb",
    "DEFAULT_POSITIONS",
    "DEFAULT_TYPE_TABLE",
    "POSITION",
    "UNKNOWN",
    "PerceptionConfig",
    "TypeSpec",
    "classify",
    "Perceiver",
    "Timings",
    "property_atoms",
    "FUTURE_TOLERANCE_S",
    "MAX_CLUSTERS",
    "MAX_TIMEOUT_S",
    "future_reason",
    "request_timeout",
]
