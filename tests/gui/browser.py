"""Headless Chromium for GUI tests: Debian's chromium-headless-shell driven by pip playwright.

``playwright install`` cannot download here, so the browser comes from apt and is passed as
``executable_path``. Flags keep it off the network and on software GL.
"""

from __future__ import annotations

import shutil
from pathlib import Path

CHROME_CANDIDATES = ["/usr/bin/chromium-headless-shell", "/usr/lib/chromium/chromium-headless-shell",
                     "/usr/bin/chromium"]
CHROME_ARGS = ["--use-gl=swiftshader", "--enable-unsafe-swiftshader", "--no-sandbox", "--disable-gpu",
               "--disable-background-networking", "--disable-component-update", "--disable-sync",
               "--no-first-run", "--disable-quic"]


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
