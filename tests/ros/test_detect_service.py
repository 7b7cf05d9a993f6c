"""The session's sim + perception.launch on the private master: /iropro/detect returns the scene.

Uses the session simulator (tests/data/grasp_scene.yaml: a CUBE on posA, a ROOF on posC, a BASE
on posM) rather than a second sim.launch, whose node name would replace the session's.
"""

from __future__ import annotations

from typing import Iterator

import pytest

from iropro_testbed.rosproc import Proc, wait_until

pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def perception(sim: Proc, ros_master: dict[str, str], tmp_path_factory: pytest.TempPathFactory) -> Iterator[Proc]:
    import rosservice

    log = tmp_path_factory.mktemp("perception") / "perception.log"
    per = Proc(["roslaunch", "--wait", "iropro_baxter", "perception.launch"], ros_master, log)
    try:
        wait_until(
            lambda: {"/iropro/detect", "/camera/render"} <= set(rosservice.get_service_list() or []) or not per.alive(),
            60.0,
            "/iropro/detect and /camera/render",
        )
        assert per.alive(), per.output()[-3000:]
        yield per
    finally:
        per.stop()


def test_detect_returns_objects_types_and_predicates(fresh_sim: Proc, perception: Proc) -> None:
    from iropro_baxter.core.world import Atom
    from iropro_baxter.robot.perception import PerceptionFailed, detect_world

    p = detect_world(timeout=10.0)
    objs = {n: t for n, t in p.state.objects.items() if t != "position"}
    assert sorted(objs.values()) == ["base", "cube", "roof"], objs
    by_type = {t: n for n, t in objs.items()}
    atoms = p.state.atoms
    assert {
        Atom("on", (by_type["cube"], "posA")),
        Atom("on", (by_type["roof"], "posC")),
        Atom("on", (by_type["base"], "posM")),
        Atom("clear", ("posB",)),
        Atom("thin", (by_type["roof"],)),
        Atom("stackable", (by_type["roof"], by_type["cube"])),
    } <= atoms
    assert not {Atom("clear", (x,)) for x in ("posA", "posC", "posM")} & atoms
    assert {Atom("clear", (n,)) for n in objs} <= atoms
    again = detect_world(timeout=10.0)
    assert again.state == p.state and again.stamp > p.stamp  # a fresh cloud, the same names
    with pytest.raises(PerceptionFailed, match="not available"):
        detect_world(timeout=0.2, service="/iropro/no_such_detect")
