"""Replay of a run of any rolling model (a URDF, its root and Pinocchio configurations), live or as HTML.

A rolling run file (``.npz``) holds ``t`` (k,) [s], ``q`` (k x nq)
Pinocchio configurations, ``urdf`` (the URDF text) and ``root`` (the root
joint added to it: "free-flyer", "planar" or "fixed"), the keys the rolling
engine's runs use (``wip-pin bicycle --simulate --out`` writes them). The
scene draws the URDF's own visuals, as Pinocchio loads them, the ground and
each wheel link's path on it; the camera frames the whole motion, seen from
the right of the direction of travel. It has the interface the live viewer
and the HTML export need (``draw``, ``show_frame``, ``animation``,
``times``, ``duration``, ``grid_cell``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from pinocchio.visualize import MeshcatVisualizer

from wip_pin.exceptions import TrajectoryFileError, UrdfError
from wip_pin.simulation.trajectory import read_npz_arrays
from wip_pin.viewer.framing import Framing, camera_position_property, compute_framing
from wip_pin.viewer.run_kind import ROLLING_RUN_KEYS, is_rolling_run
from wip_pin.viewer.scene import BACKGROUND, COLOURS, GRID_CELLS, GRID_SIZE, GROUND, ROBOT_ROOT, robot_node_path
from wip_pin.viewer.tracks import NodeTrack, TrackedScene, continuous_quaternions

#: Root joints a rolling run may name, as Pinocchio joint models (None: the URDF's root is fixed).
ROOT_JOINTS = {"free-flyer": pin.JointModelFreeFlyer, "planar": pin.JointModelPlanar, "fixed": None}


#: Margin of the ground around the motion, in robot sizes [-].
GROUND_MARGIN = 1.0


@dataclass(frozen=True)
class RollingRunFile:
    """A rolling run read from a file.

    Attributes:
        t: Times (k,) [s], from 0.
        q: Pinocchio configurations (k x nq).
        urdf: URDF text.
        root: "free-flyer", "planar" or "fixed".
        path: The file.
        package_dirs: Directories holding the packages of the URDF's ``package://``
            mesh paths (not stored in the file: they are where this machine keeps them).
    """

    t: np.ndarray
    q: np.ndarray
    urdf: str
    root: str
    path: str
    package_dirs: tuple[str, ...] = ()

    @property
    def duration(self) -> float:
        """Length of the run [s]."""
        return float(self.t[-1] - self.t[0])


def load_rolling_run(path: str | Path, package_dirs: list[str] | tuple[str, ...] = ()) -> RollingRunFile:
    """Read a rolling run file (see the module docstring).

    Args:
        path: The ``.npz`` file.
        package_dirs: Directories holding the packages of the URDF's ``package://`` mesh paths.

    Raises:
        TrajectoryFileError: An unreadable or oversized file, a missing key, inconsistent sizes, non-finite
            values or an unknown root.
    """
    name = str(path)
    arrays = read_npz_arrays(path)
    missing = [key for key in ROLLING_RUN_KEYS if key not in arrays]
    if missing:
        raise TrajectoryFileError(name, f"not a rolling run: missing {', '.join(missing)}")
    urdf_entry, root_entry = arrays["urdf"], arrays["root"]
    if urdf_entry.shape != () or urdf_entry.dtype.kind != "U" or root_entry.shape != () or root_entry.dtype.kind != "U":
        raise TrajectoryFileError(name, "entries 'urdf' and 'root' must each be one text")
    try:
        t, q = np.asarray(arrays["t"], dtype=float), np.asarray(arrays["q"], dtype=float)
    except (TypeError, ValueError) as exc:
        raise TrajectoryFileError(name, f"entries 't' and 'q' must be numbers ({exc})") from None
    urdf, root = str(urdf_entry), str(root_entry)
    if root not in ROOT_JOINTS:
        raise TrajectoryFileError(name, f"root '{root}': expected one of {', '.join(ROOT_JOINTS)}")
    if t.ndim != 1 or q.ndim != 2 or len(t) != len(q) or len(t) < 1:
        raise TrajectoryFileError(name, f"t {t.shape} and q {q.shape}: expected (k,) and (k, nq) with k >= 1")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q)) and np.all(np.diff(t) > 0.0)):
        raise TrajectoryFileError(name, "t and q must be finite, t increasing")
    return RollingRunFile(t - t[0], q, urdf, root, name, tuple(str(d) for d in package_dirs))


def build_rolling_models(run: RollingRunFile) -> tuple[pin.Model, pin.GeometryModel]:
    """Pinocchio's model (with the run's root) and visual geometry of the run's URDF.

    Raises:
        TrajectoryFileError: The URDF does not load, or its nq is not the run's.
    """
    joint = ROOT_JOINTS[run.root]
    try:
        model = pin.buildModelFromXML(run.urdf, joint()) if joint is not None else pin.buildModelFromXML(run.urdf)
        dirs = list(run.package_dirs)
        visuals = pin.buildGeomFromUrdfString(model, run.urdf, pin.GeometryType.VISUAL, package_dirs=dirs)
        if visuals.ngeoms == 0:  # a URDF with collision shapes only (a bare rolling disc): draw those
            visuals = pin.buildGeomFromUrdfString(model, run.urdf, pin.GeometryType.COLLISION, package_dirs=dirs)
    except (RuntimeError, ValueError) as exc:
        reason = str(exc).splitlines()[0].rstrip(".")
        if "package://" in reason:  # the run stores the URDF's text, not its meshes: they are on this machine
            reason += "; give the directory holding the mesh packages with --package-dir DIR"
        raise UrdfError(run.path, f"the run's URDF does not load in Pinocchio ({reason})") from None
    if model.nq != run.q.shape[1]:
        raise TrajectoryFileError(
            run.path, f"q has {run.q.shape[1]} columns, the URDF with root '{run.root}' nq {model.nq}"
        )
    return model, visuals


class RollingReplayScene(TrackedScene):
    """The nodes of one rolling run and their poses at every frame.

    Args:
        run: The run.
        fps: Frames per second of run time.
    """

    def __init__(self, run: RollingRunFile, fps: float = 30.0):
        self.run = run
        self.fps = float(fps)
        self.model, self.visual_model = build_rolling_models(run)
        count = max(2, int(math.floor(run.duration * self.fps + 1e-9)) + 1)
        self.times = np.linspace(0.0, run.duration, count) if run.duration > 0 else np.zeros(1)
        self.q = self._sample(self.times)
        self.tracks: list[NodeTrack] = []
        self._compute_tracks()
        self.framing = self._compute_framing()

    def _sample(self, times: np.ndarray) -> np.ndarray:
        """Configurations at ``times``, interpolated on the configuration manifold (pin.interpolate)."""
        out = np.empty((len(times), self.model.nq))
        t = self.run.t
        for k, time in enumerate(times):
            i = int(np.clip(np.searchsorted(t, time, side="right") - 1, 0, len(t) - 1))
            if i == len(t) - 1:
                out[k] = self.run.q[i]
                continue
            fraction = (time - t[i]) / (t[i + 1] - t[i])
            out[k] = pin.interpolate(self.model, self.run.q[i], self.run.q[i + 1], float(fraction))
        return out

    def _compute_tracks(self) -> None:
        data, visual_data = self.model.createData(), self.visual_model.createData()
        objects = self.visual_model.geometryObjects
        positions = np.empty((len(objects), len(self.times), 3))
        quaternions = np.empty((len(objects), len(self.times), 4))
        for k, q in enumerate(self.q):
            pin.forwardKinematics(self.model, data, q)
            pin.updateGeometryPlacements(self.model, data, self.visual_model, visual_data)
            for i in range(len(objects)):
                positions[i, k] = visual_data.oMg[i].translation
                quaternions[i, k] = pin.Quaternion(visual_data.oMg[i].rotation).coeffs()
        self.radii = np.array([_bounding_radius(g) for g in objects])
        for i, geometry in enumerate(objects):
            self.tracks.append(
                NodeTrack(robot_node_path(geometry), positions[i], continuous_quaternions(quaternions[i]))
            )
        self._positions = positions

    def _compute_framing(self) -> Framing:
        lower = np.min(self._positions - self.radii[:, None, None], axis=(0, 1))
        upper = np.max(self._positions + self.radii[:, None, None], axis=(0, 1))
        lower[2] = min(lower[2], 0.0)
        path = self._positions.mean(axis=0)[:, :2]
        step = path[min(1, len(path) - 1)] - path[0]
        heading = float(math.atan2(step[1], step[0])) if np.any(step) else 0.0
        return compute_framing(lower, upper, path, heading)

    @property
    def robot_size(self) -> float:
        """Size of the robot's visuals at the start [m]."""
        extent = np.ptp(self._positions[:, 0], axis=0) + 2.0 * float(self.radii.max(initial=0.1))
        return float(np.max(extent))

    @property
    def grid_cell(self) -> float:
        """Side of one grid cell [m]: 1, 2 or 5 times a power of ten, the grid covering the ground."""
        needed = float(np.max(self.framing.upper[:2] - self.framing.lower[:2])) + 2.0 * GROUND_MARGIN * self.robot_size
        decade = 10.0 ** math.floor(math.log10(needed / GRID_CELLS))
        return next(m * decade for m in (1.0, 2.0, 5.0, 10.0) if m * decade * GRID_CELLS >= needed)

    def draw(self, visualizer) -> None:
        """Create every node in ``visualizer`` (a ``meshcat.Visualizer``) and show frame 0."""
        robot = MeshcatVisualizer(self.model, None, self.visual_model)
        robot.initViewer(viewer=visualizer)
        robot.loadViewerModel(rootNodeName=ROBOT_ROOT)
        side = GRID_CELLS * self.grid_cell
        centre = 0.5 * (self.framing.lower + self.framing.upper)
        thickness = 0.01 * side
        visualizer[GROUND].set_object(mg.Box([side, side, thickness]), mg.MeshBasicMaterial(color=COLOURS["ground"]))
        ground = np.eye(4)
        ground[:3, 3] = [centre[0], centre[1], -1e-4 * side - thickness / 2.0]
        visualizer[GROUND].set_transform(ground)
        offset = np.eye(4)
        offset[:3, 3] = self.framing.offset
        visualizer.set_transform(offset)
        grid = offset.copy()
        grid[:3, :3] *= GRID_CELLS * self.grid_cell / GRID_SIZE
        grid[:2, 3] += centre[:2]
        visualizer["/Grid"].set_transform(grid)
        visualizer["/Axes"].set_transform(offset)
        visualizer["/Background"].set_property("top_color", BACKGROUND[0])
        visualizer["/Background"].set_property("bottom_color", BACKGROUND[1])
        camera = visualizer["/Cameras/default/rotated/<object>"]
        camera.set_property("position", camera_position_property(self.framing.camera_position))
        camera.set_property("far", self.framing.camera_far)
        camera.set_property("fov", self.framing.field_of_view)
        self.show_frame(visualizer, 0)


def _bounding_radius(geometry: pin.GeometryObject) -> float:
    shape = geometry.geometry
    shape.computeLocalAABB()
    centre = np.asarray(getattr(shape, "aabb_center", np.zeros(3)), dtype=float)
    return float((np.linalg.norm(centre) + shape.aabb_radius) * np.max(geometry.meshScale))


def show_rolling_run(viewer, run: RollingRunFile, *, fps: float, speed: float = 1.0) -> RollingReplayScene:
    """Replace a :class:`~wip_pin.viewer.live.LiveViewer`'s scene with ``run``'s (then ``viewer.play()`` it).

    Frames are ``speed / fps`` seconds of run time apart, so that they are
    1 / fps apart on the wall (as :meth:`LiveViewer.show` does for the WIP).
    """
    from wip_pin.viewer.options import check_speed
    from wip_pin.viewer.sampling import MAX_FPS, check_frame_rate
    from wip_pin.viewer.tracks import ANIMATION_NODE

    fps, speed = check_frame_rate(fps), check_speed(speed)
    scene = RollingReplayScene(run, min(fps / speed, MAX_FPS))
    viewer.visualizer.delete()
    viewer.visualizer[ANIMATION_NODE].delete()
    scene.draw(viewer.visualizer)
    viewer.scene = scene
    return scene


def build_rolling_html(
    run: RollingRunFile, *, fps: float = 30.0, speed: float = 1.0, title: str = "Rolling replay"
) -> str:
    """The standalone replay page of ``run`` (plays from file://, no server, no network request)."""
    import json

    import meshcat

    from wip_pin.viewer.export import _PAGE_SCRIPT
    from wip_pin.viewer.options import check_speed
    from wip_pin.viewer.recording import RecordingWindow, build_static_html
    from wip_pin.viewer.sampling import check_frame_rate
    from wip_pin.viewer.tracks import SetAnimationAfterScene

    speed = check_speed(speed)
    scene = RollingReplayScene(run, check_frame_rate(fps))
    window = RecordingWindow()
    scene.draw(meshcat.Visualizer(window=window))
    window.send(SetAnimationAfterScene(scene.animation(), play=True, repetitions=1))
    caption = (
        f"{title} ({scene.duration:.2f} s, grid {scene.grid_cell:g} m). "
        "Open Controls > Animations: play, pause, time (seek), timeScale."
    )
    return build_static_html(window, title=title, caption=caption, script=_PAGE_SCRIPT.format(speed=json.dumps(speed)))


__all__ = [
    "ROLLING_RUN_KEYS",
    "RollingReplayScene",
    "RollingRunFile",
    "build_rolling_html",
    "build_rolling_models",
    "is_rolling_run",
    "load_rolling_run",
    "show_rolling_run",
]
