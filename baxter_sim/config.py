"""Configuration of the simulator node, read once from ``~private`` rosparams.

Every field has the default a user expects from a real Baxter: wall-clock time, 100 Hz state
topics, the default scene. ``sim_time`` switches to a ``/clock`` published by the simulator that
runs as fast as the machine allows (``rate_factor`` caps it: 0 = no cap) but never more than
``lease_lead`` ahead of a client holding a lease (``baxter_sim/clock_lease.py``).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

DEFAULT_SCENE = Path(__file__).resolve().parent / "scenes" / "default.yaml"


@dataclass(frozen=True)
class SimConfig:
    """Simulator node parameters (``rosparam`` names are the field names)."""

    scene: str = str(DEFAULT_SCENE)
    gui: bool = False  # open pybullet's own OpenGL window
    sim_time: bool = False  # publish /clock from t = 0 and run faster than real time
    rate_factor: float = 0.0  # sim_time only: max sim seconds per wall second (0 = unlimited)
    lease_lead: float = 0.04  # sim_time only: max sim s of /clock beyond the slowest client lease
    lease_grace: float = 2.0  # sim_time only: wall s after which a silent or stuck lease stops counting
    lease_await: str = ""  # sim_time only: a client (node name) the clock waits for while it has no lease
    lease_await_max: float = 30.0  # sim_time only: wall s the clock waits for that client before running on
    seed: int = -1  # -1: take the scene's seed
    left_gripper: str = "electric"
    right_gripper: str = "suction"
    io_rate: float = 10.0  # Hz of digital IO / navigator state topics
    kinect: bool = True  # emulate the Kinect (topics, TF, /camera/render)
    kinect_rate: float = 2.0  # Hz while someone subscribes (0 = only on /camera/render)
    kinect_width: int = 640
    kinect_height: int = 480
    kinect_noise: bool = False  # Kinect-like depth quantisation and edge dropouts
    kinect_seed: int = 0
    kinect_mount: str = "0.189 0.04 0.775 -0.014 0.876 -0.014"  # base->camera_link: x y z yaw pitch roll

    def mount(self) -> tuple[float, float, float, float, float, float]:
        """``kinect_mount`` parsed (tf's x y z yaw pitch roll order, as iRoPro's launch file)."""
        vals = tuple(float(v) for v in str(self.kinect_mount).replace(",", " ").split())
        if len(vals) != 6:
            raise ValueError(f"parameter ~kinect_mount={self.kinect_mount!r}: give 6 numbers x y z yaw pitch roll")
        return vals  # type: ignore[return-value]

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> SimConfig:
        """Build from a dict of private params; unknown keys are an error naming the key."""
        known = {f.name: f for f in fields(cls)}
        unknown = sorted(set(params) - set(known))
        if unknown:
            raise ValueError(f"unknown baxter_sim parameter(s) {unknown}; known: {sorted(known)}")
        values: dict[str, Any] = {}
        for name, value in params.items():
            typ = type(getattr(cls(), name))
            try:
                values[name] = typ(value) if typ is not bool else _to_bool(name, value)
            except (TypeError, ValueError) as e:
                raise ValueError(f"parameter ~{name}={value!r}: expected {typ.__name__} ({e})") from None
        cfg = cls(**values)
        for side, kind in (("left_gripper", cfg.left_gripper), ("right_gripper", cfg.right_gripper)):
            if kind not in ("electric", "suction", "none"):
                raise ValueError(f"parameter ~{side}={kind!r}: use electric, suction or none")
        cfg.mount()
        if cfg.kinect_rate < 0 or cfg.kinect_width < 16 or cfg.kinect_height < 16:
            raise ValueError("parameters ~kinect_rate must be >= 0 and ~kinect_width/height >= 16")
        if cfg.rate_factor < 0:
            raise ValueError("parameter ~rate_factor must be >= 0 (0 = as fast as possible)")
        if not 0.01 <= cfg.lease_lead <= 10.0:  # also refuses NaN
            raise ValueError(f"parameter ~lease_lead={cfg.lease_lead}: give 0.01 (one tick) to 10 s of sim time")
        if cfg.lease_await and not cfg.lease_await.startswith("/"):
            raise ValueError(
                f"parameter ~lease_await={cfg.lease_await!r}: give the client's node name with its "
                "namespace (e.g. /iropro_scenario), or '' for none"
            )
        if not 0.0 < cfg.lease_await_max <= 3600.0:  # also refuses NaN
            raise ValueError(
                f"parameter ~lease_await_max={cfg.lease_await_max}: give more than 0 and at most 3600 s of wall clock"
            )
        if not 0.0 < cfg.lease_grace <= 60.0:
            raise ValueError(
                f"parameter ~lease_grace={cfg.lease_grace}: give more than 0 and at most 60 s of wall clock"
            )
        return cfg


def _to_bool(name: str, value: Any) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.lower() in ("true", "false", "1", "0"):
        return value.lower() in ("true", "1")
    if isinstance(value, int) and value in (0, 1):
        return bool(value)
    raise ValueError(f"parameter ~{name}={value!r}: expected true or false")
