"""Constrained dynamics: projection against Pinocchio's KKT solve, energy, symmetry."""

import numpy as np
import pinocchio as pin
import pytest
from helpers.robots import random_state, relative_difference

import wip_pin
from wip_pin.engine.dynamics import body_state

#: Projection vs KKT agreement [-]: both are direct solves of well-conditioned
#: systems (cond(M) < 1e6 for our robots), so they agree to ~1e-13; the
#: issue asks for 1e-10.
KKT_AGREEMENT = 1e-10

#: Number of random states for the two-path comparison (the issue asks >= 200).
KKT_STATES = 200

#: Central finite-difference step in time for dE/dt [s]: truncation error
#: ~ step^2 |E'''| ~ 1e-12 relative, rounding ~ 1e-16 / step ~ 1e-10.
ENERGY_FD_STEP = 1e-6
#: Agreement of dE/dt (finite differences) with the motor power, relative to
#: the size of the power terms [-]: dominated by the rounding above.
ENERGY_RATE_TOLERANCE = 1e-7

#: Symmetry: accelerations at any x, y, theta, wheel angles equal those at the
#: origin to rounding of the rotated Jacobians [-].
SYMMETRY_TOLERANCE = 1e-11

#: Symmetry of S^T M S to rounding, relative to its norm [-].
SYMMETRY_OF_MASS_TOLERANCE = 1e-13


def test_projection_agrees_with_kkt_solve(wip, rng):
    worst_a = worst_lambda = 0.0
    for _ in range(KKT_STATES):
        q, v, tau = random_state(wip, rng)
        projected = wip_pin.compute_constrained_dynamics(wip, q, v, tau)
        a_kkt, lambda_kkt = wip_pin.compute_kkt_dynamics(wip, q, v, tau)
        worst_a = max(worst_a, relative_difference(projected.a, a_kkt))
        worst_lambda = max(worst_lambda, relative_difference(projected.multipliers, lambda_kkt))
    assert worst_a < KKT_AGREEMENT
    assert worst_lambda < KKT_AGREEMENT


def test_multipliers_balance_the_equations_of_motion(wip, rng):
    """M a + h = B tau + A^T lambda, with Pinocchio's rnea as the left side."""
    for _ in range(50):
        q, v, tau = random_state(wip, rng)
        result = wip_pin.compute_constrained_dynamics(wip, q, v, tau)
        A = wip_pin.compute_constraint_matrix(wip, q)
        inverse_dynamics = pin.rnea(wip.model, wip.data, q, v, result.a)
        rhs = wip.actuation_matrix() @ tau + A.T @ result.multipliers
        assert relative_difference(inverse_dynamics, rhs) < KKT_AGREEMENT


def test_acceleration_keeps_the_constraint(wip, rng):
    """d/dt (A v) = A a + A_dot v = 0 on the solution."""
    for _ in range(50):
        q, v, tau = random_state(wip, rng)
        a = wip_pin.compute_constrained_dynamics(wip, q, v, tau).a
        A = wip_pin.compute_constraint_matrix(wip, q)
        drift = wip_pin.compute_constraint_drift(wip, q, v)
        assert np.linalg.norm(A @ a + drift) < KKT_AGREEMENT * np.linalg.norm(a)


def _energy_rate_by_differences(wip, q, v, a):
    def energy(s):
        qs = pin.integrate(wip.model, q, s * v + 0.5 * s * s * a)
        return wip_pin.compute_energy(wip, qs, v + s * a)

    h = ENERGY_FD_STEP
    return (energy(h) - energy(-h)) / (2 * h)


@pytest.mark.parametrize("torque", ["zero", "random"])
def test_energy_balance(wip, rng, torque):
    """dE/dt = motor power (zero with zero torque): constraint forces do no work."""
    for _ in range(40):
        q, v, tau = random_state(wip, rng)
        if torque == "zero":
            tau = np.zeros(2)
        a = wip_pin.compute_constrained_dynamics(wip, q, v, tau).a
        rate = _energy_rate_by_differences(wip, q, v, a)
        power = wip_pin.compute_motor_power(wip, v, tau)
        M = pin.crba(wip.model, wip.data, q)
        scale = abs(v @ M @ a) + abs(power) + abs(wip_pin.compute_potential_energy(wip, q)) * np.linalg.norm(v)
        assert abs(rate - power) < ENERGY_RATE_TOLERANCE * scale


def test_reduced_accelerations_do_not_depend_on_group_variables(wip, rng):
    for _ in range(40):
        alpha = rng.uniform(-1.2, 1.2)
        nu = rng.normal(size=3)
        tau = rng.normal(size=2)
        reference = np.array(wip.reduced_accelerations(alpha, *nu, *tau))
        q = wip.configuration(
            x=rng.uniform(-10, 10),
            y=rng.uniform(-10, 10),
            theta=rng.uniform(-np.pi, np.pi),
            alpha=alpha,
            phi_left=rng.uniform(-np.pi, np.pi),
            phi_right=rng.uniform(-np.pi, np.pi),
        )
        S = wip_pin.compute_distribution_basis(wip, q, "body")
        moved = wip_pin.compute_constrained_dynamics(wip, q, S @ nu, tau).nu_dot
        assert relative_difference(moved, reference) < SYMMETRY_TOLERANCE


def test_upright_is_an_unstable_equilibrium(wip):
    at_rest = np.array(wip.reduced_accelerations(0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    assert np.all(np.abs(at_rest) < 1e-12)
    for alpha in (1e-3, 0.05, 0.3):
        alpha_ddot, _, _ = wip.reduced_accelerations(alpha, 0.0, 0.0, 0.0, 0.0, 0.0)
        assert alpha_ddot > 0.0
        mirrored, _, _ = wip.reduced_accelerations(-alpha, 0.0, 0.0, 0.0, 0.0, 0.0)
        assert mirrored == pytest.approx(-alpha_ddot, rel=1e-12)


def test_forward_torque_accelerates_forward_and_pitches_back(wip):
    """Both motors forward: the wheels push the robot forward, the reaction tilts the body back."""
    alpha_ddot, v_dot, theta_ddot = wip.reduced_accelerations(0.0, 0.0, 0.0, 0.0, 0.1, 0.1)
    assert v_dot > 0.0
    assert alpha_ddot < 0.0
    assert abs(theta_ddot) < 1e-12
    _, _, yaw = wip.reduced_accelerations(0.0, 0.0, 0.0, 0.0, -0.1, 0.1)
    assert yaw > 0.0  # right wheel forward, left back: counter-clockwise


@pytest.mark.parametrize("basis", sorted(wip_pin.BASES))
def test_reduced_mass_matrix_is_symmetric_positive_definite(wip, rng, basis):
    for _ in range(30):
        q, _, _ = random_state(wip, rng)
        Mr = wip_pin.compute_reduced_mass_matrix(wip, q, basis)
        assert np.linalg.norm(Mr - Mr.T) <= SYMMETRY_OF_MASS_TOLERANCE * np.linalg.norm(Mr)
        assert np.min(np.linalg.eigvalsh(0.5 * (Mr + Mr.T))) > 0.0


@pytest.mark.parametrize("basis", sorted(wip_pin.BASES))
def test_bases_give_the_same_motion(wip, rng, basis):
    """The full acceleration does not depend on which basis of D the projection uses."""
    for _ in range(30):
        q, v, tau = random_state(wip, rng)
        reference = wip_pin.compute_constrained_dynamics(wip, q, v, tau, "body").a
        other = wip_pin.compute_constrained_dynamics(wip, q, v, tau, basis).a
        assert relative_difference(other, reference) < KKT_AGREEMENT


def test_momenta_are_derivatives_of_the_kinetic_energy(wip, rng):
    """p_i = d/ds T(q, v + s (xi_i)_Q) at s = 0, by central differences of Pinocchio's T."""
    from wip_pin.engine.dynamics import compute_group_generators

    step = 1e-4  # T is quadratic in s: central differences are exact up to rounding
    for _ in range(30):
        q, v, _ = random_state(wip, rng)
        p = wip_pin.compute_nonholonomic_momenta(wip, q, v)
        generators = compute_group_generators(wip, q)
        for i in range(2):
            xi = generators[:, i]
            t_plus = wip_pin.compute_kinetic_energy(wip, q, v + step * xi)
            t_minus = wip_pin.compute_kinetic_energy(wip, q, v - step * xi)
            assert (t_plus - t_minus) / (2 * step) == pytest.approx(p[i], rel=1e-8, abs=1e-10)


def test_generators_are_the_papers_vector_fields(wip, rng):
    """(xi_1)_Q: both wheels +1 rad/s, forward r; (xi_2)_Q: yaw 1 rad/s, wheels -+d/(2r)."""
    from wip_pin.engine.dynamics import compute_group_generators

    q, _, _ = random_state(wip, rng)
    xi = compute_group_generators(wip, q)
    rates = np.column_stack([wip_pin.rates_from_velocity(wip.layout, q, xi[:, i], "absolute") for i in range(2)])
    theta = wip_pin.paper_configuration(wip.layout, q)[2]
    r, d = wip.wheel_radius, wip.track_width
    np.testing.assert_allclose(rates[:, 0], [r * np.cos(theta), r * np.sin(theta), 0, 0, 1, 1], atol=1e-14)
    np.testing.assert_allclose(rates[:, 1], [0, 0, 1, 0, -d / (2 * r), d / (2 * r)], atol=1e-14)


def test_velocity_outside_d_is_refused(default_wip):
    q = default_wip.configuration(alpha=0.2)
    v = np.zeros(6)
    v[1] = 0.5  # sideways slip
    with pytest.raises(wip_pin.StateError, match="rolls without slipping"):
        wip_pin.compute_constrained_dynamics(default_wip, q, v, np.zeros(2))


def test_reduced_accelerations_match_the_projection(wip, rng):
    """The public fast path (one KKT call with the cached A) against the general projection."""
    for _ in range(20):
        alpha = rng.uniform(-1.2, 1.2)
        nu = rng.normal(size=3)
        tau = rng.normal(size=2)
        q, v = body_state(wip, alpha, *nu)
        projected = wip_pin.compute_constrained_dynamics(wip, q, v, tau, "body").nu_dot
        assert relative_difference(wip.reduced_accelerations(alpha, *nu, *tau), projected) < KKT_AGREEMENT


def test_model_mass_and_potential_match_the_parameters(wip):
    params = wip.params
    assert sum(inertia.mass for inertia in wip.model.inertias) == pytest.approx(params.total_mass, rel=1e-14)
    q = wip.configuration()
    r, b, g = params.wheel_radius, params.com_distance, params.gravity
    expected = g * (params.body_mass * (r + b) + 2 * params.wheel_mass * r)
    assert wip_pin.compute_potential_energy(wip, q) == pytest.approx(expected, rel=1e-14)


def test_momentum_rates_match_differences_along_the_motion(wip, rng):
    """p_dot from Pinocchio's Coriolis matrix equals d/dt p along the KKT solution."""
    step = 1e-6  # [s] central differences: error ~ step^2 |p'''|, rounding ~ 1e-16 / step
    for _ in range(30):
        q, v, tau = random_state(wip, rng)
        a, _ = wip_pin.compute_kkt_dynamics(wip, q, v, tau)

        def momenta(s, q=q, v=v, a=a):
            qs = pin.integrate(wip.model, q, s * v + 0.5 * s * s * a)
            return wip_pin.compute_nonholonomic_momenta(wip, qs, v + s * a)

        fd = (momenta(step) - momenta(-step)) / (2 * step)
        rates = wip_pin.engine.dynamics.compute_momentum_rates(wip, q, v, tau)
        np.testing.assert_allclose(rates, fd, rtol=1e-6, atol=1e-7 * (1 + np.abs(fd).max()))


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda w, q: wip_pin.compute_energy(w, q[:5], np.zeros(6)), "'q'"),
        (lambda w, q: wip_pin.compute_kkt_dynamics(w, q, np.zeros(5), np.zeros(2)), "'v'"),
        (lambda w, q: wip_pin.compute_constrained_dynamics(w, q, np.zeros(6), np.zeros(3)), "'tau'"),
        (lambda w, q: wip_pin.compute_nonholonomic_momenta(w, q, np.full(6, np.nan)), "finite"),
        (lambda w, q: wip_pin.engine.dynamics.compute_momentum_rates(w, q, np.zeros(6), np.array(["a", "b"])), "'tau'"),
    ],
)
def test_wrong_vectors_are_state_errors_not_pinocchio_errors(default_wip, call, message):
    with pytest.raises(wip_pin.StateError, match=message):
        call(default_wip, default_wip.configuration())


def test_overflowing_state_is_an_error_not_nan(default_wip):
    with pytest.raises(wip_pin.StateError, match="'forward_velocity' = 1e\\+300.*stay finite"):
        default_wip.reduced_accelerations(0.1, 1e30, 1e300, 0.0, 1e3, 0.0)
