r"""The replay page's heads-up display: t, α, v and the motor torques of the frame on screen.

The values are sampled at the animation's frame instants and written into the
page as JSON; a small script reads the animation's clip time on every drawn
frame and shows the sample of that frame, so the numbers follow play, pause,
seek and the page's speed control.
"""

from __future__ import annotations

import json

import numpy as np

from wip_pin.simulation.trajectory import Trajectory

#: Element id of the display.
HUD_ID = "wip-hud"

_SCRIPT = """  (function () {{
    var data = {data};
    var hud = document.createElement("div");
    hud.id = "{hud_id}";
    hud.style.cssText = "position: absolute; left: 8px; bottom: 8px; padding: 4px 8px; font: 13px monospace; " +
      "color: #222; background: rgba(255, 255, 255, 0.8); border-radius: 4px; pointer-events: none; " +
      "white-space: pre";
    document.body.appendChild(hud);
    function fixed(x, digits) {{ return (x < 0 ? "" : "+") + x.toFixed(digits); }}
    function show() {{
      var actions = viewer.animator && viewer.animator.actions;
      var t = actions && actions.length ? actions[0].time : 0;
      var k = Math.max(0, Math.min(data.t.length - 1, Math.round(t * data.fps)));
      hud.textContent = "t " + data.t[k].toFixed(2) + " s   \u03b1 " + fixed(data.alpha[k], 3) + " rad   v " +
        fixed(data.v[k], 3) + " m/s   \u03c4 " + fixed(data.tau_left[k], 3) + " / " + fixed(data.tau_right[k], 3) +
        " N m";
      hud.dataset.frame = k;
      requestAnimationFrame(show);
    }}
    requestAnimationFrame(show);
  }})();"""


def hud_samples(trajectory: Trajectory, times: np.ndarray, fps: float) -> dict:
    """What the display shows at each frame instant (seconds from the start), rounded for the page."""
    start = float(trajectory.time[0])
    at = start + np.asarray(times, dtype=float)

    def sample(values: np.ndarray, digits: int) -> list[float]:
        return [round(float(v), digits) for v in np.interp(at, trajectory.time, values)]

    return {
        "fps": float(fps),
        "t": sample(trajectory.time, 4),
        "alpha": sample(trajectory.q_paper[:, 3], 6),
        "v": sample(trajectory.nu[:, 1], 6),
        "tau_left": sample(trajectory.tau[:, 0], 6),
        "tau_right": sample(trajectory.tau[:, 1], 6),
    }


def hud_script(trajectory: Trajectory, times: np.ndarray, fps: float) -> str:
    """The page script that builds and updates the display."""
    return _SCRIPT.format(data=json.dumps(hud_samples(trajectory, times, fps)), hud_id=HUD_ID)
