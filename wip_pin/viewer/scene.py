r"""What the replay draws, and where each drawn thing is at each frame.

:class:`ReplayScene` turns a robot and a trajectory into meshcat nodes
(paths below the visualizer's root ``/meshcat``):

=====================================  ===============================================
``pinocchio/visuals/<geometry>``       the robot: the URDF's visual geometries, loaded
                                       by ``pinocchio.visualize.MeshcatVisualizer``
                                       under the names it uses (its root "pinocchio")
``wip_pin/ground``                     a grey slab whose top lies just below z = 0,
                                       tiled by meshcat's grid (cells of 1, 2 or 5
                                       times a power of ten metres: see the caption)
``wip_pin/trail``                      the axle midpoint's whole path, a flat ribbon
``wip_pin/contacts/{left,right}``      the wheels' ground contact points (red discs
                                       on the ground, wider than the tyres)
``wip_pin/com/marker``                 the robot's centre of mass (drawn in front of
                                       the body, which contains it)
``wip_pin/com/ground``                 its vertical projection on the ground
``wip_pin/velocity/axle``              the axle midpoint's velocity (green arrow on
                                       the ground)
``wip_pin/velocity/com``               the centre of mass's velocity (purple arrow)
=====================================  ===============================================

Every node's pose is in the trajectory's world frame; the whole ``/meshcat``
tree is then translated so that the motion is centred on meshcat's origin,
which its camera orbits (see :mod:`wip_pin.viewer.framing`). An arrow is
``velocity_arrow_time`` seconds of motion long: its tip is where the point
would be that much later at constant velocity.
"""

from __future__ import annotations

import math
from dataclasses import replace

import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from pinocchio.visualize import MeshcatVisualizer

from wip_pin.engine.constraints import compute_distribution_basis
from wip_pin.engine.model import WipModel
from wip_pin.exceptions import UrdfError
from wip_pin.simulation.trajectory import Trajectory
from wip_pin.viewer.framing import Framing, camera_position_property, compute_framing
from wip_pin.viewer.hud import HUD_NODE, hud_texts
from wip_pin.viewer.options import SceneOptions
from wip_pin.viewer.sampling import compute_frame_times, sample_trajectory
from wip_pin.viewer.tracks import NodeTrack, TrackedScene, continuous_quaternions

#: Root node name of the robot (``MeshcatVisualizer.loadViewerModel``'s default).
ROBOT_ROOT = "pinocchio"
#: Root node of everything else the replay draws.
OVERLAY_ROOT = "wip_pin"
GROUND = f"{OVERLAY_ROOT}/ground"
TRAIL = f"{OVERLAY_ROOT}/trail"
CONTACTS = (f"{OVERLAY_ROOT}/contacts/left", f"{OVERLAY_ROOT}/contacts/right")
COM_MARKER = f"{OVERLAY_ROOT}/com/marker"
COM_GROUND = f"{OVERLAY_ROOT}/com/ground"
AXLE_VELOCITY = f"{OVERLAY_ROOT}/velocity/axle"
COM_VELOCITY = f"{OVERLAY_ROOT}/velocity/com"

#: Colours (0xRRGGBB): the robot keeps its URDF materials.
COLOURS = {
    "ground": 0xD3D7DB,  # unlit: the same grey at any distance from the lights
    "trail": 0x17A589,
    "contact": 0xD62728,
    "com": 0x222222,
    "axle_velocity": 0x2CA02C,
    "com_velocity": 0x8E44AD,
}
#: Background gradient, top and bottom (RGB in [0, 1], as meshcat's
#: ``/Background`` properties take them): light, so colours read well.
BACKGROUND = ([0.95, 0.96, 0.98], [0.69, 0.75, 0.80])

#: Sizes of the markers, in wheel radii [-].
CONTACT_RADIUS = 0.35
COM_RADIUS = 0.2
TRAIL_WIDTH = 0.3
ARROW_RADIUS = 0.06
ARROW_HEAD_RADIUS = 0.16
ARROW_HEAD_LENGTH = 0.5
#: Distance between the ground's top, the grid (z = 0) and the trail, in
#: units of the scene's size: enough for SwiftShader's depth buffer at
#: meshcat's near plane (0.01 m), invisible at the scene's scale [-].
LAYER_GAP = 2e-4
#: Ground slab margin around the motion, in robot sizes [-].
GROUND_MARGIN = 1.5
#: meshcat's default grid: 20 m wide, in 40 cells [m] / [-].
GRID_SIZE = 20.0
GRID_CELLS = 40
#: Smallest scale factor given to an arrow part, so that no transform is
#: singular when a velocity vanishes [-].
MIN_SCALE = 1e-4
#: Smallest trail width, as a fraction of the scene's size, so that the
#: trail of a long run stays visible from the camera framing it [-].
TRAIL_MIN_WIDTH = 0.004
#: Trail points closer than this (in trail widths) to the previous kept point are dropped [-].
TRAIL_SPACING = 0.2


class _ShiftedCylinder(mg.Cylinder):
    """meshcat cylinder along local y from y = 0 to y = height (meshcat's is centred)."""

    def intrinsic_transform(self):
        """The shift to y in [0, height], transposed.

        meshcat 0.3.2 sends this matrix row by row (``flatten()``) and three.js
        reads ``Object3D.matrix`` column by column, so a translation goes in the last row.
        """
        T = np.eye(4)
        T[1, 3] = self.height / 2.0
        return T.T


def build_visual_model(wip: WipModel, package_dirs: list[str] | None = None) -> pin.GeometryModel:
    """The robot's visual geometry, parsed by Pinocchio from its URDF.

    Meshes are looked for in ``package_dirs``, by default where the robot's
    loading found them (:attr:`WipModel.mesh_dirs`).
    """
    dirs = list(wip.mesh_dirs) if package_dirs is None else package_dirs
    try:
        return pin.buildGeomFromUrdfString(wip.model, wip.urdf, pin.GeometryType.VISUAL, package_dirs=dirs)
    except (RuntimeError, ValueError) as exc:
        raise UrdfError(wip.source, f"Pinocchio cannot load the visual geometry ({exc})") from None


def robot_node_path(geometry: pin.GeometryObject) -> str:
    """Node of a visual geometry, as ``MeshcatVisualizer.getViewerNodeName`` names it."""
    return f"{ROBOT_ROOT}/visuals/{geometry.name}"


def _bounding_radius(geometry: pin.GeometryObject) -> float:
    """Radius of a sphere about the geometry's frame origin that contains it [m]."""
    shape = geometry.geometry
    shape.computeLocalAABB()
    centre = np.asarray(getattr(shape, "aabb_center", np.zeros(3)), dtype=float)
    return float((np.linalg.norm(centre) + shape.aabb_radius) * np.max(geometry.meshScale))


def _direction_quaternion(direction: np.ndarray, previous: np.ndarray | None) -> np.ndarray:
    """(x, y, z, w) turning local +y onto ``direction`` (kept from ``previous`` when it vanishes)."""
    norm = float(np.linalg.norm(direction))
    if norm == 0.0 and previous is not None:
        return previous
    target = direction / norm if norm > 0.0 else np.array([0.0, 1.0, 0.0])
    return pin.Quaternion.FromTwoVectors(np.array([0.0, 1.0, 0.0]), target).coeffs().copy()


class ReplayScene(TrackedScene):
    """Everything drawn for one trajectory, with each node's pose at every frame.

    Args:
        wip: The robot the trajectory was computed for.
        trajectory: The run.
        fps: Frames per second of trajectory time.
        options: What to draw besides the robot.
        package_dirs: Directories for ``package://`` mesh paths of the URDF.

    Attributes:
        times: (K,) frame instants, seconds from the trajectory's start.
        q: (K, nq) configurations at those instants.
        nu: (K, 3) reduced velocities (alpha_dot, v, theta_dot) at those instants.
        tracks: Node tracks, robot geometries first.
        contact_points: (2, K, 3) wheel contact points, left then right [m].
        com: (K, 3) centre of mass of the robot [m].
        robot_radius: Radius about the axle midpoint that contains the robot [m].
        scale: Length unit of the markers: the wheel radius [m].
        framing: Scene offset and camera.
    """

    def __init__(
        self,
        wip: WipModel,
        trajectory: Trajectory,
        fps: float = 30.0,
        options: SceneOptions | None = None,
        package_dirs: list[str] | None = None,
    ):
        self.wip = wip
        self.trajectory = trajectory
        self.options = options or SceneOptions()
        self.fps = float(fps)
        self.times = compute_frame_times(trajectory.duration, fps)
        self.q, self.nu = sample_trajectory(wip, trajectory, self.times)
        self.visual_model = build_visual_model(wip, package_dirs)
        self.scale = wip.wheel_radius
        self.robot_radius = self._compute_robot_radius()
        self.tracks: list[NodeTrack] = []
        self._arrow_tips: list[np.ndarray] = []
        self._compute_tracks()
        #: The framing of the whole path: it sizes the ground and the grid.
        self.path_framing = self._compute_framing()
        self.framing = self.path_framing
        #: The heads-up display's text at each frame (see :mod:`wip_pin.viewer.hud`).
        self.hud_texts = hud_texts(trajectory, self.times)
        if self.options.follow:
            self._follow_robot()

    # -- poses ---------------------------------------------------------------

    def _compute_tracks(self) -> None:
        model, data = self.wip.model, self.wip.data
        visual_data = self.visual_model.createData()
        objects = self.visual_model.geometryObjects
        count = len(self.times)
        positions = np.empty((len(objects), count, 3))
        quaternions = np.empty((len(objects), count, 4))
        contacts = np.empty((2, count, 3))
        com = np.empty((count, 3))
        com_velocity = np.empty((count, 3))
        wheel_frames = (self.wip.wheel_frames.left, self.wip.wheel_frames.right)
        down = np.array([0.0, 0.0, -self.wip.wheel_radius])
        for k, q in enumerate(self.q):
            pin.forwardKinematics(model, data, q)
            pin.updateGeometryPlacements(model, data, self.visual_model, visual_data)
            pin.updateFramePlacements(model, data)
            for i in range(len(objects)):
                placement = visual_data.oMg[i]
                positions[i, k] = placement.translation
                quaternions[i, k] = pin.Quaternion(placement.rotation).coeffs()
            for side, frame in enumerate(wheel_frames):
                contacts[side, k] = data.oMf[frame].translation + down
            v = compute_distribution_basis(self.wip, q, "body") @ self.nu[k]
            com[k] = pin.centerOfMass(model, data, q, v)
            com_velocity[k] = data.vcom[0]
        for i, geometry in enumerate(objects):
            self.tracks.append(
                NodeTrack(robot_node_path(geometry), positions[i], continuous_quaternions(quaternions[i]))
            )
        self.contact_points = contacts
        self.com = com
        gap = LAYER_GAP * self._rough_size()
        if self.options.contacts:
            lift = np.array([0.0, 0.0, 1.5 * gap])  # above the trail
            self.tracks.extend(NodeTrack(path, contacts[side] + lift) for side, path in enumerate(CONTACTS))
        if self.options.com:
            self.tracks.append(NodeTrack(COM_MARKER, com))
            self.tracks.append(NodeTrack(COM_GROUND, np.column_stack([com[:, :2], np.full(count, gap)])))
        if self.options.velocity:
            axle = np.column_stack([self.q[:, 0], self.q[:, 1], np.full(count, 2.0 * gap)])
            heading = np.column_stack([self.q[:, 2], self.q[:, 3], np.zeros(count)])
            self.tracks.extend(self._arrow_tracks(AXLE_VELOCITY, axle, heading * self.nu[:, 1:2]))
            self.tracks.extend(self._arrow_tracks(COM_VELOCITY, com, com_velocity))

    def _follow_robot(self) -> None:
        """Move everything by the axle midpoint's travel since the start, so the robot stays in view.

        Every node that the tracks place in the scene's frame is shifted back by the travel (an
        arrow's shaft and head are placed in their arrow's frame and follow it); the ground and the
        trail, drawn once, get tracks of their own. The camera then frames the robot, not the path.
        """
        travel = np.zeros((len(self.times), 3))
        travel[:, :2] = self.q[:, :2] - self.q[0, :2]
        self.tracks = [
            track if track.path.endswith(("/shaft", "/head")) else replace(track, position=track.position - travel)
            for track in self.tracks
        ]
        self._arrow_tips = [tips - travel for tips in self._arrow_tips]
        gap = LAYER_GAP * self._rough_size()
        if self.options.ground:
            centre = self._ground_centre()
            ground = np.array([centre[0], centre[1], -gap - 0.01 * self._ground_side()])
            self.tracks.append(NodeTrack(GROUND, ground[None, :] - travel))
        if self.options.trail and self._trail_geometry(gap) is not None:
            self.tracks.append(NodeTrack(TRAIL, -travel))
        self.framing = self._compute_framing()

    def _arrow_tracks(self, path: str, base: np.ndarray, velocity: np.ndarray) -> list[NodeTrack]:
        """Group (base, orientation), shaft (length) and head (position, size) of one arrow."""
        count = len(base)
        self._arrow_tips.append(base + velocity * self.options.velocity_arrow_time)
        length = np.linalg.norm(velocity, axis=1) * self.options.velocity_arrow_time
        head_length = ARROW_HEAD_LENGTH * self.scale
        head_scale = np.clip(length / head_length, MIN_SCALE, 1.0)
        shaft_length = np.maximum(length - head_scale * head_length, MIN_SCALE)
        quaternions = np.empty((count, 4))
        previous = None
        for k in range(count):
            previous = quaternions[k] = _direction_quaternion(velocity[k], previous)
        ones = np.ones(count)
        return [
            NodeTrack(path, base, continuous_quaternions(quaternions)),
            NodeTrack(f"{path}/shaft", np.zeros((count, 3)), None, np.column_stack([ones, shaft_length, ones])),
            NodeTrack(
                f"{path}/head",
                np.column_stack([np.zeros(count), shaft_length, np.zeros(count)]),
                None,
                np.repeat(head_scale[:, None], 3, axis=1),
            ),
        ]

    def _rough_size(self) -> float:
        path = self.q[:, :2]
        return float(np.max(np.ptp(path, axis=0))) + 4.0 * self.robot_radius

    def _compute_robot_radius(self) -> float:
        """Radius about the axle midpoint containing the whole robot [m]."""
        q0 = self.q[0].copy()
        q0[0:2] = 0.0
        data = self.wip.model.createData()
        visual_data = self.visual_model.createData()
        pin.forwardKinematics(self.wip.model, data, q0)
        pin.updateGeometryPlacements(self.wip.model, data, self.visual_model, visual_data)
        axle = np.array([0.0, 0.0, self.wip.wheel_radius])
        radii = [
            np.linalg.norm(visual_data.oMg[i].translation - axle) + _bounding_radius(g)
            for i, g in enumerate(self.visual_model.geometryObjects)
        ]
        return float(max(radii, default=self.wip.wheel_radius))

    def _compute_framing(self) -> Framing:
        """The camera for what the robot's tracks and the arrows cover (the path, or the robot when followed)."""
        radii = np.array([_bounding_radius(g) for g in self.visual_model.geometryObjects])
        positions = np.array([t.position for t in self.tracks[: len(radii)]])  # (n, K, 3)
        lower = np.min(positions - radii[:, None, None], axis=(0, 1))
        upper = np.max(positions + radii[:, None, None], axis=(0, 1))
        for tips in self._arrow_tips:  # arrows may reach beyond the robot
            lower = np.minimum(lower, tips.min(axis=0))
            upper = np.maximum(upper, tips.max(axis=0))
        lower[2] = min(lower[2], 0.0)
        theta0 = float(np.arctan2(self.q[0, 3], self.q[0, 2]))
        return compute_framing(lower, upper, self.q[:, :2], theta0)

    # -- drawing ---------------------------------------------------------------

    def draw(self, visualizer) -> None:
        """Create every node in ``visualizer`` (a ``meshcat.Visualizer``) and show frame 0."""
        robot = MeshcatVisualizer(self.wip.model, None, self.visual_model)
        robot.initViewer(viewer=visualizer)
        robot.loadViewerModel(rootNodeName=ROBOT_ROOT)
        self._draw_overlays(visualizer)
        offset = np.eye(4)
        offset[:3, 3] = self.framing.offset
        visualizer.set_transform(offset)
        grid = offset.copy()
        grid[:3, :3] *= GRID_CELLS * self.grid_cell / GRID_SIZE
        grid[:2, 3] += self._ground_centre()[:2]
        visualizer["/Grid"].set_transform(grid)
        visualizer["/Axes"].set_transform(offset)
        if self.options.follow:  # the grid cannot move with the ground: the ground and the trail show the motion
            visualizer["/Grid"].set_property("visible", False)
        visualizer["/Background"].set_property("top_color", BACKGROUND[0])
        visualizer["/Background"].set_property("bottom_color", BACKGROUND[1])
        camera = visualizer["/Cameras/default/rotated/<object>"]
        camera.set_property("position", camera_position_property(self.framing.camera_position))
        camera.set_property("far", self.framing.camera_far)
        camera.set_property("fov", self.framing.field_of_view)
        hud = visualizer[HUD_NODE]
        hud.set_property("wip_texts", self.hud_texts)
        hud.set_property("wip_fps", self.fps)
        hud.set_property("wip_caption", self.caption("WIP replay"))
        self.show_frame(visualizer, 0)

    def caption(self, title: str) -> str:
        """What the replay shows, in one line: its title, length and the grid (or the followed robot)."""
        if self.options.follow:
            return f"{title} ({self.duration:.2f} s, the camera follows the robot; the ground moves under it)."
        return f"{title} ({self.duration:.2f} s, grid {self.grid_cell:g} m)."

    @property
    def grid_cell(self) -> float:
        """Side of one grid cell [m]: 1, 2 or 5 times a power of ten, so that the grid covers the ground."""
        box = self.path_framing
        needed = float(np.max(box.upper[:2] - box.lower[:2])) + 2.0 * GROUND_MARGIN * self.robot_radius
        decade = 10.0 ** math.floor(math.log10(needed / GRID_CELLS))
        return next(m * decade for m in (1.0, 2.0, 5.0, 10.0) if m * decade * GRID_CELLS >= needed)

    def _ground_side(self) -> float:
        """Side of the ground slab [m]: the grid's."""
        return GRID_CELLS * self.grid_cell

    def _ground_centre(self) -> np.ndarray:
        return 0.5 * (self.path_framing.lower + self.path_framing.upper)

    def _draw_overlays(self, visualizer) -> None:
        s = self.scale
        gap = LAYER_GAP * self._rough_size()
        options = self.options
        if options.ground:
            side = self._ground_side()
            thickness = 0.02 * side
            centre = self._ground_centre()
            visualizer[GROUND].set_object(
                mg.Box([side, side, thickness]), mg.MeshBasicMaterial(color=COLOURS["ground"])
            )
            T = np.eye(4)
            T[:3, 3] = [centre[0], centre[1], -gap - thickness / 2.0]
            visualizer[GROUND].set_transform(T)
        if options.trail:
            ribbon = self._trail_geometry(gap)
            if ribbon is not None:
                visualizer[TRAIL].set_object(ribbon, mg.MeshBasicMaterial(color=COLOURS["trail"]))
        if options.contacts:
            for path in CONTACTS:
                disc = mg.Cylinder(gap, radius=CONTACT_RADIUS * s)
                visualizer[f"{path}/disc"].set_object(disc, mg.MeshBasicMaterial(color=COLOURS["contact"]))
                visualizer[f"{path}/disc"].set_transform(_rotation_x_quarter())
        if options.com:
            in_front = {"depthTest": False, "transparent": True, "opacity": 0.95}
            visualizer[COM_MARKER].set_object(
                mg.Sphere(COM_RADIUS * s), mg.MeshLambertMaterial(color=COLOURS["com"], **in_front)
            )
            disc = mg.Cylinder(gap, radius=COM_RADIUS * s)  # along y: turned onto the ground below
            visualizer[f"{COM_GROUND}/disc"].set_object(
                disc, mg.MeshBasicMaterial(color=COLOURS["com"], opacity=0.5, transparent=True)
            )
            visualizer[f"{COM_GROUND}/disc"].set_transform(_rotation_x_quarter())
        if options.velocity:
            for path, colour, extra in (
                (AXLE_VELOCITY, COLOURS["axle_velocity"], {}),
                (COM_VELOCITY, COLOURS["com_velocity"], {"depthTest": False, "transparent": True, "opacity": 0.95}),
            ):
                material = mg.MeshLambertMaterial(color=colour, **extra)
                visualizer[f"{path}/shaft"].set_object(_ShiftedCylinder(1.0, radius=ARROW_RADIUS * s), material)
                head = _ShiftedCylinder(ARROW_HEAD_LENGTH * s, radiusTop=0.0, radiusBottom=ARROW_HEAD_RADIUS * s)
                visualizer[f"{path}/head"].set_object(head, material)

    def _trail_geometry(self, height: float) -> mg.TriangularMeshGeometry | None:
        """A flat ribbon along the axle midpoint's path, or None if the robot does not travel."""
        width = max(TRAIL_WIDTH * self.scale, TRAIL_MIN_WIDTH * self._rough_size())
        path = self.trajectory.q[:, :2]
        kept = [path[0]]
        for point in path[1:]:
            if np.linalg.norm(point - kept[-1]) >= TRAIL_SPACING * width:
                kept.append(point)
        if len(kept) < 2:
            return None
        points = np.array(kept)
        tangents = np.gradient(points, axis=0)
        tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
        normals = np.column_stack([-tangents[:, 1], tangents[:, 0]])
        left = points + 0.5 * width * normals
        right = points - 0.5 * width * normals
        vertices = np.empty((2 * len(points), 3))
        vertices[0::2, :2], vertices[1::2, :2] = left, right
        vertices[:, 2] = height
        i = 2 * np.arange(len(points) - 1)
        faces = np.concatenate([np.column_stack([i, i + 1, i + 2]), np.column_stack([i + 1, i + 3, i + 2])])
        return mg.TriangularMeshGeometry(vertices, faces)


def _rotation_x_quarter() -> np.ndarray:
    """Turn meshcat's y-axis cylinders onto z (a flat disc on the ground)."""
    T = np.eye(4)
    T[1, 1], T[1, 2], T[2, 1], T[2, 2] = 0.0, -1.0, 1.0, 0.0
    return T


__all__ = [
    "AXLE_VELOCITY",
    "COLOURS",
    "COM_GROUND",
    "COM_MARKER",
    "COM_VELOCITY",
    "CONTACTS",
    "GROUND",
    "OVERLAY_ROOT",
    "ROBOT_ROOT",
    "TRAIL",
    "ReplayScene",
    "build_visual_model",
    "robot_node_path",
]
