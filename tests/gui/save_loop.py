"""A GUI library process that saves without pause (killed with SIGKILL by test_gui_faults.py).

Run as ``python save_loop.py LIBRARY``: the real controller and problem editor over the fake robot
world create problem after problem, two goals each (every goal added is one library commit,
written by the editor exactly as the Problems tab does). After each commit returns it prints
``committed <problem> <goals>`` so the test knows the last state that must survive the kill.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent / "actions"), str(HERE.parents[1] / "gui"), str(HERE.parents[1])]

from teachkit_fakes import FakeRobotWorld  # noqa: E402

from iropro_baxter.api import Teacher  # noqa: E402
from iropro_gui.controller import Controller  # noqa: E402
from iropro_gui.library_proxy import ThreadLocalLibrary  # noqa: E402
from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS  # noqa: E402

USER = "saver"
GOALS = (("base1", "posM"), ("cube1", "posB"))


def main(path: str) -> None:
    world = FakeRobotWorld({"base1": ("base", DEFAULT_POSITIONS["posA"]), "cube1": ("cube", DEFAULT_POSITIONS["posC"])})
    lib = ThreadLocalLibrary(path)
    ctl = Controller(lib, Teacher(lib, world, world), planner=None)
    if USER not in ctl.domains():
        assert ctl.create_domain(USER), ctl.message("domains")
    assert ctl.select_domain(USER)
    pe = ctl.problems_ed
    while True:
        pe.new()
        assert pe.detect(), ctl.message("problem")
        for k, (obj, where) in enumerate(GOALS, 1):
            assert pe.add_goal(obj, False, "on", where), ctl.message("goals")
            print(f"committed {pe.draft.name} {k}", flush=True)  # type: ignore[union-attr]


if __name__ == "__main__":
    main(sys.argv[1])
