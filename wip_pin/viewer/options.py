"""What a replay is asked for, checked without importing meshcat or Pinocchio's visualizers.

The command line checks its options (and so refuses bad ones at once)
before the viewer's heavy modules are imported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wip_pin.exceptions import StateError

#: Fastest and slowest playback speeds accepted [-].
MAX_SPEED = 100.0
MIN_SPEED = 0.01


@dataclass(frozen=True)
class SceneOptions:
    """What to draw besides the robot.

    Attributes:
        ground: The ground slab.
        trail: The axle midpoint's path.
        contacts: The wheel contact points.
        com: The centre of mass and its ground projection.
        velocity: The velocity arrows (axle midpoint and centre of mass).
        velocity_arrow_time: Length of an arrow in seconds of motion [s].
        follow: Keep the robot in the middle of the view, framed at its own
            size (the ground and the trail move under it); for long runs, where
            a camera framing the whole path shows the robot a few pixels tall.
    """

    ground: bool = True
    trail: bool = True
    contacts: bool = True
    com: bool = True
    velocity: bool = True
    velocity_arrow_time: float = 0.5
    follow: bool = False

    def __post_init__(self) -> None:
        t = self.velocity_arrow_time
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not (np.isfinite(t) and t > 0):
            raise StateError("velocity_arrow_time", t, "a positive number of seconds")


def check_speed(speed: float) -> float:
    """``speed`` as a float, or :class:`StateError` unless MIN_SPEED <= speed <= MAX_SPEED."""
    if (
        isinstance(speed, bool)
        or not isinstance(speed, (int, float, np.floating, np.integer))
        or not math.isfinite(speed)
    ):
        raise StateError("speed", speed, f"a playback speed factor in [{MIN_SPEED:g}, {MAX_SPEED:g}]")
    if not MIN_SPEED <= float(speed) <= MAX_SPEED:
        raise StateError("speed", speed, f"a playback speed factor in [{MIN_SPEED:g}, {MAX_SPEED:g}]")
    return float(speed)


__all__ = ["MAX_SPEED", "MIN_SPEED", "SceneOptions", "check_speed"]
