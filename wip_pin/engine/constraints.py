r"""Rolling-without-slipping constraints from the wheel-ground contact kinematics.

For each wheel the material point at the ground contact must have zero
velocity: v_c = v_centre + omega x (p_contact - p_centre) = J_c(q) v = 0,
with J_c built from the wheel frame's LOCAL_WORLD_ALIGNED Jacobian. Each
contact gives a longitudinal row (along the wheel's rolling direction) and a
lateral row (along its axle). The WIP's axle stays horizontal, so the
vertical component vanishes identically, and both wheels share one axle, so
their lateral rows coincide: the constraint matrix A(q) (A v = 0) keeps the
two longitudinal rows and one lateral row, rank 3, and D = ker A has
dimension 3.

Row order of A: (left longitudinal, right longitudinal, lateral).

Bases S(q) of D (columns span D, A S = 0), named by their independent
velocities nu (v = S nu):

* ``body``:  (alpha_dot, v, theta_dot), v the axle midpoint's forward speed;
* ``case1``: (alpha_dot, phi1_dot, phi2_dot), the paper's Case I (SE(2));
* ``case2``: (alpha_dot, phi_dot, theta_dot) with phi = (phi1 + phi2)/2,
  the paper's Case II (SE(2) x S^1).

Wheel rates in ``case1``/``case2`` are absolute (about the axle from the
heading frame) by default, as in the paper's equations; pass
``wheel_angles="relative"`` for rates relative to the body. Each basis is
computed from A itself: S solves [A; E] S = [0; I], where E picks nu out of
v, so S_dot nu = -[A; E]^{-1} [A_dot S nu; 0].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from wip_pin.engine.coordinates import V_FORWARD, V_PITCH, V_YAW, check_wheel_angles
from wip_pin.exceptions import ChoiceError, ConstraintError

if TYPE_CHECKING:  # the model is an argument only: no import of the layer that builds it
    from wip_pin.engine.model import WipModel

#: Largest |lateral row difference| (relative to the row norm) accepted for
#: the two wheels to share one lateral constraint [-]. They agree to rounding
#: for any two wheels on one axle; a larger difference means the contact
#: geometry is inconsistent.
SHARED_ROW_TOLERANCE = 1e-9

#: Velocity bases of D, with the names of their independent velocities.
BASES = {
    "body": ("alpha_dot", "forward_velocity", "yaw_rate"),
    "case1": ("alpha_dot", "phi1_dot", "phi2_dot"),
    "case2": ("alpha_dot", "phi_dot", "yaw_rate"),
}

_Z = np.array([0.0, 0.0, 1.0])


def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


@dataclass(frozen=True)
class ContactKinematics:
    """Kinematics of the two wheel contacts at one configuration (world frame).

    Attributes:
        points: Contact points (2 x 3) [m], left then right.
        jacobians: Material contact-point velocity Jacobians (2 x 3 x nv).
        rolling_directions: Unit longitudinal directions (2 x 3).
        axle_directions: Unit lateral directions (2 x 3), along each axle.
    """

    points: np.ndarray
    jacobians: np.ndarray
    rolling_directions: np.ndarray
    axle_directions: np.ndarray


def _wheels(wip: WipModel) -> tuple[tuple[int, np.ndarray], tuple[int, np.ndarray]]:
    structure = wip.structure
    return (
        (wip.wheel_frames.left, structure.left.axis_in_joint),
        (wip.wheel_frames.right, structure.right.axis_in_joint),
    )


def compute_contact_kinematics(wip: WipModel, q: np.ndarray) -> ContactKinematics:
    """Contact points and material contact-point Jacobians of both wheels.

    The contact point is the lowest point of the wheel circle: p_centre - r n
    with n the upward vertical (the axle is horizontal). The material point
    there moves with v_centre + omega x (-r n), so J_c = J_v - [-r n]_x J_omega
    from the wheel frame's LOCAL_WORLD_ALIGNED Jacobian.
    """
    model, data = wip.model, wip.data
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    r = wip.wheel_radius
    points, jacobians, rolling, lateral = [], [], [], []
    for frame_id, axis in _wheels(wip):
        placement = data.oMf[frame_id]
        axle = placement.rotation @ axis
        if abs(axle @ _Z) > SHARED_ROW_TOLERANCE:
            raise ConstraintError(f"wheel axle {axle} is not horizontal: the rolling model assumes it is")
        offset = -r * _Z
        J = pin.getFrameJacobian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)
        points.append(placement.translation + offset)
        jacobians.append(J[:3] - _skew(offset) @ J[3:])
        forward = np.cross(axle, _Z)
        rolling.append(forward / np.linalg.norm(forward))
        lateral.append(np.cross(_Z, rolling[-1]))
    return ContactKinematics(np.array(points), np.array(jacobians), np.array(rolling), np.array(lateral))


def compute_contact_rows(wip: WipModel, q: np.ndarray) -> np.ndarray:
    """All four no-slip rows (4 x nv): left/right longitudinal, left/right lateral."""
    contacts = compute_contact_kinematics(wip, q)
    rows = [contacts.rolling_directions[i] @ contacts.jacobians[i] for i in range(2)]
    rows += [contacts.axle_directions[i] @ contacts.jacobians[i] for i in range(2)]
    return np.array(rows)


def _select_rows(rows: np.ndarray) -> np.ndarray:
    lateral_left, lateral_right = rows[2], rows[3]
    scale = max(float(np.linalg.norm(lateral_left)), 1.0)
    if np.linalg.norm(lateral_left - lateral_right) > SHARED_ROW_TOLERANCE * scale:
        raise ConstraintError("the lateral no-slip rows of the two wheels differ: the wheels do not share one axle")
    return rows[:3]


def compute_constraint_matrix(wip: WipModel, q: np.ndarray) -> np.ndarray:
    """A(q) (3 x nv) with A v = 0 the rolling constraints (rows: left, right, lateral)."""
    return _select_rows(compute_contact_rows(wip, q))


def compute_contact_velocities(wip: WipModel, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Velocity of each wheel's material contact point (2 x 3) [m/s], world frame."""
    contacts = compute_contact_kinematics(wip, q)
    return contacts.jacobians @ np.asarray(v, dtype=float)


def compute_constraint_drift(wip: WipModel, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    r"""A_dot(q, v) v (3,): the velocity-product part of d/dt (A v) [m/s^2].

    d/dt (A v) = A v_dot + A_dot v. For each row n^T J_c v (n the rolling or
    axle direction, J_c v the contact-point velocity c):
    A_dot v = n_dot^T c + n^T (a_centre + omega_dot x (-r z)), with a_centre
    the classical acceleration of the wheel centre and omega_dot the angular
    acceleration, both from Pinocchio's forward kinematics at zero joint
    acceleration, and n_dot = omega x n (the directions turn with the axle).
    """
    model, data = wip.model, wip.data
    v = np.asarray(v, dtype=float)
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    r = wip.wheel_radius
    offset = -r * _Z
    rows = []
    for frame_id, axis in _wheels(wip):
        axle = data.oMf[frame_id].rotation @ axis
        velocity = pin.getFrameVelocity(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)
        acceleration = pin.getFrameClassicalAcceleration(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)
        omega = velocity.angular
        contact_velocity = velocity.linear + np.cross(omega, offset)
        contact_drift = acceleration.linear + np.cross(acceleration.angular, offset)
        forward = np.cross(axle, _Z)
        norm = np.linalg.norm(forward)
        forward = forward / norm
        axle_rate = np.cross(omega, axle)
        forward_rate = np.cross(axle_rate, _Z) / norm
        forward_rate -= (forward_rate @ forward) * forward
        lateral = np.cross(_Z, forward)
        lateral_rate = np.cross(_Z, forward_rate)
        rows.append(
            (
                forward_rate @ contact_velocity + forward @ contact_drift,
                lateral_rate @ contact_velocity + lateral @ contact_drift,
            )
        )
    return np.array([rows[0][0], rows[1][0], rows[0][1]])


def selection_matrix(wip: WipModel, basis: str, wheel_angles: str = "absolute") -> np.ndarray:
    """E (3 x nv) with nu = E v for the named basis (see the module docstring)."""
    if basis not in BASES:
        raise ChoiceError("velocity basis", basis, BASES)
    check_wheel_angles(wheel_angles)
    E = np.zeros((3, wip.model.nv))
    E[0, V_PITCH] = 1.0
    left, right = wip.layout.wheel_v
    pitch = 1.0 if wheel_angles == "absolute" else 0.0
    if basis == "body":
        E[1, V_FORWARD] = 1.0
        E[2, V_YAW] = 1.0
    elif basis == "case1":
        E[1, left], E[1, V_PITCH] = 1.0, pitch
        E[2, right], E[2, V_PITCH] = 1.0, pitch
    else:
        E[1, left] = E[1, right] = 0.5
        E[1, V_PITCH] = pitch
        E[2, V_YAW] = 1.0
    return E


def compute_distribution_basis(
    wip: WipModel, q: np.ndarray, basis: str = "body", wheel_angles: str = "absolute"
) -> np.ndarray:
    """S(q) (nv x 3): v = S nu spans D = ker A, for the named basis."""
    A = compute_constraint_matrix(wip, q)
    E = selection_matrix(wip, basis, wheel_angles)
    rhs = np.vstack([np.zeros((3, 3)), np.eye(3)])
    return np.linalg.solve(np.vstack([A, E]), rhs)
