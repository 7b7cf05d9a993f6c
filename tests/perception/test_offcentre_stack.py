"""A CUBE placed 1-2 cm off-centre on another (a realistic claw placement) is still two CUBEs."""

from __future__ import annotations

import math

import pytest

from baxter_sim.camera import KinectCamera, optical_pose
from baxter_sim.kinect_scenes import make_world
from iropro_baxter.core.geometry import quat_from_euler
from iropro_baxter.core.perception import Perceiver, make_cloud
from iropro_baxter.core.world import Perceived

OPTICAL = "camera_rgb_optical_frame"


def _perceive(objects: list[dict], placed: tuple[str, list[float], float]) -> Perceived:
    """Render ``objects`` plus one CUBE put by hand at ``placed`` = (name, xyz, yaw), and detect."""
    name, xyz, yaw = placed
    w = make_world({"objects": objects + [{"name": name, "type": "CUBE", "xy": [0.5, 0.0]}]})
    try:
        w.pb.resetBasePositionAndOrientation(w.bodies[name], xyz, quat_from_euler(0, 0, yaw))
        for _ in range(30):
            w.step()
        frame = KinectCamera().render(w)
        return Perceiver().detect(make_cloud(frame.xyz, frame.rgb, OPTICAL), {OPTICAL: optical_pose()})
    finally:
        w.pb.disconnect()


@pytest.mark.parametrize(
    "dx,dy,yaw", [(-0.011, 0.014, -0.18), (0.015, -0.01, 0.1), (0.0, 0.018, 0.0), (-0.018, 0.0, 0.25)]
)
def test_offcentre_cube_on_cube(dx: float, dy: float, yaw: float) -> None:
    p = _perceive([{"name": "c1", "type": "CUBE", "at": "posC"}], ("c2", [0.656 + dx, 0.25 + dy, -0.145], yaw))
    objs = {n: lm for n, lm in p.landmarks.items() if lm.type != "position"}
    assert sorted(lm.type for lm in objs.values()) == ["cube", "cube"]
    bottom, top = sorted(objs, key=lambda n: objs[n].position[2])
    on = {str(a) for a in p.state.atoms if a.predicate == "on"}
    assert on == {f"(on {bottom} posC)", f"(on {top} {bottom})"}


def test_roof_on_cube_is_a_cube_carrying_a_roof() -> None:
    """The ROOF hides most of the CUBE's top; the carrier must still be a CUBE (a roof carries nothing)."""
    w = make_world(
        {"objects": [{"name": "c1", "type": "CUBE", "at": "posB"}, {"name": "r1", "type": "ROOF", "on": "c1"}]}
    )
    try:
        frame = KinectCamera().render(w)
        p = Perceiver().detect(make_cloud(frame.xyz, frame.rgb, OPTICAL), {OPTICAL: optical_pose()})
    finally:
        w.pb.disconnect()
    objs = {n: lm for n, lm in p.landmarks.items() if lm.type != "position"}
    bottom, top = sorted(objs, key=lambda n: objs[n].position[2])
    assert (objs[bottom].type, objs[top].type) == ("cube", "roof")


@pytest.mark.parametrize("dx", [-0.019, 0.017])
def test_three_cube_tower_with_offcentre_top_keeps_three_cubes(dx: float) -> None:
    """Seen in `iropro run table1_task1_tower3` (seed 13): the top CUBE of a 3-CUBE tower placed
    ~2 cm off-centre inflated the bottom layer's footprint until it passed for a BASE."""
    p = _perceive(
        [{"name": "c1", "type": "CUBE", "at": "posC"}, {"name": "c2", "type": "CUBE", "on": "c1"}],
        ("c3", [0.656 + dx, 0.25, -0.095], 0.0),
    )
    objs = {n: lm for n, lm in p.landmarks.items() if lm.type != "position"}
    assert sorted(lm.type for lm in objs.values()) == ["cube", "cube", "cube"]
    b, m, t = sorted(objs, key=lambda n: objs[n].position[2])
    on = {str(a) for a in p.state.atoms if a.predicate == "on"}
    assert on == {f"(on {b} posC)", f"(on {m} {b})", f"(on {t} {m})"}


def _tower(
    base: tuple[float, float], offsets: list[tuple[float, float, float]], noise_seed: int | None
) -> tuple[Perceived, list]:
    """A CUBE tower at ``base`` with each layer put by hand at (dx, dy, yaw) off it; perceived + true centres."""
    from baxter_sim.camera import NoiseModel

    objs = [{"name": "c0", "type": "CUBE", "xy": list(base)}] + [
        {"name": f"c{i}", "type": "CUBE", "on": f"c{i - 1}"} for i in range(1, len(offsets))
    ]
    w = make_world({"objects": objs})
    try:
        z0 = w.pb.getBasePositionAndOrientation(w.bodies["c0"])[0][2]
        for i, (dx, dy, yaw) in enumerate(offsets):
            w.pb.resetBasePositionAndOrientation(
                w.bodies[f"c{i}"], [base[0] + dx, base[1] + dy, z0 + 0.05 * i], quat_from_euler(0, 0, yaw)
            )
        for _ in range(60):
            w.step()
        truth = [w.pb.getBasePositionAndOrientation(w.bodies[f"c{i}"])[0] for i in range(len(offsets))]
        cam = KinectCamera(noise=NoiseModel(enabled=noise_seed is not None, seed=noise_seed or 0))
        frame = cam.render(w)
        return Perceiver().detect(make_cloud(frame.xyz, frame.rgb, OPTICAL), {OPTICAL: optical_pose()}), truth
    finally:
        w.pb.disconnect()


@pytest.mark.parametrize("base", [(0.656, 0.25), (0.656, -0.33)])
@pytest.mark.parametrize("noise_seed", [None, 3])
def test_lower_layers_keep_their_own_xy(base: tuple[float, float], noise_seed: int | None) -> None:
    """Each layer of a tower whose CUBEs are 1-1.5 cm apart is placed within 5 mm of its own
    centre, not at the centre of the one above (which sent side grasps 1-2 cm too deep)."""
    offsets = [(0.0, 0.0, 0.0), (0.01, 0.0, 0.1), (-0.015, 0.01, -0.1)]
    p, truth = _tower(base, offsets, noise_seed)
    got = sorted((lm.position for lm in p.landmarks.values() if lm.type == "cube"), key=lambda c: c[2])
    assert len(got) == 3
    for level, (g, t) in enumerate(zip(got, truth)):
        err = math.hypot(g[0] - t[0], g[1] - t[1])
        assert err < 0.005, f"layer {level}: perceived {g[:2]}, true {t[:2]} ({err * 1000:.1f} mm off)"
