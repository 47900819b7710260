"""Regenerate the README's two images: a plot of the ``recover`` scenario and a replay screenshot.

    .venv/bin/python scripts/readme_images.py        # writes docs/images/recover.png, docs/images/replay.png

The plot is the ``--plot`` figure of ``wip-pin simulate --scenario recover`` on the default robot. The
screenshot is the standalone replay of ``wip-pin simulate --scenario drive`` with ``--follow``, in
Debian's headless chromium (tests/browser.py's flags), 1.5 s into the run. ``tests/test_readme_images.py``
regenerates both and fails when the committed ones are stale.
"""

from __future__ import annotations

import io
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
IMAGES = ROOT / "docs" / "images"
PLOT = IMAGES / "recover.png"
SCREENSHOT = IMAGES / "replay.png"
#: Time of the screenshot in the drive run [s] (accelerating, the pitch visible).
SCREENSHOT_TIME = 1.5
#: Size of the screenshot [px].
VIEWPORT = {"width": 960, "height": 540}


def render_plot() -> np.ndarray:
    """The recover run's figure as an (H, W, 3) uint8 array."""
    import wip_pin
    from wip_pin.simulation.plotting import build_figure
    from wip_pin.simulation.scenarios import get_scenario, run_scenario

    wip = wip_pin.load_wip(wip_pin.WipParameters.default())
    trajectory, _ = run_scenario(wip, get_scenario("recover"))
    buffer = io.BytesIO()
    build_figure(trajectory).savefig(buffer, format="png", metadata={"Software": None})
    return _pixels(buffer.getvalue())


def render_screenshot() -> np.ndarray:
    """The drive run's replay (camera following the robot) in chromium, as an (H, W, 3) uint8 array."""
    sys.path.insert(0, str(ROOT / "tests"))
    from helpers.browser import launch_chromium

    import wip_pin
    from wip_pin.simulation.scenarios import get_scenario, run_scenario
    from wip_pin.viewer import SceneOptions, export_html

    wip = wip_pin.load_wip(wip_pin.WipParameters.default())
    trajectory, _ = run_scenario(wip, get_scenario("drive"))
    with tempfile.TemporaryDirectory() as directory:
        html = Path(directory) / "drive.html"
        export_html(trajectory, html, options=SceneOptions(follow=True), title="WIP replay: drive")
        with launch_chromium() as browser:
            page = browser.new_context(viewport=VIEWPORT, device_scale_factor=1).new_page()
            page.goto(html.as_uri(), wait_until="load", timeout=60_000)
            page.wait_for_function("typeof viewer !== 'undefined' && viewer.animator !== undefined", timeout=60_000)
            page.evaluate(f"viewer.animator.play(); viewer.animator.pause(); viewer.animator.seek({SCREENSHOT_TIME!r})")
            page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
            return _pixels(page.screenshot(type="png"))


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def save(pixels: np.ndarray, path: Path) -> None:
    """Write an RGB array as PNG (no timestamp or version in it)."""
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(pixels).save(path, format="PNG", optimize=True)


def main() -> int:
    """Write both images."""
    save(render_plot(), PLOT)
    print(f"wrote {PLOT.relative_to(ROOT)}")
    save(render_screenshot(), SCREENSHOT)
    print(f"wrote {SCREENSHOT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
