"""Meshcat replay of WIP trajectories (installed as ``wip_pin.viewer``).

Standalone (no server, one self-contained HTML file that plays from
``file://``)::

    from wip_pin.viewer import export_html
    export_html(trajectory, "run.html", fps=30.0)

Live (a Meshcat server on 127.0.0.1, always stopped)::

    from wip_pin.viewer import LiveViewer
    with LiveViewer() as viewer:
        print(viewer.url)
        viewer.wait_for_browser(30.0)
        viewer.play(trajectory, speed=1.0)

Both show the same :class:`ReplayScene`: the robot from its URDF visuals
(loaded by ``pinocchio.visualize.MeshcatVisualizer``), the ground, the axle
midpoint's trail, the wheel contact points, the centre of mass and velocity
arrows (see :class:`SceneOptions`), framed by the camera.
"""

import warnings
from typing import TYPE_CHECKING

from wip_pin.lazy_exports import lazy_exports

# meshcat 0.3.2 imports pyzmq's deprecated zmq.eventloop.ioloop: its business,
# not our users'. The viewer's modules import meshcat on first use.
warnings.filterwarnings("ignore", message="zmq.eventloop.ioloop is deprecated", category=DeprecationWarning)

#: Where each public name lives (loaded on first use, PEP 562: importing the
#: package, or its meshcat-free modules such as :mod:`wip_pin.viewer.defaults`,
#: does not import meshcat).
_EXPORTS = {
    "HostError": "wip_pin.viewer.errors",
    "ViewerError": "wip_pin.viewer.errors",
    "DEFAULT_EXPORT_FPS": "wip_pin.viewer.export",
    "build_html": "wip_pin.viewer.export",
    "build_scene": "wip_pin.viewer.export",
    "export_html": "wip_pin.viewer.export",
    "DEFAULT_LIVE_FPS": "wip_pin.viewer.live",
    "LiveViewer": "wip_pin.viewer.live",
    "PlaybackReport": "wip_pin.viewer.live",
    "load_trajectory_robot": "wip_pin.viewer.robot_check",
    "ReplayScene": "wip_pin.viewer.scene",
    "SceneOptions": "wip_pin.viewer.options",
    "build_visual_model": "wip_pin.viewer.scene",
    "LOOPBACK_HOST": "wip_pin.viewer.server",
    "MeshcatServer": "wip_pin.viewer.server",
    "RemoteViewerWarning": "wip_pin.viewer.server",
    "check_host": "wip_pin.viewer.server",
}

if TYPE_CHECKING:
    from wip_pin.viewer.errors import HostError, ViewerError
    from wip_pin.viewer.export import DEFAULT_EXPORT_FPS, build_html, build_scene, export_html
    from wip_pin.viewer.live import DEFAULT_LIVE_FPS, LiveViewer, PlaybackReport
    from wip_pin.viewer.options import SceneOptions
    from wip_pin.viewer.robot_check import load_trajectory_robot
    from wip_pin.viewer.scene import ReplayScene, build_visual_model
    from wip_pin.viewer.server import LOOPBACK_HOST, MeshcatServer, RemoteViewerWarning, check_host


__getattr__, __dir__ = lazy_exports("wip_pin.viewer", _EXPORTS, globals())

__all__ = [
    "DEFAULT_EXPORT_FPS",
    "DEFAULT_LIVE_FPS",
    "LOOPBACK_HOST",
    "HostError",
    "LiveViewer",
    "MeshcatServer",
    "PlaybackReport",
    "RemoteViewerWarning",
    "ReplayScene",
    "SceneOptions",
    "ViewerError",
    "build_html",
    "build_scene",
    "build_visual_model",
    "check_host",
    "export_html",
    "load_trajectory_robot",
]
