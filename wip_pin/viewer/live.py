"""Live replay: a Meshcat server of our own, driven frame by frame at real time.

Usage (scripts and notebooks)::

    with LiveViewer() as viewer:          # server on 127.0.0.1, stopped on exit
        print(viewer.url)
        viewer.wait_for_browser(30.0)
        viewer.play(trajectory, speed=1.0)

The server stops when the ``with`` block ends, whatever ends it (an error,
Ctrl-C, the command line's SIGTERM), and by itself if this process dies.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import meshcat
import numpy as np

from wip_pin.engine.model import WipModel
from wip_pin.simulation.trajectory import Trajectory
from wip_pin.viewer.defaults import DEFAULT_LIVE_FPS
from wip_pin.viewer.export import load_replay_robot
from wip_pin.viewer.hud import HUD_NODE
from wip_pin.viewer.options import SceneOptions, check_speed
from wip_pin.viewer.sampling import MAX_FPS, check_frame_rate
from wip_pin.viewer.scene import ReplayScene
from wip_pin.viewer.server import LOOPBACK_HOST, MeshcatServer, ServerWindow
from wip_pin.viewer.tracks import ANIMATION_NODE, SetAnimationAfterScene

#: How often :meth:`LiveViewer.wait_for_browser` asks the server [s].
BROWSER_POLL_PERIOD = 0.1


@dataclass(frozen=True)
class PlaybackReport:
    """How a live playback went.

    Attributes:
        frames: Frames in the replay.
        shown: Frames sent to the viewer.
        dropped: Frames skipped to keep up with real time.
        wall_time: Duration of the playback [s].
        duration: Trajectory time played [s].
        speed: Requested speed factor.
    """

    frames: int
    shown: int
    dropped: int
    wall_time: float
    duration: float
    speed: float


class LiveViewer:
    """A live Meshcat viewer on a server this object starts and always stops.

    Args:
        host: Address of the viewer's HTTP server (loopback by default).
        port: HTTP port, or None for the first free one from 7000.
        allow_remote: Accept a non-loopback ``host`` (warns).

    Attributes:
        server: The :class:`MeshcatServer`.
        visualizer: The ``meshcat.Visualizer`` connected to it.
        scene: The last scene shown, or None.

    Raises:
        HostError: For a refused or unresolvable host.
        ViewerError: When the server does not start.
    """

    def __init__(self, host: str = LOOPBACK_HOST, port: int | None = None, *, allow_remote: bool = False):
        self.server = MeshcatServer(host, port, allow_remote=allow_remote)
        try:
            self.window = ServerWindow(self.server)
            self.visualizer = meshcat.Visualizer(window=self.window)
        except BaseException:
            self.server.stop()
            raise
        self.scene: ReplayScene | None = None

    @property
    def url(self) -> str:
        """The URL to open in a browser."""
        return self.server.web_url

    def client_count(self) -> int:
        """Number of browser pages connected."""
        return self.window.client_count()

    def wait_for_browser(self, timeout: float) -> bool:
        """Wait until a browser page is connected, at most ``timeout`` seconds; return whether one is."""
        deadline = time.monotonic() + max(0.0, timeout)
        while True:
            if self.client_count() > 0:
                return True
            if time.monotonic() >= deadline:
                return False
            time.sleep(BROWSER_POLL_PERIOD)

    def show(
        self,
        trajectory: Trajectory,
        *,
        fps: float = DEFAULT_LIVE_FPS,
        speed: float = 1.0,
        options: SceneOptions | None = None,
        wip: WipModel | None = None,
    ) -> ReplayScene:
        """Replace the viewer's scene with ``trajectory``'s, at its first frame.

        Args:
            trajectory: The run.
            fps: Frames per second of wall time during :meth:`play`.
            speed: Playback speed factor the frames are prepared for.
            options: What to draw besides the robot.
            wip: The robot; default the one stored in the trajectory.

        Returns:
            The :class:`ReplayScene` (its frames are ``speed / fps`` seconds
            of trajectory time apart, or 1 / MAX_FPS in slow motion).
        """
        fps = check_frame_rate(fps)
        speed = check_speed(speed)
        # Frames speed / fps apart in trajectory time are 1 / fps apart on the wall.
        scene_fps = min(fps / speed, MAX_FPS)
        scene = ReplayScene(wip or load_replay_robot(trajectory), trajectory, scene_fps, options)
        self.visualizer.delete()
        self.visualizer[ANIMATION_NODE].delete()
        scene.draw(self.visualizer)
        self.scene = scene
        return scene

    def play(
        self,
        trajectory: Trajectory | None = None,
        speed: float = 1.0,
        *,
        fps: float = DEFAULT_LIVE_FPS,
        options: SceneOptions | None = None,
        wip: WipModel | None = None,
        controls: bool = True,
        progress: Callable[[float, float], None] | None = None,
    ) -> PlaybackReport:
        """Play ``trajectory`` (default: the scene already shown) at ``speed`` times real time.

        Frames are sent at ``fps`` per second of wall time; when the viewer
        falls behind, frames are skipped so that the motion keeps to real
        time, and the last frame is always shown.

        Args:
            trajectory: The run; None replays the scene of the last :meth:`show`.
            speed: Playback speed factor (1 = real time).
            fps: Frames per second of wall time.
            options: What to draw besides the robot.
            wip: The robot; default the one stored in the trajectory.
            controls: Afterwards, give the page meshcat's animation controls
                (play, pause, seek) for the same motion; the robot stays at
                its final pose until they are used.
            progress: Called as ``progress(time_played, duration)`` [s] after
                each frame.

        Returns:
            A :class:`PlaybackReport`.
        """
        speed = check_speed(speed)
        if trajectory is not None:
            scene = self.show(trajectory, fps=fps, speed=speed, options=options, wip=wip)
        elif self.scene is None:
            raise ValueError("LiveViewer.play: no trajectory given and none shown")
        else:
            scene = self.scene
        times = scene.times
        count = len(times)
        shown = dropped = 0
        start = time.monotonic()
        k = 0
        hud = self.visualizer[HUD_NODE]
        while True:
            scene.show_frame(self.visualizer, k)
            hud.set_property("wip_frame", k)
            shown += 1
            if progress is not None:
                progress(float(times[k]), scene.duration)
            if k == count - 1:
                break
            following = k + 1
            delay = start + times[following] / speed - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            else:  # behind: jump to the latest frame that is due
                due = int(np.searchsorted(times, (time.monotonic() - start) * speed, side="right")) - 1
                following = min(max(following, due), count - 1)
                dropped += following - (k + 1)
            k = following
        wall_time = time.monotonic() - start
        if controls:
            self.window.send(SetAnimationAfterScene(scene.animation(), play=False, repetitions=1))
        return PlaybackReport(count, shown, dropped, wall_time, scene.duration, speed)

    def close(self) -> None:
        """Disconnect and stop the server (safe to call twice)."""
        try:
            window = getattr(self, "window", None)
            if window is not None:
                window.close()
        finally:
            self.server.stop()

    def __enter__(self) -> LiveViewer:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"LiveViewer({self.url!r})"


__all__ = ["DEFAULT_LIVE_FPS", "LiveViewer", "PlaybackReport"]
