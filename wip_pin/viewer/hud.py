r"""The replay's caption and heads-up display (t, α, v and the motor torques of the frame on screen).

One implementation for both pages. The scene writes, as properties of the
node :data:`HUD_NODE`, the display's text at every frame (``wip_texts``), the
frame rate (``wip_fps``) and the caption (``wip_caption``); the live player
also writes the frame it shows (``wip_frame``). :data:`OVERLAY_SCRIPT`, run by
the standalone page and by the live page (the server adds it to meshcat's
page), draws the caption and the display from them: the text of the frame
the animation's clip time points at once that time moves (play, seek), else
that of the frame the live player last showed.
"""

from __future__ import annotations

import numpy as np

from wip_pin.simulation.trajectory import Trajectory

#: Node that carries the display's data (under the visualizer's root).
HUD_NODE = "wip_pin/hud"
#: Element ids of the display and of the caption (as written in :data:`OVERLAY_SCRIPT`).
HUD_ID = "wip-hud"
CAPTION_ID = "wip-caption"

OVERLAY_SCRIPT = """(function () {
  var path = ["meshcat", "wip_pin", "hud"];
  function element(id, css) {
    var found = document.getElementById(id);
    if (found) { return found; }
    var made = document.createElement("div");
    made.id = id;
    made.style.cssText = "position: absolute; left: 8px; padding: 4px 8px; color: #222; border-radius: 4px; " +
      "pointer-events: none; background: rgba(255, 255, 255, 0.8); " + css;
    document.body.appendChild(made);
    return made;
  }
  var hud = element("wip-hud", "bottom: 8px; font: 13px monospace; white-space: pre");
  var caption = null, lastTime = null, fromAnimation = false;
  function show() {
    var node = viewer.scene_tree.find(path).object;
    var texts = node.wip_texts || [];
    if (node.wip_caption && caption === null) {
      caption = element("wip-caption", "top: 6px; font: 13px sans-serif; max-width: calc(100% - 280px)");
      if (!caption.textContent) { caption.textContent = node.wip_caption; }
    }
    var actions = viewer.animator && viewer.animator.actions;
    var k = node.wip_frame || 0;
    if (actions && actions.length) {
      var t = actions[0].time;
      if (lastTime !== null && t !== lastTime) { fromAnimation = true; }
      lastTime = t;
      if (fromAnimation) { k = Math.round(t * (node.wip_fps || 30)); }
    }
    if (texts.length) {
      k = Math.max(0, Math.min(texts.length - 1, k));
      hud.textContent = texts[k];
      hud.dataset.frame = k;
    }
    requestAnimationFrame(show);
  }
  requestAnimationFrame(show);
})();"""


def _signed(x: float, digits: int) -> str:
    return f"{x:+.{digits}f}"


def hud_samples(trajectory: Trajectory, times: np.ndarray) -> dict[str, np.ndarray]:
    """t, α, v and the torques at the frame instants (seconds from the start), interpolated."""
    at = float(trajectory.time[0]) + np.asarray(times, dtype=float)
    return {
        "t": at,
        "alpha": np.interp(at, trajectory.time, trajectory.q_paper[:, 3]),
        "v": np.interp(at, trajectory.time, trajectory.nu[:, 1]),
        "tau_left": np.interp(at, trajectory.time, trajectory.tau[:, 0]),
        "tau_right": np.interp(at, trajectory.time, trajectory.tau[:, 1]),
    }


def hud_texts(trajectory: Trajectory, times: np.ndarray) -> list[str]:
    """The display's line at each frame: "t 1.50 s   α +0.067 rad   v +0.525 m/s   τ +0.026 / +0.026 N m"."""
    s = hud_samples(trajectory, times)
    return [
        f"t {t:.2f} s   α {_signed(a, 3)} rad   v {_signed(v, 3)} m/s   τ {_signed(tl, 3)} / {_signed(tr, 3)} N m"
        for t, a, v, tl, tr in zip(s["t"], s["alpha"], s["v"], s["tau_left"], s["tau_right"], strict=True)
    ]
