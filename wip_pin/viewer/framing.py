r"""A camera that frames the whole motion, for a viewer whose camera orbits the world origin.

meshcat 0.3.2's camera orbits the origin of its world and its camera-target
helpers do not exist, so the replay moves the scene instead: everything it
draws lives under ``/meshcat``, whose transform is a translation by
:attr:`Framing.offset` = -(centre of the motion's bounding box). The motion
then sits around the origin and the camera is placed on a sphere around it.

The camera looks at the motion from the side: perpendicular to the main
direction of travel (the principal axis of the axle midpoint's path,
oriented from start to end), from the right of that direction, raised by
:data:`CAMERA_ELEVATION`. The direction of travel then runs left to right on
screen. Its distance fits the bounding box into meshcat's perspective camera
(whose vertical field of view is set to :data:`CAMERA_FIELD_OF_VIEW`) for a window of aspect
:data:`ASSUMED_ASPECT` or wider, with :data:`FRAMING_MARGIN` to spare.

Coordinates: meshcat's world is z-up like Pinocchio's; its camera object
sits in the node ``/Cameras/default/rotated``, turned by +90 degrees about x,
so a world point (x, y, z) is (x, z, -y) in the camera's parent frame
(:func:`camera_position_property`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Vertical field of view given to meshcat's perspective camera [rad]
#: (meshcat's 75 degrees distorts a robot near the edge of the frame).
CAMERA_FIELD_OF_VIEW = math.radians(40.0)
#: meshcat's default far clipping distance [m] (raised when the scene needs it).
CAMERA_FAR = 100.0
#: Width / height of the window the framing is designed for (a laptop screen).
ASSUMED_ASPECT = 16.0 / 9.0
#: Height of the camera above the horizontal through the motion's centre [rad].
CAMERA_ELEVATION = math.radians(25.0)
#: Extra room around the bounding box on screen [-].
FRAMING_MARGIN = 1.15
#: Paths shorter than this (relative to the robot's size) have no direction
#: of travel: the camera then looks along the robot's initial heading's
#: right-hand side [-].
STATIONARY_FRACTION = 1e-3


@dataclass(frozen=True)
class Framing:
    """Where the scene and the camera go.

    Attributes:
        lower: Lower corner of the motion's bounding box, world frame [m].
        upper: Upper corner [m].
        offset: Translation applied to the whole scene: -(box centre) [m].
        travel_direction: Unit horizontal direction of travel (3,), world frame.
        camera_position: Camera position in the shifted world (the camera
            orbits its origin) [m].
        camera_far: Far clipping distance the camera needs [m].
        field_of_view: Vertical field of view of the camera [deg] (three.js unit).
    """

    lower: np.ndarray
    upper: np.ndarray
    offset: np.ndarray
    travel_direction: np.ndarray
    camera_position: np.ndarray
    camera_far: float
    field_of_view: float = math.degrees(CAMERA_FIELD_OF_VIEW)

    @property
    def size(self) -> float:
        """Largest side of the bounding box [m]."""
        return float(np.max(self.upper - self.lower))


def compute_travel_direction(path_xy: np.ndarray, initial_heading: float, robot_size: float) -> np.ndarray:
    """Unit horizontal direction of travel (3,): principal axis of the path, start to end.

    Args:
        path_xy: (N, 2) axle midpoint positions [m].
        initial_heading: Heading at the start [rad], used when the robot
            does not travel.
        robot_size: Length scale of the robot [m].
    """
    points = np.asarray(path_xy, dtype=float)
    spread = points - points.mean(axis=0)
    if len(points) < 2 or np.max(np.linalg.norm(spread, axis=1)) <= STATIONARY_FRACTION * robot_size:
        direction = np.array([math.cos(initial_heading), math.sin(initial_heading)])
    else:
        _, _, vt = np.linalg.svd(spread, full_matrices=False)
        direction = vt[0]
        displacement = points[-1] - points[0]
        reference = displacement if np.linalg.norm(displacement) > 0 else points[np.argmax(spread @ direction)]
        if direction @ reference < 0:
            direction = -direction
    return np.array([direction[0], direction[1], 0.0])


def compute_framing(
    lower: np.ndarray,
    upper: np.ndarray,
    path_xy: np.ndarray,
    initial_heading: float,
    aspect: float = ASSUMED_ASPECT,
) -> Framing:
    """Scene offset and camera position that show the box ``lower``..``upper``.

    Args:
        lower: Lower corner of everything drawn over the whole motion [m].
        upper: Upper corner [m].
        path_xy: (N, 2) axle midpoint positions, for the direction of travel [m].
        initial_heading: Heading at the start [rad].
        aspect: Window width / height the framing must fit.

    Returns:
        The :class:`Framing`.
    """
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    centre = 0.5 * (lower + upper)
    size = float(np.max(upper - lower))
    travel = compute_travel_direction(path_xy, initial_heading, size)
    side = np.array([travel[1], -travel[0], 0.0])  # the right of the direction of travel
    corners = np.array(np.meshgrid(*zip(lower, upper, strict=True), indexing="ij")).reshape(3, -1).T
    relative = corners - centre
    half_along = float(np.max(np.abs(relative @ travel)))
    half_across = float(np.max(np.abs(relative @ side)))
    half_height = float(np.max(np.abs(relative[:, 2])))
    tan_vertical = math.tan(CAMERA_FIELD_OF_VIEW / 2.0)
    tan_horizontal = aspect * tan_vertical
    apparent_height = half_height * math.cos(CAMERA_ELEVATION) + half_across * math.sin(CAMERA_ELEVATION)
    distance = half_across + FRAMING_MARGIN * max(half_along / tan_horizontal, apparent_height / tan_vertical)
    view = side * math.cos(CAMERA_ELEVATION) + np.array([0.0, 0.0, math.sin(CAMERA_ELEVATION)])
    camera = distance * view
    far = max(CAMERA_FAR, 2.0 * (distance + size))
    return Framing(lower, upper, -centre, travel, camera, far)


def camera_position_property(position: np.ndarray) -> list[float]:
    """Meshcat's camera ``position`` property for a camera at world ``position`` (x, z, -y)."""
    x, y, z = (float(c) for c in position)
    return [x, z, -y]


__all__ = [
    "ASSUMED_ASPECT",
    "CAMERA_ELEVATION",
    "CAMERA_FAR",
    "CAMERA_FIELD_OF_VIEW",
    "FRAMING_MARGIN",
    "Framing",
    "camera_position_property",
    "compute_framing",
    "compute_travel_direction",
]
