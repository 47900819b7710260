"""States of the rolling disc shared by the rolling tests."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from wip_pin.engine.rolling.model import starting_configuration


def disc_state(disc, lean: float, spin: float):
    """Upright-ish disc rolling along x: axle along y turned by the lean about x, spin about the axle."""
    model, wheel = disc.model, disc.wheels[0]
    r = wheel.radius
    q = starting_configuration(model, disc.wheels)
    rotation = pin.exp3(np.array([lean, 0.0, 0.0])) @ pin.XYZQUATToSE3(q[:7]).rotation
    axle = rotation @ wheel.axis_in_link
    n_hat = np.array([0.0, 0.0, 1.0]) - axle[2] * axle
    n_hat /= np.linalg.norm(n_hat)
    centre = r * n_hat
    omega = spin * axle
    velocity = -np.cross(omega, -r * n_hat)
    q[:7] = pin.SE3ToXYZQUAT(pin.SE3(rotation, centre))
    v = np.concatenate([rotation.T @ velocity, rotation.T @ omega])
    return q, v


def leans(disc, run) -> np.ndarray:
    data = disc.model.createData()
    out = []
    for q in run.q:
        pin.framesForwardKinematics(disc.model, data, q)
        axle = data.oMf[disc.wheels[0].frame_id].rotation @ disc.wheels[0].axis_in_link
        out.append(math.asin(axle[2]))
    return np.array(out)
