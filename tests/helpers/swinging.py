"""A robot whose body swings freely through upright: wheels large enough for the body to pass under the axle."""

from __future__ import annotations

import math

import wip_pin
from wip_pin.robot.parameters import disc_inertia


def swinging_parameters(params: wip_pin.WipParameters) -> wip_pin.WipParameters:
    """The robot with wheels so large that its body swings freely through the bottom.

    No real robot can run 20 s unpowered without falling over; with wheels
    1.2 times the body's reach, the ground never interferes and the body
    swings like a pendulum on its rolling axle: the energy test needs a
    motion that lasts.
    """
    bx, _, bz = params.body_box_size
    reach = math.hypot(0.5 * bx, params.com_distance + 0.5 * bz)
    radius = 1.2 * reach
    axial, diametral = disc_inertia(params.wheel_mass, radius, 0.1 * radius)
    return params.with_values(wheel_radius=radius, wheel_inertia_axial=axial, wheel_inertia_diametral=diametral)
