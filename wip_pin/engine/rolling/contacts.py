r"""Contact rows of thin rolling discs on the ground plane, and their exact drift.

For a wheel with centre c, world axle a and radius r, the contact point is

    p = c - r n_hat,   n_hat = unit(z - (z . a) a),

the lowest point of the wheel circle at any lean and steer. Its contact frame
is (z, t, l): the upward vertical z, the rolling direction t = unit(a x z)
= a x n_hat and the horizontal lateral direction l = z x t. The material
point of the wheel at p moves with

    v_m = v_c + omega x (p - c) = J_m(q) v,   J_m = J_v - [p - c]_x J_omega,

from the wheel frame's LOCAL_WORLD_ALIGNED Jacobian (J_v; J_omega). Each
wheel gives three rows, in this order:

* height:       z . J_m, the velocity form of the holonomic row
  c_z - r sqrt(1 - a_z^2) = ground height (p moves over the wheel along the
  rim tangent t, which is horizontal, so z . p_dot = z . v_m);
* longitudinal: t . J_m (no slip along the rolling direction);
* lateral:      l . J_m (no slip sideways).

Drift: the part of d/dt (e . J_m v) that does not depend on v_dot, for each
row direction e, is

    e_dot . v_m + e . (a_c0 + alpha_0 x (p - c) + omega x (p_dot - c_dot)),

with a_c0, alpha_0 the classical acceleration of the centre and the angular
acceleration at v_dot = 0 (Pinocchio's forward kinematics with zero
acceleration), and p_dot - c_dot = -r n_hat_dot, the rate of the geometric
contact point relative to the centre. That last term is where a point
contact on a material point goes wrong: the material point would give
omega x (omega x (p - c)), its centripetal acceleration r omega^2 toward
the centre, which the moving contact point does not have.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from wip_pin.engine.rolling.wheels import Wheel
from wip_pin.exceptions import ConstraintError

#: Smallest |a x z| (the sine of the angle between axle and vertical) at
#: which the contact point is defined [-]: a disc lying flat touches the
#: ground along its whole rim, and n_hat divides by this sine.
FLAT_WHEEL_LIMIT = 1e-6

#: Row kinds of each wheel, in row order.
ROW_KINDS = ("height", "longitudinal", "lateral")

_Z = np.array([0.0, 0.0, 1.0])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for 3-vectors (numpy's cross is generic over axes and costs ~50x more on 3-vectors)."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _contact_directions(axle: np.ndarray, link: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(n_hat, t, l, s) for a world axle a, s = |a x z| = sqrt(1 - a_z^2)."""
    s = math.sqrt(max(0.0, 1.0 - axle[2] * axle[2]))
    if s < FLAT_WHEEL_LIMIT:
        axle_text = np.round(axle, 9).tolist()
        raise ConstraintError(f"wheel '{link}' lies flat (axle {axle_text} vertical): it has no contact point")
    n_hat = (_Z - axle[2] * axle) / s
    t = _cross(axle, _Z) / s
    return n_hat, t, _cross(_Z, t), s


def compute_contact_points(model: pin.Model, data: pin.Data, wheels: Sequence[Wheel], q: np.ndarray) -> np.ndarray:
    """Contact points p = c - r n_hat of every wheel (n x 3) [m], world frame."""
    pin.framesForwardKinematics(model, data, q)
    points = []
    for wheel in wheels:
        placement = data.oMf[wheel.frame_id]
        n_hat, _, _, _ = _contact_directions(placement.rotation @ wheel.axis_in_link, wheel.link)
        points.append(placement.translation - wheel.radius * n_hat)
    return np.array(points).reshape(len(wheels), 3)


def compute_contact_frames(model: pin.Model, data: pin.Data, wheels: Sequence[Wheel], q: np.ndarray) -> np.ndarray:
    """Contact frames (n x 3 x 3): rows z, t, l of each wheel (the rows' directions)."""
    pin.framesForwardKinematics(model, data, q)
    frames = []
    for wheel in wheels:
        _, t, lateral, _ = _contact_directions(data.oMf[wheel.frame_id].rotation @ wheel.axis_in_link, wheel.link)
        frames.append(np.array([_Z, t, lateral]))
    return np.array(frames).reshape(len(wheels), 3, 3)


def rows_after_kinematics(model: pin.Model, data: pin.Data, wheels: Sequence[Wheel]) -> np.ndarray:
    """Rows (3 n x nv) from data holding joint Jacobians and frame placements."""
    rows = np.empty((3 * len(wheels), model.nv))
    for k, wheel in enumerate(wheels):
        placement = data.oMf[wheel.frame_id]
        n_hat, t, lateral, _ = _contact_directions(placement.rotation @ wheel.axis_in_link, wheel.link)
        J = pin.getFrameJacobian(model, data, wheel.frame_id, pin.LOCAL_WORLD_ALIGNED)
        J_material = J[:3] + wheel.radius * _skew(n_hat) @ J[3:]  # J_v - [p - c]_x J_omega, p - c = -r n_hat
        rows[3 * k] = J_material[2]
        rows[3 * k + 1] = t @ J_material
        rows[3 * k + 2] = lateral @ J_material
    return rows


def compute_contact_rows(model: pin.Model, data: pin.Data, wheels: Sequence[Wheel], q: np.ndarray) -> np.ndarray:
    """All contact rows R(q) (3 n x nv), per wheel (height, longitudinal, lateral): R v = contact-frame v_m.

    Raises:
        ConstraintError: When a wheel lies flat.
    """
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    return rows_after_kinematics(model, data, wheels)


def drift_after_kinematics(model: pin.Model, data: pin.Data, wheels: Sequence[Wheel]) -> np.ndarray:
    """Drift (3 n,) from data holding placements, velocities and zero-v_dot accelerations."""
    drift = np.empty(3 * len(wheels))
    for k, wheel in enumerate(wheels):
        placement = data.oMf[wheel.frame_id]
        axle = placement.rotation @ wheel.axis_in_link
        n_hat, t, lateral, s = _contact_directions(axle, wheel.link)
        velocity = pin.getFrameVelocity(model, data, wheel.frame_id, pin.LOCAL_WORLD_ALIGNED)
        acceleration = pin.getFrameClassicalAcceleration(model, data, wheel.frame_id, pin.LOCAL_WORLD_ALIGNED)
        omega = velocity.angular
        r = wheel.radius
        axle_rate = _cross(omega, axle)
        s_rate = -axle[2] * axle_rate[2] / s
        w_rate = -axle_rate[2] * axle - axle[2] * axle_rate  # d/dt (z - a_z a)
        n_hat_rate = (w_rate - s_rate * n_hat) / s
        t_rate = (_cross(axle_rate, _Z) - s_rate * t) / s
        lateral_rate = _cross(_Z, t_rate)
        v_material = velocity.linear - r * _cross(omega, n_hat)
        a_material = acceleration.linear - r * _cross(acceleration.angular, n_hat) - r * _cross(omega, n_hat_rate)
        drift[3 * k] = a_material[2]
        drift[3 * k + 1] = t_rate @ v_material + t @ a_material
        drift[3 * k + 2] = lateral_rate @ v_material + lateral @ a_material
    return drift


def compute_contact_rows_and_drift(
    model: pin.Model, data: pin.Data, wheels: Sequence[Wheel], q: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """R(q) (3 n x nv) and its drift b (3 n,) with d/dt (R v) = R v_dot + b [m/s^2].

    Raises:
        ConstraintError: When a wheel lies flat.
    """
    pin.computeJointJacobians(model, data, q)
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    return rows_after_kinematics(model, data, wheels), drift_after_kinematics(model, data, wheels)


def compute_contact_heights(
    model: pin.Model, data: pin.Data, wheels: Sequence[Wheel], q: np.ndarray, ground_height: float = 0.0
) -> np.ndarray:
    """Height of each contact point above the ground plane (n,) [m]: the holonomic rows' values."""
    return compute_contact_points(model, data, wheels, q)[:, 2] - ground_height


__all__ = [
    "FLAT_WHEEL_LIMIT",
    "ROW_KINDS",
    "compute_contact_frames",
    "compute_contact_heights",
    "compute_contact_points",
    "compute_contact_rows",
    "compute_contact_rows_and_drift",
    "drift_after_kinematics",
    "rows_after_kinematics",
]
