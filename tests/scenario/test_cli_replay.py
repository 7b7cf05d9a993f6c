"""`iropro replay ACTION`: finds the action's recording in the library and says in one line what
is wrong otherwise; `--print` gives the bag and the equivalent `rosbag play` command (no ROS master
needed for either)."""

from __future__ import annotations

from pathlib import Path

import pytest

from iropro_baxter.core.actions.inference import infer_action
from iropro_baxter.core.actions.program import GripperStep, PoseKeyframe, Program
from iropro_baxter.core.library import Library
from iropro_baxter.core.world import Atom, State, TypeHierarchy
from iropro_testbed.cli import main

OBJS = {"base1": "base", "posA": "position", "posB": "position"}
MOVE = infer_action(
    "move",
    State(OBJS, frozenset({Atom("on", ("base1", "posA")), Atom("clear", ("posB",))})),
    State(OBJS, frozenset({Atom("on", ("base1", "posB")), Atom("clear", ("posA",))})),
    TypeHierarchy(),
    Program("right", (PoseKeyframe("base1", ((0, 0, 0), (1.0, 0, 0, 0))), GripperStep(True))),
)


def _bag(path: Path) -> None:
    import rosbag
    import rospy
    from sensor_msgs.msg import JointState

    path.parent.mkdir(parents=True, exist_ok=True)
    with rosbag.Bag(str(path), "w") as bag:
        for k in range(3):
            bag.write("/robot/joint_states", JointState(name=["right_s0"], position=[0.1 * k]), rospy.Time(1 + k))


def test_replay_finds_the_recording_or_says_what_is_missing(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    lib_path = tmp_path / "lib.db"
    assert main(["replay", "move", "--library", str(lib_path)]) == 2
    assert f"--library: no library at {lib_path}" in capsys.readouterr().err
    with Library(lib_path) as lib:
        lib.create_domain("house")
        lib.create_domain("garden")
        lib.save_action("house", MOVE)
    assert main(["replay", "nope", "--library", str(lib_path)]) == 2
    assert "no action 'nope' in" in capsys.readouterr().err
    assert main(["replay", "move", "--library", str(lib_path)]) == 2
    assert "house/move has no recording" in capsys.readouterr().err
    with Library(lib_path) as lib:
        lib.save_action("garden", MOVE)
        bag = lib.recordings_dir / "house__move.bag"
        lib.add_recording("house", "move", bag)
    assert main(["replay", "move", "--library", str(lib_path)]) == 2
    assert "in the domains ['garden', 'house']; choose one with --domain" in capsys.readouterr().err
    assert main(["replay", "move", "--library", str(lib_path), "--domain", "house"]) == 2
    assert f"the recording {bag.resolve()} is missing" in capsys.readouterr().err
    _bag(bag)
    assert main(["replay", "move", "--library", str(lib_path), "--domain", "house", "--recording", "3"]) == 2
    assert "--recording 3: house/move has 1 (0 to 0)" in capsys.readouterr().err
    assert main(["replay", "move", "--library", str(lib_path), "--domain", "house", "--rate", "0"]) == 2
    assert "--rate must be more than 0" in capsys.readouterr().err
    assert main(["replay", "move", "--library", str(lib_path), "--domain", "house", "--print"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == [str(bag.resolve()), f"rosbag play {bag.resolve()} /robot/joint_states:=/replay/robot/joint_states"]
