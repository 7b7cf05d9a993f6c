"""GUI figures for the README: time to first render and joint refresh rate with 2 browser clients.

No ROS: a thread publishes Baxter joint states at 100 Hz into the scene (as RosLink does); two
headless Chromium pages count how often the left_s0 link's transform changes in the browser.
Run: ``.venv/bin/python benchmarks/bench_gui.py`` (prints a table).
"""

from __future__ import annotations

import math
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "gui"), str(ROOT / "tests" / "gui")]

from browser import CHROME_ARGS, chrome_path  # noqa: E402

COUNT_JS = """async (secs) => {
  const reg = window.__viserMutable.nodeRefFromName;
  let obj = null;
  const give_up = performance.now() + 20000;
  while (!obj && performance.now() < give_up) {   // the node mounts a few frames after it is registered
    const name = Object.keys(reg).find(k => k.endsWith('/left_upper_shoulder') && reg[k]);
    if (name) obj = reg[name].quaternion ? reg[name] : reg[name].current;   // the Object3D (or a ref to it)
    if (!obj) await new Promise(r => setTimeout(r, 50));
  }
  if (!obj) return -1;
  let last = null, n = 0;
  const t0 = performance.now();
  while (performance.now() - t0 < secs * 1000) {
    await new Promise(r => setTimeout(r, 10));   // not requestAnimationFrame: background tabs get none
    const q = obj.quaternion.toArray().join(',');
    if (q !== last) { n++; last = q; }
  }
  return n / secs;
}"""


def main(seconds: float = 5.0) -> None:
    from playwright.sync_api import sync_playwright

    from iropro_gui.app import GuiApp, GuiConfig

    app = GuiApp(GuiConfig(port=0))
    stop = threading.Event()

    def publish() -> None:  # 100 Hz, like /robot/joint_states
        t0 = time.monotonic()
        while not stop.is_set():
            app.scene.set_joints(["left_s0"], [0.5 * math.sin(time.monotonic() - t0)])
            time.sleep(0.01)

    threading.Thread(target=publish, daemon=True).start()
    rows = []
    with sync_playwright() as p:
        browsers, pages = [], []
        for i in range(2):  # one browser each: a background tab's timers are throttled
            browser = p.chromium.launch(executable_path=chrome_path(), args=CHROME_ARGS)
            browsers.append(browser)
            page = browser.new_page(viewport={"width": 480, "height": 360})  # small: software GL on 2 cores
            t0 = time.monotonic()
            page.goto(f"http://127.0.0.1:{app.port}")
            page.get_by_role("button", name="STOP").wait_for(timeout=60_000)
            t_panel = time.monotonic() - t0
            page.wait_for_function("() => Object.keys((window.__viserMutable||{}).nodeRefFromName||{})"
                                   ".some(n => n.endsWith('/left_upper_shoulder'))", timeout=120_000)
            rows.append((f"client {i + 1}: page → panel shown", f"{t_panel:.2f} s"))
            print(f"client {i + 1}: panel after {t_panel:.2f} s", file=sys.stderr, flush=True)
            rows.append((f"client {i + 1}: page → robot in scene", f"{time.monotonic() - t0:.2f} s"))
            pages.append(page)
        results: list[float] = [0.0, 0.0]

        for i, page in enumerate(pages):  # one after the other, but both clients stay connected
            print(f"client {i + 1}: counting joint updates for {seconds} s", file=sys.stderr, flush=True)
            results[i] = page.evaluate(COUNT_JS, seconds)
            rows.append((f"client {i + 1}: joint updates seen in browser", f"{results[i]:.1f} Hz"))
        for b in browsers:
            b.close()
    stop.set()
    rows.append(("server pushes (render thread)", f"{app.scene.renders} total"))
    app.close()
    w = max(len(r[0]) for r in rows)
    print(f"{'measure'.ljust(w)} | value\n{'-' * w}-+------")
    for k, v in rows:
        print(f"{k.ljust(w)} | {v}")


if __name__ == "__main__":
    main()
