"""Standalone replay: one self-contained HTML file, made without a server.

The page holds meshcat's viewer and the whole animation; it plays from
``file://`` with no server and no network request. meshcat's controls
(top right, "Animations") play, pause, reset and seek it, and set its speed.
"""

from __future__ import annotations

import json
from pathlib import Path

import meshcat

from wip_pin.atomic import atomic_output
from wip_pin.engine.model import WipModel, load_wip
from wip_pin.simulation.trajectory import Trajectory
from wip_pin.viewer.defaults import DEFAULT_EXPORT_FPS
from wip_pin.viewer.hud import OVERLAY_SCRIPT
from wip_pin.viewer.options import SceneOptions, check_speed
from wip_pin.viewer.recording import RecordingWindow, build_static_html
from wip_pin.viewer.scene import ReplayScene
from wip_pin.viewer.tracks import SetAnimationAfterScene

_PAGE_SCRIPT = """  viewer.animator.mixer.timeScale = {speed};
  try {{
    viewer.gui.__folders["Scene"].close();
  }} catch (error) {{ console.warn("wip_pin: could not fold the scene tree", error); }}"""


def load_replay_robot(trajectory: Trajectory) -> WipModel:
    """The robot stored in the trajectory (its URDF and gravity)."""
    return load_wip(trajectory.urdf.encode("utf-8"), gravity=trajectory.gravity)


def build_scene(
    trajectory: Trajectory,
    *,
    fps: float = DEFAULT_EXPORT_FPS,
    options: SceneOptions | None = None,
    wip: WipModel | None = None,
) -> ReplayScene:
    """The :class:`ReplayScene` of ``trajectory`` (robot: ``wip``, default the one stored in it)."""
    return ReplayScene(wip or load_replay_robot(trajectory), trajectory, fps, options)


def build_html(
    trajectory: Trajectory,
    *,
    fps: float = DEFAULT_EXPORT_FPS,
    speed: float = 1.0,
    options: SceneOptions | None = None,
    wip: WipModel | None = None,
    title: str = "WIP replay",
    autoplay: bool = True,
) -> str:
    """The standalone replay page of ``trajectory``, as HTML text.

    Args:
        trajectory: The run to replay.
        fps: Keyframes per second of trajectory time.
        speed: Playback speed factor (1 = real time); the page's
            ``timeScale`` control changes it.
        options: What to draw besides the robot.
        wip: The robot; default the one stored in the trajectory.
        title: Page title, also shown in the caption.
        autoplay: Start playing when the page opens.

    Returns:
        The HTML text.

    Raises:
        StateError: On a bad frame rate or speed.
    """
    speed = check_speed(speed)
    scene = build_scene(trajectory, fps=fps, options=options, wip=wip)
    window = RecordingWindow()
    visualizer = meshcat.Visualizer(window=window)
    scene.draw(visualizer)
    window.send(SetAnimationAfterScene(scene.animation(), play=autoplay, repetitions=1))
    caption = scene.caption(title) + " Open Controls > Animations: play, pause, time (seek), timeScale."
    script = _PAGE_SCRIPT.format(speed=json.dumps(speed)) + "\n" + OVERLAY_SCRIPT
    return build_static_html(window, title=title, caption=caption, script=script)


def export_html(
    trajectory: Trajectory,
    path: str | Path,
    *,
    fps: float = DEFAULT_EXPORT_FPS,
    speed: float = 1.0,
    options: SceneOptions | None = None,
    wip: WipModel | None = None,
    title: str | None = None,
) -> None:
    """Write the standalone replay of ``trajectory`` to ``path``, atomically.

    The file holds meshcat's viewer and the animation; it plays from
    ``file://`` with no server and no network request.

    Args:
        trajectory: The run to replay.
        path: Output ``.html`` file.
        fps: Keyframes per second of trajectory time.
        speed: Playback speed factor (1 = real time).
        options: What to draw besides the robot.
        wip: The robot; default the one stored in the trajectory.
        title: Page title; default "WIP replay: <file name>".

    Raises:
        OutputError: When ``path`` cannot be written (missing directory,
            a directory, no permission); nothing is left behind.
        StateError: On a bad frame rate or speed.
    """
    text = build_html(
        trajectory,
        fps=fps,
        speed=speed,
        options=options,
        wip=wip,
        title=title or f"WIP replay: {Path(path).name}",
    )
    with atomic_output(path) as stream:
        stream.write(text.encode("utf-8"))


__all__ = ["DEFAULT_EXPORT_FPS", "build_html", "build_scene", "check_speed", "export_html", "load_replay_robot"]
