"""The Teacher records every demonstration through the DemoRecorder port: started after O1 at a
path beside the library, closed with O2 and attached to the saved action, deleted on cancel, kept
open while a finish is refused; a recorder that cannot start refuses the demonstration in words."""

from __future__ import annotations

from pathlib import Path

import pytest
from teachkit_fakes import FakeRobotWorld
from test_teacher_fake import demo_move

from iropro_baxter.api import Teacher, TeachingError
from iropro_baxter.core.actions.program import BASE
from iropro_baxter.core.errors import IroproRobotError
from iropro_baxter.core.library import Library
from iropro_baxter.core.world import Perceived
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS


class FakeRecording:
    def __init__(self, path: str, before: Perceived) -> None:
        self.path, self.before = Path(path), before
        self.after: Perceived | None = None
        self.discarded = False
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.path.write_text("bag")

    def finish(self, after: Perceived) -> str:
        self.after = after
        return str(self.path)

    def discard(self) -> None:
        self.discarded = True
        self.path.unlink()


class FakeRecorder:
    def __init__(self, fail: str = "") -> None:
        self.started: list[FakeRecording] = []
        self.fail = fail

    def start(self, path: str, arm: str, before: Perceived) -> FakeRecording:
        if self.fail:
            raise IroproRobotError(self.fail)
        self.started.append(FakeRecording(path, before))
        return self.started[-1]


@pytest.fixture
def setup(tmp_path: Path):  # type: ignore[no-untyped-def]
    w = FakeRobotWorld({"base1": ("base", DEFAULT_POSITIONS["posA"])})
    lib = Library(tmp_path / "lib.db")
    lib.create_domain("house")
    rec = FakeRecorder()
    yield w, lib, rec, Teacher(lib, w, w, bags=rec)
    lib.close()


def test_a_demonstration_is_recorded_and_attached_to_its_action(setup, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    w, lib, rec, t = setup
    demo_move(w, t, "posA", "posB")
    (r,) = rec.started
    assert r.path.parent == tmp_path / "lib.bags" and r.path.name.startswith("house__move__")
    assert "base1" in r.before.landmarks and r.after is None
    t.finish()
    assert r.after is not None and r.after.landmarks["base1"].position != r.before.landmarks["base1"].position
    assert lib.recordings("house", "move") == [r.path.resolve()]


def test_a_cancelled_demonstration_leaves_no_recording(setup) -> None:  # type: ignore[no-untyped-def]
    w, lib, rec, t = setup
    t.begin_demonstration("house", "nothing", "right")
    t.save_pose(BASE)
    with pytest.raises(TeachingError, match="not saved: the world looks the same"):
        t.finish()
    assert not rec.started[0].discarded  # a refused finish: the demonstration (and its bag) go on
    t.cancel()
    assert rec.started[0].discarded and not rec.started[0].path.exists()
    assert [a.name for a in lib.actions("house")] == []


def test_a_recorder_that_cannot_start_refuses_the_demonstration(setup) -> None:  # type: ignore[no-untyped-def]
    w, lib, rec, t = setup
    rec.fail = "disk full"
    with pytest.raises(TeachingError, match=r"cannot be recorded to .*lib\.bags.*: disk full; free disk space"):
        t.begin_demonstration("house", "move", "right")
    assert t.demo is None
    rec.fail = ""
    demo_move(w, t, "posA", "posB")  # and a next try works
    t.finish()
    assert len(lib.recordings("house", "move")) == 1
