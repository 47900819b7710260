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

from wip_pin.engine.coordinates import V_FORWARD, V_PITCH, V_YAW, check_wheel_angles
from wip_pin.engine.rolling.contacts import (
    compute_contact_frames,
    compute_contact_points,
    compute_contact_rows_and_drift,
)
from wip_pin.engine.rolling.contacts import compute_contact_rows as general_contact_rows
from wip_pin.engine.rolling.wheels import Wheel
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


def rolling_wheels(wip: WipModel) -> tuple[Wheel, Wheel]:
    """The WIP's two wheels as wheels of the general rolling engine (left, right)."""
    model, structure = wip.model, wip.structure
    left, right = (
        Wheel(
            info.link,
            info.joint,
            wip.wheel_radius,
            np.asarray(info.axis_in_joint, dtype=float),
            frame,
            model.getJointId(info.joint),
        )
        for info, frame in ((structure.left, wip.wheel_frames.left), (structure.right, wip.wheel_frames.right))
    )
    return left, right


def _check_horizontal_axles(wip: WipModel, wheels: tuple[Wheel, Wheel]) -> None:
    """Raise unless both axles are horizontal (data holds the frame placements)."""
    for wheel in wheels:
        axle = wip.data.oMf[wheel.frame_id].rotation @ wheel.axis_in_link
        if abs(axle @ _Z) > SHARED_ROW_TOLERANCE:
            raise ConstraintError(f"wheel axle {axle} is not horizontal: the rolling model assumes it is")


def compute_contact_kinematics(wip: WipModel, q: np.ndarray) -> ContactKinematics:
    """Contact points and material contact-point Jacobians of both wheels (the general rolling engine's).

    The contact point is the lowest point of the wheel circle: p_centre - r n
    with n the upward vertical (the axle is horizontal). The material point
    there moves with v_centre + omega x (-r n); the engine's rows give its
    velocity in the contact frame (z, t, l), so J_c = [z t l]^T rows.
    """
    model, data = wip.model, wip.data
    wheels = rolling_wheels(wip)
    rows = general_contact_rows(model, data, wheels, q).reshape(2, 3, model.nv)
    frames = compute_contact_frames(model, data, wheels, q)
    _check_horizontal_axles(wip, wheels)
    jacobians = np.einsum("wij,wik->wjk", frames, rows)  # [z t l]^T (rows in z, t, l)
    points = compute_contact_points(model, data, wheels, q)
    return ContactKinematics(points, jacobians, frames[:, 1].copy(), frames[:, 2].copy())


def compute_contact_rows(wip: WipModel, q: np.ndarray) -> np.ndarray:
    """All four no-slip rows (4 x nv): left/right longitudinal, left/right lateral."""
    rows = general_contact_rows(wip.model, wip.data, rolling_wheels(wip), q)
    return rows[[1, 4, 2, 5]]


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

    The general rolling engine's drift of the rows (left longitudinal, right
    longitudinal, left lateral): for each row n^T J_c v it is
    n_dot^T v_c + n^T (a_centre + omega_dot x (p - c) + omega x (p_dot - c_dot)),
    from Pinocchio's forward kinematics at zero joint acceleration; with the
    WIP's horizontal axles the contact point stays below the centre, so the
    last term vanishes.
    """
    _, drift = compute_contact_rows_and_drift(wip.model, wip.data, rolling_wheels(wip), q, np.asarray(v, dtype=float))
    return drift[[1, 4, 2]]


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
