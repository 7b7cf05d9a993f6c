#!/usr/bin/env python3
"""GUI under load (issue 8): N browser clients on one GUI while M plan executions run back to back.

Setup: a private roscore, ``sim.launch`` in sim-time mode (as fast as the CPU allows) with one BASE
on posA, ``perception.launch``, and the GUI wired as ``rosrun iropro_baxter gui`` does (RosRobotIO,
perception, Planner, RosLink) in this process. The action is taught once through the controller
(the calls the Demonstration tab's buttons and gizmo make), then executions alternate the BASE
between posB and posA: each one is "open problem, detect, solve, Execute (autonomous)" through the
same controller calls and job runner as the Problems tab's buttons (each execution's job has its
own title, "Executing plan k"). The clients are only read, never clicked: on a loaded 2-core
machine a click can wait minutes for a software-GL frame.

Measured: per-execution solve and execution time (wall and sim), success; after each execution,
whether every client is still connected and its status line (always on screen) shows what the
server's does: "Robot: connected, enabled" and "Executing plan k: done";
websocket frames per client; the GUI process's CPU and RSS (sampled every second).
Run: ``.venv/bin/python benchmarks/bench_gui_load.py [--executions 20] [--clients 5]``.
"""

from __future__ import annotations

import argparse
import math
import shutil
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "gui"), str(ROOT / "tests" / "gui"), str(ROOT / "tests" / "ros")]

from browser import CHROME_ARGS, chrome_path  # noqa: E402

SCENE = """objects:
  - {name: base1, type: BASE, at: posA}
seed: 0
"""
TICK = 100  # Linux clock ticks per second (/proc/self/stat)


class ProcStats:
    """CPU seconds and RSS of this process, sampled every second in a thread."""

    def __init__(self) -> None:
        self.rss: list[float] = []
        self._stop = threading.Event()
        threading.Thread(target=self._loop, daemon=True).start()

    @staticmethod
    def cpu() -> float:
        f = Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()
        return (int(f[11]) + int(f[12])) / TICK

    @staticmethod
    def rss_mib() -> float:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
        return 0.0

    def _loop(self) -> None:
        while not self._stop.wait(1.0):
            self.rss.append(self.rss_mib())

    def stop(self) -> None:
        self._stop.set()


class Client:
    """One headless browser on the GUI, counting websocket frames."""

    def __init__(self, p, url: str, viewport: tuple[int, int]) -> None:  # type: ignore[no-untyped-def]
        self.browser = p.chromium.launch(executable_path=chrome_path(), args=CHROME_ARGS)
        self.page = self.browser.new_page(viewport={"width": viewport[0], "height": viewport[1]})
        self.frames = 0
        self.page.on("websocket", lambda ws: ws.on("framereceived", self._frame))
        self.page.goto(url)
        self.page.wait_for_function("!document.body.innerText.includes('Connecting...')", timeout=120_000)

    def _frame(self, _payload) -> None:  # type: ignore[no-untyped-def]
        self.frames += 1

    def shows(self, *texts: str) -> tuple[bool, bool]:
        """(connected, every text is on the page)."""
        body = self.page.evaluate("() => document.body.innerText")
        return "Connecting..." not in body, all(t in body for t in texts)


def teach(app, ctl) -> str:  # type: ignore[no-untyped-def]
    """Teach base1 posA → posM with the right (suction) arm through the controller, as the tab does."""
    from iropro_baxter.core.geometry import top_down
    from iropro_baxter.core.tabletop import TABLE
    from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS
    from iropro_testbed.sim_tools import ground_truth

    ed, q = ctl.actions_ed, top_down(0.0)

    def job(title: str, fn) -> None:  # type: ignore[no-untyped-def]
        j = app.jobs.submit(title, lambda _j: fn())
        assert j.wait(300) and j.state == "done" and j.result is not False, (title, j.error, ctl.message("demo"))

    assert ctl.create_domain("load"), ctl.message("domains")
    job("start", lambda: ed.start_demo("move", "right"))
    o = ground_truth()["objects"]["base1"]
    (x, y, z), dz = o["position"], o["dims"][2]
    top = z + dz / 2
    here = ctl.teacher.io.endpoint_pose("right")[0]
    for target in ((x, y, here[2]), (x, y, top + 0.10), (x, y, top)):
        job("move", lambda t=target: ed.teleop(t, q))
    job("save", lambda: ed.save_pose())
    job("close", lambda: ed.gripper(True))
    mx, my = DEFAULT_POSITIONS["posM"]
    place = TABLE.top_z + dz + 0.005
    for target in ((x, y, top + 0.10), (mx, my, place + 0.10), (mx, my, place)):
        job("move", lambda t=target: ed.teleop(t, q))
    job("save", lambda: ed.save_pose())
    job("open", lambda: ed.gripper(False))
    job("move", lambda: ed.teleop((mx, my, place + 0.12), q))
    job("finish", lambda: ed.finish_demo())
    return ed.name


def run(executions: int, n_clients: int, robot_model: bool, viewport: tuple[int, int]) -> None:
    import rospy
    import rosservice
    import simfixtures
    from playwright.sync_api import sync_playwright

    from iropro_gui.app import GuiApp, GuiConfig, attach_panels, build_controller
    from iropro_gui.ros_link import RosLink
    from iropro_testbed.ground_truth_world import DEFAULT_POSITIONS
    from iropro_testbed.rosproc import PrivateMaster, Proc, wait_until
    from iropro_testbed.sim_tools import ground_truth

    tmp = Path(tempfile.mkdtemp(prefix="bench_gui_load_"))
    (tmp / "scene.yaml").write_text(SCENE)
    stats = ProcStats()
    rows: list[tuple] = []
    with PrivateMaster(tmp / "ros") as master:
        master.export()
        rospy.init_node("bench_gui_load", anonymous=True, disable_signals=True)
        sim = simfixtures.launch_sim(master.env, tmp / "sim.log", scene=str(tmp / "scene.yaml"), sim_time="true")
        per = Proc(["roslaunch", "--wait", "iropro_baxter", "perception.launch"], master.env, tmp / "perception.log")
        app = ctl = None
        try:
            wait_until(lambda: "/iropro/detect" in set(rosservice.get_service_list() or []), 90.0, "/iropro/detect")
            from rosgraph_msgs.msg import Clock

            sim_now = [0.0]
            rospy.Subscriber("/clock", Clock, lambda m: sim_now.__setitem__(0, m.clock.to_sec()), queue_size=1)
            ctl = build_controller(tmp / "library.db")
            app = GuiApp(GuiConfig(port=0), with_robot_model=robot_model)
            link = RosLink(app)
            threading.Thread(target=link.spin, daemon=True).start()
            attach_panels(app, ctl)
            t0 = time.monotonic()
            name = teach(app, ctl)
            print(f"taught {name} in {time.monotonic() - t0:.0f} s", file=sys.stderr, flush=True)
            pe = ctl.problems_ed
            for goal in ("posB", "posA"):  # two problems the executions alternate between
                pe.new()
                assert pe.detect(), ctl.message("problem")
                base = next(n for n, t in pe.draft.objects.items() if t == "base")  # type: ignore[union-attr]
                assert pe.add_goal(base, False, "on", goal), ctl.message("goals")
            problems = pe.names()
            with sync_playwright() as p:
                clients = []
                for i in range(n_clients):
                    clients.append(Client(p, f"http://127.0.0.1:{app.port}", viewport))
                    print(f"client {i + 1} connected", file=sys.stderr, flush=True)
                wait_until(lambda: len(app.server.get_clients()) == n_clients, 60.0, "all clients to register")
                frames0 = [c.frames for c in clients]
                cpu0, w0 = stats.cpu(), time.monotonic()
                for k in range(executions):
                    prob = problems[k % 2]
                    target = "posB" if k % 2 == 0 else "posA"
                    pe.open(prob)
                    ts = time.monotonic()
                    ok_solve = app.jobs.submit("detect+solve", lambda j: pe.detect() and pe.solve("ff")).wait(120)
                    t_solve = time.monotonic() - ts
                    lines = pe.plan_lines()
                    te, se = time.monotonic(), sim_now[0]
                    job = app.jobs.submit(f"Executing plan {k + 1}", lambda j: pe.execute(j, False, "ff"))
                    job.wait(600)
                    t_exec, s_exec = time.monotonic() - te, sim_now[0] - se
                    gt = ground_truth()["objects"]["base1"]["position"]
                    off = math.dist(gt[:2], DEFAULT_POSITIONS[target])
                    ok = ok_solve and job.result is True and off < 0.03
                    why = (
                        ""
                        if ok
                        else (
                            f"{job.state} {job.error} {ctl.message('execution')}".strip()[:120]
                            + f"; base {100 * off:.1f} cm from {target}"
                        )
                    )
                    want = ["Robot: connected, enabled", f"Executing plan {k + 1}: {job.state}"]
                    tc = time.monotonic()
                    seen = [c.shows(*want) for c in clients]
                    while not all(s[0] and s[1] for s in seen) and time.monotonic() - tc < 15.0:
                        time.sleep(0.2)  # how long until every page shows the server's state
                        seen = [c.shows(*want) for c in clients]
                    lag = time.monotonic() - tc
                    rows.append(
                        (
                            k + 1,
                            target,
                            len(lines),
                            t_solve,
                            t_exec,
                            s_exec,
                            ok,
                            sum(s[0] for s in seen),
                            sum(s[1] for s in seen),
                            lag,
                            why,
                        )
                    )
                    print(
                        f"execution {k + 1}/{executions}: {'ok' if ok else 'FAILED'} in {t_exec:.1f} s "
                        f"(sim {s_exec:.1f} s); clients connected {rows[-1][7]}/{n_clients}, consistent "
                        f"{rows[-1][8]}/{n_clients}",
                        file=sys.stderr,
                        flush=True,
                    )
                wall, cpu = time.monotonic() - w0, stats.cpu() - cpu0
                fps = [(c.frames - f0) / wall for c, f0 in zip(clients, frames0)]
                for c in clients:
                    c.browser.close()
        finally:
            stats.stop()
            if app is not None:
                app.close()
            if ctl is not None:
                ctl.planner.close()  # type: ignore[attr-defined]
            per.stop()
            sim.stop()
    shutil.rmtree(tmp, ignore_errors=True)  # kept (with the ROS logs) only when the run failed
    print(
        "| # | goal | plan steps | detect+solve s | execute s (wall) | execute s (sim) | ok | clients connected | "
        "clients consistent | all pages updated after |\n|---|---|---|---|---|---|---|---|---|---|"
    )
    for r in rows:
        print(
            f"| {r[0]} | base → {r[1]} | {r[2]} | {r[3]:.1f} | {r[4]:.1f} | {r[5]:.1f} | "
            f"{'yes' if r[6] else 'NO: ' + r[10]} | {r[7]}/{n_clients} | {r[8]}/{n_clients} | {r[9]:.1f} s |"
        )
    ex = sorted(r[4] for r in rows)
    print("\n| summary | value |\n|---|---|")
    print(f"| executions ok | {sum(r[6] for r in rows)}/{len(rows)} |")
    print(
        f"| execution time (wall) median / p95 / max | {statistics.median(ex):.1f} / "
        f"{ex[min(len(ex) - 1, int(0.95 * len(ex)))]:.1f} / {ex[-1]:.1f} s |"
    )
    print(f"| clients connected after every execution | {all(r[7] == n_clients for r in rows)} |")
    print(
        f"| clients consistent with the server after every execution | {all(r[8] == n_clients for r in rows)} "
        f"(all pages updated within {max(r[9] for r in rows):.1f} s, median {statistics.median(r[9] for r in rows):.1f} s) |"
    )
    print(f"| websocket frames per client (mean over the run) | {', '.join(f'{f:.1f}' for f in fps)} Hz |")
    print(f"| GUI process CPU (whole process, incl. rospy, planner client) | {100 * cpu / wall:.0f} % of one core |")
    print(
        f"| GUI process RSS start / peak / end | {stats.rss[0]:.0f} / {max(stats.rss):.0f} / {stats.rss[-1]:.0f} MiB |"
    )
    print(
        f"| run | {len(rows)} executions, {n_clients} clients, {wall:.0f} s, robot model "
        f"{'on' if robot_model else 'off'}, viewport {viewport[0]}x{viewport[1]} |"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--executions", type=int, default=20)
    ap.add_argument("--clients", type=int, default=5)
    ap.add_argument(
        "--no-robot-model",
        action="store_true",
        help="no Baxter meshes in the pages (software WebGL on a small machine)",
    )
    ap.add_argument("--viewport", default="320x240")
    a = ap.parse_args()
    if chrome_path() is None:
        raise SystemExit("chromium-headless-shell is not installed (make setup)")
    run(a.executions, a.clients, not a.no_robot_model, tuple(int(v) for v in a.viewport.split("x")))  # type: ignore[arg-type]


if __name__ == "__main__":
    main()
