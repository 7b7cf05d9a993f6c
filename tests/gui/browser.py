"""Headless Chromium for GUI tests: Debian's chromium-headless-shell driven by pip playwright.

``playwright install`` cannot download here, so the browser comes from apt and is passed as
``executable_path``. Flags keep it off the network and on software GL.
"""

from __future__ import annotations

import shutil
from pathlib import Path

CHROME_CANDIDATES = [
    "/usr/bin/chromium-headless-shell",
    "/usr/lib/chromium/chromium-headless-shell",
    "/usr/bin/chromium",
]
CHROME_ARGS = [
    "--use-gl=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]


def chrome_path() -> str | None:
    for c in CHROME_CANDIDATES:
        if Path(c).exists():
            return c
    return shutil.which("chromium-headless-shell")


def open_page(playwright, url: str, viewport=(1280, 800)):  # type: ignore[no-untyped-def]
    """Launch the browser, open ``url`` and wait until viser has connected. Returns (browser, page)."""
    browser = playwright.chromium.launch(executable_path=chrome_path(), args=CHROME_ARGS)
    page = browser.new_page(viewport={"width": viewport[0], "height": viewport[1]})
    page.goto(url)
    page.wait_for_function("!document.body.innerText.includes('Connecting...')", timeout=60_000)
    return browser, page


def scene_nodes(page) -> list[str]:  # type: ignore[no-untyped-def]
    """Names of the scene nodes the browser has (viser's client-side registry)."""
    return page.evaluate("() => Object.keys((window.__viserMutable || {}).nodeRefFromName || {})")


# ---------------------------------------------------------------- real mouse drags on a gizmo
#: JS: screen pixels of points given in a scene node's local frame (three.js projection with the
#: browser's own camera, so the figure is exactly what the user sees).
_PROJECT_JS = """([name, pts]) => {
  const m = window.__viserMutable, cam = m.camera, ref = m.nodeRefFromName[name];
  const obj = ref && (ref.isObject3D ? ref : ref.current);
  if (!obj) return null;
  cam.updateMatrixWorld(); obj.updateWorldMatrix(true, false);
  const V = cam.position.constructor, r = m.canvas.getBoundingClientRect();
  return pts.map(p => { const v = obj.localToWorld(new V(p[0], p[1], p[2])).project(cam);
    return [r.left + (v.x + 1) / 2 * r.width, r.top + (1 - v.y) / 2 * r.height]; });
}"""


def project(page, node: str, points_local) -> list[tuple[float, float]]:  # type: ignore[no-untyped-def]
    """Page pixels of ``points_local`` (in ``node``'s frame) as the browser's camera sees them."""
    out = page.evaluate(_PROJECT_JS, [node, [list(map(float, p)) for p in points_local]])
    if out is None:
        raise AssertionError(f"scene node {node} is not in the browser yet")
    return [tuple(p) for p in out]


def aim_camera(client, target, offset=(0.3, -0.4, 0.25)) -> None:  # type: ignore[no-untyped-def]
    """Put one client's camera at a known oblique pose looking at ``target`` (all 3 gizmo arrows visible)."""
    client.camera.up_direction = (0.0, 0.0, 1.0)
    client.camera.position = tuple(t + o for t, o in zip(target, offset))
    client.camera.look_at = tuple(target)


_CAMERA_JS = """(name) => {
  const m = window.__viserMutable, cam = m.camera, ref = m.nodeRefFromName[name];
  const obj = ref && (ref.isObject3D ? ref : ref.current);
  if (!cam || !obj) return null;
  cam.updateMatrixWorld(); obj.updateWorldMatrix(true, false);
  const p = obj.getWorldPosition(cam.position.clone());
  return [cam.position.x, cam.position.y, cam.position.z, cam.position.distanceTo(p)];
}"""


def wait_camera(page, node: str, distance: float, timeout: float = 90.0) -> None:  # type: ignore[no-untyped-def]
    """Wait until the browser's camera is ``distance`` m from ``node`` and has stopped moving.

    Why: a camera set from the server (:func:`aim_camera`, a view button) reaches the page with a
    delay and may glide there over several frames; a drag projected before it has arrived
    presses on empty table (seen under load, when a frame takes a second).
    """
    import math
    import time

    t0, last = time.monotonic(), None
    while True:
        now = page.evaluate(_CAMERA_JS, node)
        if now is not None and last is not None and abs(now[3] - distance) < 0.005:
            if math.dist(now[:3], last[:3]) < 1e-4:
                return
        assert time.monotonic() - t0 < timeout, f"the browser's camera never settled {distance} m from {node}: {now}"
        last = now
        time.sleep(0.3)


def drag_gizmo_axis(
    page,
    node: str,
    axis: int,
    distance: float,
    scale: float,
    grab: float = 0.9,  # type: ignore[no-untyped-def]
    steps: int = 5,
) -> None:
    """A real mouse drag of the gizmo's ``axis`` arrow (0=x, 1=y, 2=z of its own frame) by ``distance`` m.

    The mouse presses on the arrow at ``grab`` × its length and is released over where that point
    of the arrow must end up: the translate handle keeps the grabbed point under the cursor.
    """
    import time

    a0 = [0.0, 0.0, 0.0]
    a0[axis] = grab * scale
    a1 = list(a0)
    a1[axis] += distance
    (x0, y0), (x1, y1) = project(page, node, [a0, a1])
    page.mouse.move(x0, y0)
    time.sleep(0.2)  # let the hover highlight the handle (pointer-over picks it)
    page.mouse.down()
    for k in range(1, steps + 1):
        page.mouse.move(x0 + (x1 - x0) * k / steps, y0 + (y1 - y0) * k / steps)  # input waits for a frame
    time.sleep(0.2)
    page.mouse.up()


def drag_gizmo_world(page, node: str, wxyz, delta, scale: float) -> int:  # type: ignore[no-untyped-def]
    """Move the gizmo (orientation ``wxyz`` in the world) by ``delta`` world metres: one real drag per
    local axis that has a component of ``delta`` (the translate arrows follow the gizmo's own axes).
    Returns the number of drags (each one ends with a release the server sees)."""
    import numpy as np

    w, x, y, z = (float(c) for c in wxyz)
    rot = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    local = rot.T @ np.asarray(delta, float)
    drags = 0
    for i, d in enumerate(local):
        if abs(d) > 1e-4:
            drag_gizmo_axis(page, node, i, float(d), scale)
            drags += 1
    return drags


# ---------------------------------------------------------------- panel widgets, as a user uses them
def click(page, name: str, timeout: float = 30_000) -> None:  # type: ignore[no-untyped-def]
    """Click the visible button called ``name``."""
    page.get_by_role("button", name=name, exact=True).locator("visible=true").first.click(timeout=timeout)


def tab(page, name: str) -> None:  # type: ignore[no-untyped-def]
    page.get_by_role("tab", name=name).locator("visible=true").first.click(timeout=30_000)


def field(page, label: str):  # type: ignore[no-untyped-def]
    """viser's input next to the visible ``label`` (its <label for> does not match the input's id)."""
    lab = page.locator("label", has_text=label).locator("visible=true").first
    return lab.locator("xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]").locator("input").first


def choose(page, label: str, option: str) -> None:  # type: ignore[no-untyped-def]
    """Pick ``option`` in the visible dropdown labelled ``label`` (open it, click the option)."""
    box = field(page, label)
    if box.input_value() == option:
        return
    box.click()
    page.get_by_role("option", name=option, exact=True).locator("visible=true").first.click(timeout=10_000)
    page.wait_for_function("([el, v]) => el.value === v", arg=[box.element_handle(), option], timeout=10_000)


def wait_for(pred, timeout: float = 20.0, what: str = "condition") -> None:  # type: ignore[no-untyped-def]
    """Poll ``pred`` until true (the browser and the server work in their own threads)."""
    import time

    t0 = time.monotonic()
    while not pred():
        assert time.monotonic() - t0 < timeout, f"timed out waiting for {what}"
        time.sleep(0.05)


# ---------------------------------------------------------------- labels as the page draws them
#: JS: page-pixel boxes (left, top, right, bottom) of viser labels, from the browser's own camera
#: and font. viser draws a screen-size label with a 12 CSS px em in its system font stack, its
#: background the text's advance width plus 0.2 line heights, anchored at its bottom centre
#: (viser/client/src/label: LabelRenderer.tsx, labelLayout.ts, GlyphAtlas.ts).
_LABEL_BOXES_JS = """(labels) => {
  const m = window.__viserMutable, cam = m.camera, r = m.canvas.getBoundingClientRect();
  const ctx = document.createElement('canvas').getContext('2d');
  ctx.font = '12px -apple-system, BlinkMacSystemFont, "Segoe UI", "Roboto", "Helvetica Neue", Arial, sans-serif';
  const probe = ctx.measureText('Mgj');
  const lh = probe.fontBoundingBoxAscent + probe.fontBoundingBoxDescent, pad = 0.2 * lh;
  cam.updateMatrixWorld();
  const out = {};
  for (const [name, text, hang] of labels) {
    const pose = m.nodePoseData[name];
    let parent = name.slice(0, name.lastIndexOf('/'));
    while (parent && !m.nodeRefFromName[parent]) parent = parent.slice(0, parent.lastIndexOf('/'));
    const pref = m.nodeRefFromName[parent || ''];
    const pobj = pref && (pref.isObject3D ? pref : pref.current);
    if (!pose || !pobj) { out[name] = null; continue; }
    pobj.updateWorldMatrix(true, false);
    const v = new cam.position.constructor(...pose.position).applyMatrix4(pobj.matrixWorld).project(cam);
    const x = r.left + (v.x + 1) / 2 * r.width, y = r.top + (1 - v.y) / 2 * r.height;
    const w = ctx.measureText(text).width + pad, h = lh + pad;
    out[name] = hang ? [x - w / 2, y, x + w / 2, y + h] : [x - w / 2, y - h, x + w / 2, y];
  }
  return out;
}"""


def label_boxes(
    page, labels: dict[str, str], hanging: dict[str, str] | None = None
) -> dict[str, tuple[float, float, float, float]]:  # type: ignore[no-untyped-def]
    """Page-pixel boxes of the labels ``{scene node: text}`` as the browser draws them now
    (anchored at their bottom centre; ``hanging`` ones at their top centre)."""
    rows = [[n, t, False] for n, t in labels.items()] + [[n, t, True] for n, t in (hanging or {}).items()]
    out = page.evaluate(_LABEL_BOXES_JS, rows)
    missing = sorted(n for n, b in out.items() if b is None)
    if missing:
        raise AssertionError(f"labels not in the browser yet: {missing}")
    return {n: tuple(b) for n, b in out.items()}


def overlapping_labels(boxes: dict[str, tuple[float, float, float, float]]) -> list[tuple[str, str]]:
    """Pairs of label boxes that overlap (touching edges do not count)."""
    names = sorted(boxes)
    out = []
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            p, q = boxes[a], boxes[b]
            if p[0] < q[2] and q[0] < p[2] and p[1] < q[3] and q[1] < p[3]:
                out.append((a, b))
    return out
