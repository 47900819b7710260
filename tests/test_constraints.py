"""Rolling constraints: contact-point Jacobians checked two other ways."""

import numpy as np
import pinocchio as pin
import pytest
from helpers.robots import random_state

import wip_pin
from wip_pin.engine.constraints import compute_contact_rows

#: Agreement of Jacobians computed two ways, to rounding [-] (entries are O(1)).
JACOBIAN_TOLERANCE = 1e-12

#: Central finite-difference step on the configuration manifold [-].
FD_STEP = 1e-6
#: Agreement of finite differences with the analytic Jacobian: truncation
#: ~ step^2 and rounding ~ 1e-16 / step give ~1e-10 [m/s per unit v].
FD_TOLERANCE = 1e-8


def structural_constraint_matrix(wip):
    """A written from the model's structure: placements and radius read off Pinocchio.

    Left wheel at lateral offset +y_L: forward - y_L * yaw - r (alpha_dot + phi_left) = 0;
    right wheel likewise with its own offset; lateral velocity = 0.
    """
    model = wip.model
    left_joint = model.getJointId(wip.structure.left.joint)
    right_joint = model.getJointId(wip.structure.right.joint)
    r = model.jointPlacements[model.getJointId("root_pitch")].translation[2]  # pitch axis height = rolling radius
    A = np.zeros((3, model.nv))
    for row, joint in ((0, left_joint), (1, right_joint)):
        offset = model.jointPlacements[joint].translation[1]
        A[row, 0] = 1.0
        A[row, 2] = -offset
        A[row, 3] = -r
        A[row, model.idx_vs[joint]] = -r
    A[2, 1] = 1.0
    return A


def test_contact_jacobian_matches_the_structure(wip, rng):
    expected = structural_constraint_matrix(wip)
    for _ in range(50):
        q, _, _ = random_state(wip, rng)
        A = wip_pin.compute_constraint_matrix(wip, q)
        np.testing.assert_allclose(A, expected, atol=JACOBIAN_TOLERANCE)


def _material_contact_points(wip, q):
    """Positions (world) of the wheel material points that touch the ground at q."""
    pin.framesForwardKinematics(wip.model, wip.data, q)
    points = []
    for frame in (wip.wheel_frames.left, wip.wheel_frames.right):
        placement = wip.data.oMf[frame]
        contact_world = placement.translation - np.array([0.0, 0.0, wip.wheel_radius])
        points.append(placement.actInv(contact_world))
    return points


def _material_velocity_by_differences(wip, q, v):
    local = _material_contact_points(wip, q)
    moved = []
    for sign in (1.0, -1.0):
        qs = pin.integrate(wip.model, q, sign * FD_STEP * v)
        pin.framesForwardKinematics(wip.model, wip.data, qs)
        frames = (wip.wheel_frames.left, wip.wheel_frames.right)
        moved.append([wip.data.oMf[f].act(p) for f, p in zip(frames, local, strict=True)])
    return np.array([(moved[0][i] - moved[1][i]) / (2 * FD_STEP) for i in range(2)])


def test_contact_jacobian_matches_finite_differences_of_material_points(wip, rng):
    for _ in range(30):
        q, _, _ = random_state(wip, rng)
        v = rng.normal(size=wip.model.nv)  # any velocity, slipping or not
        fd = _material_velocity_by_differences(wip, q, v)
        analytic = wip_pin.compute_contact_velocities(wip, q, v)
        np.testing.assert_allclose(analytic, fd, atol=FD_TOLERANCE * (1 + np.linalg.norm(v)))


def test_material_contact_points_do_not_move_for_velocities_in_d(wip, rng):
    for _ in range(30):
        q, v, _ = random_state(wip, rng)
        fd = _material_velocity_by_differences(wip, q, v)
        assert np.max(np.abs(fd)) < FD_TOLERANCE * (1 + np.linalg.norm(v))
        assert np.max(np.abs(wip_pin.compute_contact_velocities(wip, q, v))) < JACOBIAN_TOLERANCE * (
            1 + np.linalg.norm(v)
        )


def test_constraint_has_rank_three_with_a_shared_lateral_row(wip, rng):
    q, _, _ = random_state(wip, rng)
    rows = compute_contact_rows(wip, q)
    assert np.linalg.matrix_rank(rows, tol=1e-9) == 3
    np.testing.assert_allclose(rows[2], rows[3], atol=JACOBIAN_TOLERANCE)
    contacts = wip_pin.compute_contact_kinematics(wip, q)
    vertical = contacts.jacobians[:, 2, :]
    assert np.max(np.abs(vertical)) < JACOBIAN_TOLERANCE  # the planar root keeps the wheels on the ground
    np.testing.assert_allclose(contacts.points[:, 2], 0.0, atol=JACOBIAN_TOLERANCE)


@pytest.mark.parametrize("basis", sorted(wip_pin.BASES))
@pytest.mark.parametrize("wheel_angles", wip_pin.WHEEL_ANGLE_CONVENTIONS)
def test_basis_spans_the_kernel(wip, rng, basis, wheel_angles):
    for _ in range(10):
        q, _, _ = random_state(wip, rng)
        A = wip_pin.compute_constraint_matrix(wip, q)
        S = wip_pin.compute_distribution_basis(wip, q, basis, wheel_angles)
        assert np.max(np.abs(A @ S)) < JACOBIAN_TOLERANCE * np.max(np.abs(S))
        assert np.linalg.matrix_rank(S) == 3
        E = wip_pin.engine.constraints.selection_matrix(wip, basis, wheel_angles)
        np.testing.assert_allclose(E @ S, np.eye(3), atol=JACOBIAN_TOLERANCE)


def test_drift_matches_finite_differences_of_the_constraint_matrix(wip, rng):
    """A_dot v = d/ds A(q + s v) v, for any v (in D or not)."""
    for _ in range(30):
        q, _, _ = random_state(wip, rng)
        v = rng.normal(size=wip.model.nv)
        plus = wip_pin.compute_constraint_matrix(wip, pin.integrate(wip.model, q, FD_STEP * v))
        minus = wip_pin.compute_constraint_matrix(wip, pin.integrate(wip.model, q, -FD_STEP * v))
        fd = (plus - minus) @ v / (2 * FD_STEP)
        np.testing.assert_allclose(wip_pin.compute_constraint_drift(wip, q, v), fd, atol=FD_TOLERANCE)


def test_case2_basis_is_the_papers_independent_velocities(wip, rng):
    """nu = (alpha_dot, phi_dot, theta_dot) with phi the mean absolute wheel angle."""
    q, v, _ = random_state(wip, rng)
    rates = wip_pin.rates_from_velocity(wip.layout, q, v, "absolute")
    S = wip_pin.compute_distribution_basis(wip, q, "case2")
    nu = np.linalg.lstsq(S, v, rcond=None)[0]
    np.testing.assert_allclose(nu, [rates[3], 0.5 * (rates[4] + rates[5]), rates[2]], atol=1e-12)
