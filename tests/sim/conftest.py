"""Fixtures of the physics-core tests (helpers live in simkit.py)."""

from __future__ import annotations

from typing import Any, Callable

import pytest
from simkit import make_world

from baxter_sim.world import SimWorld


@pytest.fixture
def world_factory() -> Callable[..., SimWorld]:
    worlds: list[SimWorld] = []

    def factory(scene: dict[str, Any] | None = None) -> SimWorld:
        w = make_world(scene)
        worlds.append(w)
        return w

    yield factory
    for w in worlds:
        w.pb.disconnect()
