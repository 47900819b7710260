"""Debian's headless chromium, driven from Python playwright, for the viewer's browser tests.

Never a downloaded browser: ``.ci/run`` installs Debian's ``chromium``
(``apt-get install -y chromium``) and :func:`launch_chromium` fails, with
that hint, when it is missing. Each launch gets a fresh profile directory and
the flags chromium needs here: ``--no-sandbox`` (CI runs as root),
``--enable-unsafe-swiftshader`` (software WebGL), and no background
networking, so that the only requests a page makes are its own. playwright
gives every launch a fresh temporary profile.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

#: Debian's chromium (package ``chromium``).
CHROMIUM = Path("/usr/bin/chromium")
#: Flags: see the module docstring.
CHROMIUM_ARGS = (
    "--no-sandbox",
    "--enable-unsafe-swiftshader",
    "--use-angle=swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-default-apps",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-features=Translate,OptimizationHints,MediaRouter",
)
#: Viewport of every test page [px] (16:9, the aspect the replay frames for).
VIEWPORT = {"width": 800, "height": 450}
#: How long a page may take to build its meshcat scene on a loaded 2-core machine [ms].
PAGE_TIMEOUT = 30_000


def require_chromium() -> Path:
    """The chromium binary, or a test failure (not a skip) saying how to install it."""
    if not CHROMIUM.is_file():
        pytest.fail(
            f"{CHROMIUM} not found: the browser tests need Debian's chromium "
            "(apt-get update && apt-get install -y chromium); never 'playwright install'"
        )
    return CHROMIUM


@contextlib.contextmanager
def launch_chromium() -> Iterator[object]:
    """A headless chromium browser (playwright ``Browser``), closed afterwards."""
    executable = require_chromium()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        # playwright gives every launch a fresh temporary profile (it refuses
        # --user-data-dir) and removes it on close.
        browser = playwright.chromium.launch(executable_path=str(executable), headless=True, args=list(CHROMIUM_ARGS))
        try:
            yield browser
        finally:
            browser.close()


def open_page(browser, url: str, requests: list[str] | None = None):
    """A new page at ``url``, its meshcat ``viewer`` ready; URLs it requests go to ``requests``."""
    context = browser.new_context(viewport=VIEWPORT, device_scale_factor=1)
    page = context.new_page()
    if requests is not None:
        page.on("request", lambda request: requests.append(request.url))
    page.goto(url, wait_until="load", timeout=PAGE_TIMEOUT)
    page.wait_for_function("typeof viewer !== 'undefined' && viewer.scene_tree !== undefined", timeout=PAGE_TIMEOUT)
    return page


def screenshot(page) -> np.ndarray:
    """The page's pixels as an (H, W, 3) uint8 array, after the next rendered frame."""
    import io

    from PIL import Image

    page.evaluate("() => new Promise(resolve => requestAnimationFrame(() => requestAnimationFrame(resolve)))")
    return np.asarray(Image.open(io.BytesIO(page.screenshot(type="png"))).convert("RGB"))
