#!/usr/bin/env python3
"""GUI figures for the README: time to first render, and how fast the Baxter in the browser follows
/robot/joint_states with 2 clients connected (issue: ">= 25 Hz in the browser").

Setup: a private roscore, ``sim.launch`` (wall-clock mode) and a helper node swinging both arms at
20 Hz command rate; the GUI (GuiApp + RosLink, as ``rosrun iropro_baxter gui``) runs in this
process; two headless Chromium browsers (one each: a background tab's timers are throttled) open
it. Measured per client over ``--seconds`` while the arms move:

* websocket frames received (playwright ``framereceived``): what the server delivers;
* joint updates applied in the page's three.js scene (a link's quaternion changes), i.e. what the
  user's robot model shows;
* requestAnimationFrame rate: how often the page can redraw (software WebGL here, so this is a
  floor: a real GPU draws at the display rate).

``--source synthetic`` skips ROS and feeds the scene from a 100 Hz thread instead (quick check).
Run: ``.venv/bin/python benchmarks/bench_gui.py [--seconds 20]`` (prints a table).
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "gui"), str(ROOT / "tests" / "gui")]

from browser import CHROME_ARGS, chrome_path  # noqa: E402

#: Installed before the page's scripts: counts animation frames from the first paint on.
RAF_JS = """window.__rafCount = 0; (function tick() { window.__rafCount++; requestAnimationFrame(tick); })();"""

#: Starts counting changes of the left shoulder link's orientation (setTimeout polling, 100 Hz).
VIEWPORT = (640, 480)  # small: software WebGL on a shared 2-core machine

COUNT_JS = """(secs) => { window.__jointResult = (async () => {
  const reg = window.__viserMutable.nodeRefFromName;
  let obj = null;
  const give_up = performance.now() + 20000;
  while (!obj && performance.now() < give_up) {   // the node mounts a few frames after it is registered
    const name = Object.keys(reg).find(k => k.endsWith('/left_upper_shoulder') && reg[k]);
    if (name) obj = reg[name].quaternion ? reg[name] : reg[name].current;
    if (!obj) await new Promise(r => setTimeout(r, 50));
  }
  if (!obj) return -1;
  let last = null, n = 0;
  const t0 = performance.now(), r0 = window.__rafCount;
  while (performance.now() - t0 < secs * 1000) {
    await new Promise(r => setTimeout(r, 10));
    const q = obj.quaternion.toArray().join(',');
    if (q !== last) { n++; last = q; }
  }
  const dt = (performance.now() - t0) / 1000;
  return [n / dt, (window.__rafCount - r0) / dt];
})(); }"""


class Client:
    """One browser: load timings, then frame counts during the window."""

    def __init__(self, p, url: str, index: int) -> None:  # type: ignore[no-untyped-def]
        self.index = index
        self.browser = p.chromium.launch(executable_path=chrome_path(), args=CHROME_ARGS)
        self.page = self.browser.new_page(viewport={"width": VIEWPORT[0], "height": VIEWPORT[1]})
        self.page.add_init_script(RAF_JS)
        self.frames, self.bytes, self.counting = 0, 0, False
        self.page.on("websocket", self._on_ws)
        t0 = time.monotonic()
        self.page.goto(url)
        self.page.get_by_role("button", name="STOP").wait_for(timeout=60_000)
        self.t_panel = time.monotonic() - t0
        self.page.wait_for_function(
            "() => Object.keys((window.__viserMutable||{}).nodeRefFromName||{})"
            ".some(n => n.endsWith('/left_upper_shoulder'))",
            timeout=180_000,
        )
        self.t_robot = time.monotonic() - t0

    def _on_ws(self, ws) -> None:  # type: ignore[no-untyped-def]
        ws.on("framereceived", self._on_frame)

    def _on_frame(self, payload) -> None:  # type: ignore[no-untyped-def]
        if self.counting:
            self.frames += 1
            self.bytes += len(payload)

    def connected(self) -> bool:
        return not self.page.get_by_text("Connecting...").count()


def _drive(env: dict[str, str]) -> subprocess.Popen:
    code = (
        "import math, rospy\nfrom iropro_baxter.robot import Limb, Robot\nrospy.init_node('bench_gui_drive')\n"
        "Robot().enable(timeout=30.0)\nlimbs = [Limb(s, timeout=30.0) for s in ('left', 'right')]\n"
        "k = 0\nrate = rospy.Rate(20)\nwhile not rospy.is_shutdown():\n    k += 1\n    a = 0.5 * math.sin(k / 20.0)\n"
        "    for l in limbs:\n        g = 1 if l.side == 'left' else -1\n"
        "        l.set_joint_positions({l.side + '_s0': g * a, l.side + '_e1': 1.0 + a, l.side + '_w1': 0.8 - a})\n"
        "    rate.sleep()\n"
    )
    return subprocess.Popen(
        [sys.executable, "-c", code], env=env, cwd=str(ROOT), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )


MESHES = "light"  # --robot-meshes


def measure(seconds: float, source: str) -> list[tuple[str, str]]:
    from playwright.sync_api import sync_playwright

    from iropro_gui.app import GuiApp, GuiConfig

    rows: list[tuple[str, str]] = []
    stop = threading.Event()
    cleanup: list = []
    tmp = tempfile.TemporaryDirectory()
    try:
        t_start = time.monotonic()
        app = GuiApp(GuiConfig(port=0, robot_meshes=MESHES))
        cleanup.insert(0, app.close)
        rows.append(("GUI process: server + Baxter model ready", f"{time.monotonic() - t_start:.2f} s"))
        if source == "sim":
            import rospy
            from sensor_msgs.msg import JointState

            from iropro_gui.ros_link import RosLink
            from iropro_testbed.rosproc import PrivateMaster, first_message, wait_until

            master = PrivateMaster(Path(tmp.name))
            master.__enter__()
            cleanup.insert(0, lambda: master.__exit__(None, None, None))
            import simfixtures

            master.export()
            rospy.init_node("bench_gui", anonymous=True, disable_signals=True)
            sim = simfixtures.launch_sim(master.env, Path(tmp.name) / "sim.log", kinect="false", tf="false")
            cleanup.insert(0, sim.stop)
            link = RosLink(app)
            threading.Thread(target=link.spin, daemon=True).start()
            drv = _drive(master.env)
            cleanup.insert(0, drv.terminate)
            stamps: list[float] = []
            sub = rospy.Subscriber(
                "/robot/joint_states", JointState, lambda m: stamps.append(time.monotonic()), queue_size=100
            )
            wait_until(lambda: first_message("/robot/joint_states", JointState, 0.5) is not None, 60.0, "joint states")
        else:

            def publish() -> None:  # 100 Hz, like /robot/joint_states
                t0 = time.monotonic()
                while not stop.is_set():
                    app.scene.set_joints(["left_s0"], [0.5 * math.sin(time.monotonic() - t0)])
                    time.sleep(0.01)

            threading.Thread(target=publish, daemon=True).start()
        with sync_playwright() as p:
            clients = []
            for i in range(2):
                c = Client(p, f"http://127.0.0.1:{app.port}", i + 1)
                clients.append(c)
                rows.append((f"client {i + 1}: page load → panel shown", f"{c.t_panel:.2f} s"))
                rows.append((f"client {i + 1}: page load → Baxter in the scene", f"{c.t_robot:.2f} s"))
                print(f"client {i + 1}: robot after {c.t_robot:.1f} s", file=sys.stderr, flush=True)
            time.sleep(3.0)  # let both pages settle (mesh loading) before counting
            if source == "sim":
                stamps.clear()
            pushes0, cpu0, t0 = app.scene.renders, time.process_time(), time.monotonic()
            for c in clients:
                c.counting = True
                c.page.evaluate(COUNT_JS, seconds)
            time.sleep(seconds)
            results = [c.page.evaluate("() => window.__jointResult") for c in clients]
            dt = time.monotonic() - t0
            for c in clients:
                c.counting = False
            pushes, cpu = app.scene.renders - pushes0, time.process_time() - cpu0
            if source == "sim":
                sub.unregister()
                rows.append(("/robot/joint_states arriving at the GUI process", f"{len(stamps) / dt:.1f} Hz"))
            rows.append(("joint updates pushed by the GUI server (render thread)", f"{pushes / dt:.1f} Hz"))
            for c, (applied, raf) in zip(clients, results):
                rows.append(
                    (
                        f"client {c.index}: websocket frames received",
                        f"{c.frames / dt:.1f} Hz ({c.bytes / dt / 1024:.0f} KiB/s)",
                    )
                )
                rows.append((f"client {c.index}: joint updates applied in the page", f"{applied:.1f} Hz"))
                rows.append((f"client {c.index}: render frame rate (rAF, software WebGL)", f"{raf:.1f} fps"))
                rows.append((f"client {c.index}: connected at the end", "yes" if c.connected() else "NO"))
            rows.append(("GUI process CPU during the window (whole process)", f"{100 * cpu / dt:.0f} %"))
            rows.append(("window", f"{dt:.1f} s, source: {source}, viewport {VIEWPORT[0]}x{VIEWPORT[1]}"))
            for c in clients:  # (leaving the with-block closes them too, e.g. after an error)
                c.browser.close()
    finally:
        stop.set()
        for fn in cleanup:  # newest first: driver, sim, master, server
            try:
                fn()
            except Exception as e:
                print(f"cleanup: {e}", file=sys.stderr)
        tmp.cleanup()
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--robot-meshes", choices=("light", "full"), default="light")
    ap.add_argument("--source", choices=("sim", "synthetic"), default="sim")
    ap.add_argument("--viewport", default="640x480", help="browser window WIDTHxHEIGHT (software WebGL cost)")
    a = ap.parse_args()
    global VIEWPORT, MESHES
    VIEWPORT = tuple(int(v) for v in a.viewport.split("x"))  # type: ignore[assignment]
    MESHES = a.robot_meshes
    if chrome_path() is None:
        raise SystemExit("chromium-headless-shell is not installed (make setup)")
    sys.path.insert(0, str(ROOT / "tests" / "ros"))
    rows = measure(a.seconds, a.source)
    print(f"robot meshes: {MESHES}\n| measure | value |\n|---|---|")
    for k, v in rows:
        print(f"| {k} | {v} |")


if __name__ == "__main__":
    main()
