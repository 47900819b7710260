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
    """The cross product of two 3-vectors (numpy's cross is generic over axes, and slow on 3-vectors)."""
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


def _directions(wheel: Wheel, rotation: np.ndarray) -> tuple[list[float], list[float], float]:
    """(a, n_hat, s) as Python floats: per-element numpy access costs more than the arithmetic."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation.tolist()
    x, y, z = wheel.axis_in_link.tolist()
    a = [r00 * x + r01 * y + r02 * z, r10 * x + r11 * y + r12 * z, r20 * x + r21 * y + r22 * z]
    s = math.sqrt(max(0.0, 1.0 - a[2] * a[2]))
    if s < FLAT_WHEEL_LIMIT:
        raise ConstraintError(
            f"wheel '{wheel.link}' lies flat (axle {[round(c, 9) for c in a]} vertical): no contact point"
        )
    n_hat = [-a[2] * a[0] / s, -a[2] * a[1] / s, (1.0 - a[2] * a[2]) / s]
    return a, n_hat, s


_Directions = tuple[list[float], list[float], float]


def _row_block(wheel: Wheel, directions: _Directions, J: np.ndarray) -> np.ndarray:
    """The wheel's three rows: e . J_v + r (e x n_hat) . J_omega for e = z, t, l (e . (n_hat x w) = (e x n_hat) . w)."""
    a, (n0, n1, n2), s = directions
    t0, t1 = a[1] / s, -a[0] / s  # t = a x z / s, horizontal
    l0, l1 = -t1, t0  # l = z x t
    r = wheel.radius
    block = np.array(
        [
            [0.0, 0.0, 1.0, -r * n1, r * n0, 0.0],  # z x n = (-n1, n0, 0)
            [t0, t1, 0.0, r * t1 * n2, -r * t0 * n2, r * (t0 * n1 - t1 * n0)],
            [l0, l1, 0.0, r * l1 * n2, -r * l0 * n2, r * (l0 * n1 - l1 * n0)],
        ]
    )
    return block @ J


def rows_after_kinematics(model: pin.Model, data: pin.Data, wheels: Sequence[Wheel]) -> np.ndarray:
    """Rows (3 n x nv) from data holding joint placements and Jacobians.

    Each wheel's placement comes from ``updateFramePlacement`` (one frame):
    reading ``data.oMf`` converts the whole vector of frames.
    """
    blocks = [
        _row_block(
            w,
            _directions(w, pin.updateFramePlacement(model, data, w.frame_id).rotation),
            pin.getFrameJacobian(model, data, w.frame_id, pin.LOCAL_WORLD_ALIGNED),
        )
        for w in wheels
    ]
    return np.vstack(blocks)


def rows_and_drift_after_kinematics(
    model: pin.Model, data: pin.Data, wheels: Sequence[Wheel]
) -> tuple[np.ndarray, np.ndarray]:
    """Rows (3 n x nv) and drift (3 n,) in one pass over the wheels.

    data holds joint placements, velocities, zero-v_dot accelerations and
    Jacobians (``computeAllTerms`` computes all of them).
    """
    blocks = []
    drift: list[float] = []
    for w in wheels:
        directions = _directions(w, pin.updateFramePlacement(model, data, w.frame_id).rotation)
        J = pin.getFrameJacobian(model, data, w.frame_id, pin.LOCAL_WORLD_ALIGNED)
        blocks.append(_row_block(w, directions, J))
        velocity = pin.getFrameVelocity(model, data, w.frame_id, pin.LOCAL_WORLD_ALIGNED)
        acceleration = pin.getFrameClassicalAcceleration(model, data, w.frame_id, pin.LOCAL_WORLD_ALIGNED)
        drift += _wheel_drift(w, directions, velocity, acceleration)
    return np.vstack(blocks), np.array(drift)


def compute_contact_rows(model: pin.Model, data: pin.Data, wheels: Sequence[Wheel], q: np.ndarray) -> np.ndarray:
    """All contact rows R(q) (3 n x nv), per wheel (height, longitudinal, lateral): R v = contact-frame v_m.

    Raises:
        ConstraintError: When a wheel lies flat.
    """
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    return rows_after_kinematics(model, data, wheels)


def _wheel_drift(wheel: Wheel, directions: _Directions, velocity: pin.Motion, acceleration: pin.Motion) -> list[float]:
    """The three drift terms of one wheel (module docstring), in Python floats."""
    a, n, s = directions
    v0, v1, v2, w0, w1, w2 = velocity.vector.tolist()
    c0, c1, c2, d0, d1, d2 = acceleration.vector.tolist()
    r = wheel.radius
    az = a[2]
    # a_dot = omega x a
    e0, e1, e2 = w1 * a[2] - w2 * a[1], w2 * a[0] - w0 * a[2], w0 * a[1] - w1 * a[0]
    s_rate = -az * e2 / s
    # n_hat_dot = (w_dot - s_dot n_hat) / s, w = z - a_z a
    m0 = (-e2 * a[0] - az * e0 - s_rate * n[0]) / s
    m1 = (-e2 * a[1] - az * e1 - s_rate * n[1]) / s
    m2 = (-e2 * a[2] - az * e2 - s_rate * n[2]) / s
    t0, t1 = a[1] / s, -a[0] / s
    u0, u1 = (e1 - s_rate * t0) / s, (-e0 - s_rate * t1) / s  # t_dot = (a_dot x z - s_dot t) / s
    l0, l1, k0, k1 = -t1, t0, -u1, u0  # l = z x t, l_dot = z x t_dot
    # v_m = v - r omega x n_hat ; a_m = a_c - r alpha x n_hat - r omega x n_hat_dot
    vm0 = v0 - r * (w1 * n[2] - w2 * n[1])
    vm1 = v1 - r * (w2 * n[0] - w0 * n[2])
    am0 = c0 - r * (d1 * n[2] - d2 * n[1]) - r * (w1 * m2 - w2 * m1)
    am1 = c1 - r * (d2 * n[0] - d0 * n[2]) - r * (w2 * m0 - w0 * m2)
    am2 = c2 - r * (d0 * n[1] - d1 * n[0]) - r * (w0 * m1 - w1 * m0)
    return [am2, u0 * vm0 + u1 * vm1 + t0 * am0 + t1 * am1, k0 * vm0 + k1 * vm1 + l0 * am0 + l1 * am1]


def drift_after_kinematics(model: pin.Model, data: pin.Data, wheels: Sequence[Wheel]) -> np.ndarray:
    """Drift (3 n,) from data holding placements, velocities and zero-v_dot accelerations."""
    out: list[float] = []
    for w in wheels:
        velocity = pin.getFrameVelocity(model, data, w.frame_id, pin.LOCAL_WORLD_ALIGNED)
        acceleration = pin.getFrameClassicalAcceleration(model, data, w.frame_id, pin.LOCAL_WORLD_ALIGNED)
        directions = _directions(w, pin.updateFramePlacement(model, data, w.frame_id).rotation)
        out += _wheel_drift(w, directions, velocity, acceleration)
    return np.array(out)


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
    "rows_and_drift_after_kinematics",
]
