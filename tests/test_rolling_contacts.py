"""The general rolling engine's rows, drift and two dynamics paths on the disc, TIAGo and Upkie.

The drift b is checked against central finite differences (Richardson
extrapolated) of A(q(t)) v(t) along random motions: q(t) = q0 (+) xi(t) with
xi(t) = t w + t^2/2 u, so that v(0) = w and v_dot(0) = u (the Jacobian of
the exponential is the identity at 0 and its first-order term vanishes on
xi_dot).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from wip_pin.engine.rolling import (
    constraint_bias,
    constraint_matrix,
    constraint_matrix_and_bias,
    contact_forces,
    distribution_basis,
    forward_dynamics,
    kkt_forward_dynamics,
    load_rolling_model,
    project_to_manifold,
)
from wip_pin.engine.rolling.examples import load_tiago, load_upkie
from wip_pin.engine.rolling.model import starting_configuration

ROBOTS = Path(__file__).parent / "robots"

#: The bias against finite differences of A v along a motion [-]: the
#: extrapolated central differences are accurate to ~1e-9 with h = 1e-3.
DRIFT_AGREEMENT = 1e-7
#: Projection against KKT, relative to the largest acceleration [-].
TWO_PATHS_AGREEMENT = 1e-10
#: |A S| and |A v_dot + b| relative to the scale of the terms [-] (rounding).
ROUNDING = 1e-11
#: Sum of the normal forces against m (g + a_com,z) [-] (two solves of one system).
FORCE_BALANCE = 1e-10
#: Finite-difference step of the drift test [s].
STEP = 1e-3


@pytest.fixture(scope="module", params=["disc", "tiago", "upkie", "upkie-locked"])
def rolling(request):
    if request.param == "disc":
        return load_rolling_model(ROBOTS / "rolling_disc.urdf")
    if request.param == "tiago":
        return load_tiago()
    return load_upkie("locked" if request.param == "upkie-locked" else "free")


def _random_configuration(rm, rng):
    return pin.integrate(rm.model, starting_configuration(rm.model, rm.wheels), 0.5 * rng.normal(size=rm.model.nv))


def _derivative_of_constraint_velocity(rm, data, q0, w, u):
    def f(t):
        xi = t * w + 0.5 * t * t * u
        q = pin.integrate(rm.model, q0, xi)
        v = pin.dIntegrate(rm.model, q0, xi, pin.ARG1) @ (w + t * u)
        return constraint_matrix(rm, data, q) @ v

    def central(h):
        return (f(h) - f(-h)) / (2.0 * h)

    once = [(4.0 * central(h / 2.0) - central(h)) / 3.0 for h in (STEP, STEP / 2.0)]
    return (16.0 * once[1] - once[0]) / 15.0


def test_bias_equals_finite_differences_of_A_v_along_random_motions(rolling):
    data = rolling.create_data()
    rng = np.random.default_rng(3)
    for _ in range(6):
        q0 = _random_configuration(rolling, rng)
        w, u = rng.normal(size=rolling.model.nv), rng.normal(size=rolling.model.nv)
        A, b = constraint_matrix_and_bias(rolling, data, q0, w)
        exact = A @ u + b
        numeric = _derivative_of_constraint_velocity(rolling, data, q0, w, u)
        assert np.all(np.isfinite(exact))
        assert np.max(np.abs(numeric - exact)) <= DRIFT_AGREEMENT * np.max(np.abs(exact))
        assert np.array_equal(b, constraint_bias(rolling, data, q0, w))


def test_material_point_drift_is_not_the_rolling_drift():
    """A CONTACT_3D-style drift (material point: centripetal r omega^2) differs from the exact one."""
    rm = load_rolling_model(ROBOTS / "rolling_disc.urdf")
    data = rm.create_data()
    q = starting_configuration(rm.model, rm.wheels)
    q = pin.integrate(rm.model, q, np.array([0, 0, 0.5, 0, 0, 0]))  # lift to the axle height: upright disc
    spin = 3.0  # [rad/s] about the axle (local z of the cylinder)
    v = np.zeros(6)
    v[5] = spin
    v[0:3] = np.cross(-v[3:], [0.0, 0.0, 0.0])
    pin.forwardKinematics(rm.model, data.data, q, v, np.zeros(6))
    frame = rm.wheels[0].frame_id
    pin.updateFramePlacements(rm.model, data.data)
    acc = pin.getFrameClassicalAcceleration(rm.model, data.data, frame, pin.LOCAL_WORLD_ALIGNED)
    vel = pin.getFrameVelocity(rm.model, data.data, frame, pin.LOCAL_WORLD_ALIGNED)
    offset = np.array([0.0, 0.0, -0.5])
    material = acc.linear + np.cross(acc.angular, offset) + np.cross(vel.angular, np.cross(vel.angular, offset))
    b = constraint_bias(rm, data, q, v)
    assert abs(material[2] - 0.5 * spin**2) < ROUNDING  # the material point accelerates up at r omega^2
    assert abs(b[0]) < ROUNDING  # the contact point does not


def test_S_spans_the_kernel_of_A(rolling):
    data = rolling.create_data()
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = _random_configuration(rolling, rng)
        A = constraint_matrix(rolling, data, q)
        S = distribution_basis(rolling, data, q)
        assert S.shape == (rolling.model.nv, rolling.dimension_of_D)
        assert np.max(np.abs(A @ S)) < ROUNDING * np.max(np.abs(A))
        assert np.allclose(S.T @ S, np.eye(S.shape[1]), atol=ROUNDING)
        assert np.linalg.matrix_rank(A) == rolling.rank


def test_projection_equals_kkt_and_satisfies_the_constraints(rolling):
    data = rolling.create_data()
    rng = np.random.default_rng(5)
    for _ in range(10):
        q = _random_configuration(rolling, rng)
        S = distribution_basis(rolling, data, q)
        v = S @ rng.normal(size=S.shape[1])
        tau = rng.normal(size=rolling.model.nv)
        projected = forward_dynamics(rolling, data, q, v, tau)
        kkt, lam = kkt_forward_dynamics(rolling, data, q, v, tau)
        scale = np.max(np.abs(kkt))
        assert np.max(np.abs(projected - kkt)) <= TWO_PATHS_AGREEMENT * scale
        A, b = constraint_matrix_and_bias(rolling, data, q, v)
        assert np.max(np.abs(A @ projected + b)) <= ROUNDING * max(1.0, scale * np.max(np.abs(A)))
        # Newton-Euler: M v_dot + h - tau is the constraint force A^T lambda
        M = pin.crba(rolling.model, data.data, q)
        M = np.triu(M) + np.triu(M, 1).T
        residual = M @ kkt + pin.nonLinearEffects(rolling.model, data.data, q, v) - tau
        assert np.max(np.abs(residual - A.T @ lam)) <= ROUNDING * max(1.0, np.max(np.abs(residual)))


def test_contact_forces_balance_the_centre_of_mass_motion():
    """Newton on the whole robot: the normal forces sum to m (g + a_com,z) (an independent balance).

    Upkie on a free-flyer, unactuated, released at rest at random postures:
    the ground's vertical forces are the only vertical forces but gravity.
    """
    rm = load_upkie()
    data = rm.create_data()
    mass = pin.computeTotalMass(rm.model)
    rng = np.random.default_rng(9)
    for _ in range(5):
        q = project_to_manifold(rm, data, _random_configuration(rm, rng))
        v, tau = np.zeros(rm.model.nv), np.zeros(rm.model.nv)
        forces = contact_forces(rm, data, q, v, tau)
        v_dot = forward_dynamics(rm, data, q, v, tau)
        pin.centerOfMass(rm.model, data.data, q, v, v_dot)
        expected = mass * (rm.gravity + data.data.acom[0][2])
        assert np.sum(forces[:, 0]) == pytest.approx(expected, rel=FORCE_BALANCE)


def test_upkie_coaxial_wheels_make_the_lateral_rows_dependent():
    """Upkie's six rows are independent with bent legs, five when both wheels share one axle."""
    rm = load_upkie()
    data = rm.create_data()
    q = project_to_manifold(rm, data, starting_configuration(rm.model, rm.wheels))  # legs straight: coaxial
    assert rm.rank == 6
    assert np.linalg.matrix_rank(constraint_matrix(rm, data, q), tol=1e-10) == 5
    assert distribution_basis(rm, data, q).shape[1] == rm.model.nv - 5
    rng = np.random.default_rng(8)
    v = distribution_basis(rm, data, q) @ rng.normal(size=rm.model.nv - 5)
    tau = rng.normal(size=rm.model.nv)
    projected = forward_dynamics(rm, data, q, v, tau)
    kkt, _ = kkt_forward_dynamics(rm, data, q, v, tau)
    assert np.max(np.abs(projected - kkt)) <= TWO_PATHS_AGREEMENT * np.max(np.abs(kkt))


def test_the_models_layout_gives_the_rows_and_drift_of_pinocchios_frame_jacobians(rolling):
    """A's rows through the layout's support masks equal those through Pinocchio's frame Jacobians (WORLD).

    The masks are computed once per model from its supports; the free
    function asks Pinocchio for each wheel's Jacobian and its time
    derivative at every call.
    """
    from wip_pin.engine.rolling import compute_contact_rows_and_drift

    data = rolling.create_data()
    rng = np.random.default_rng(21)
    kept = list(rolling.rows.kept)
    for _ in range(10):
        q = _random_configuration(rolling, rng)
        v = rng.normal(size=rolling.model.nv)
        A, b = constraint_matrix_and_bias(rolling, data, q, v)
        R, drift = compute_contact_rows_and_drift(rolling.model, data.data, rolling.wheels, q, v)
        assert np.max(np.abs(A - R[kept])) <= ROUNDING * max(1.0, np.max(np.abs(R)))
        assert np.max(np.abs(b - drift[kept])) <= ROUNDING * max(1.0, np.max(np.abs(drift)))
        assert np.max(np.abs(constraint_matrix(rolling, data, q) - A)) <= ROUNDING * max(1.0, np.max(np.abs(R)))


def _reference_contact_forces(rm, data, q, v, tau):
    """The least-squares KKT multipliers spread over all contact rows by least norm (numpy only, no Cholesky)."""
    from wip_pin.engine.rolling import compute_contact_rows

    _, lam = kkt_forward_dynamics(rm, data, q, v, tau)
    R = compute_contact_rows(rm.model, data.data, rm.wheels, q)
    A = R[list(rm.rows.kept)]
    norms = np.linalg.norm(R, axis=1)
    active = np.flatnonzero(norms > 1e-12 * norms.max())
    forces = np.zeros(R.shape[0])
    forces[active] = np.linalg.lstsq(R[active].T, A.T @ lam, rcond=None)[0]
    return forces.reshape(len(rm.wheels), 3)


def _wip_as_rolling_model():
    import wip_pin

    wip = wip_pin.load_wip(wip_pin.WipParameters.default())
    return load_rolling_model(
        wip.model, wheels=[wip.structure.left.joint, wip.structure.right.joint], geometry=wip.urdf
    )


@pytest.mark.parametrize("name", ["disc", "tiago", "upkie", "bicycle", "wip"])
def test_contact_forces_are_the_kkt_multipliers_spread_over_the_rows(name):
    """Pinocchio's multipliers (every row kept: they are the forces) against the least-squares KKT's, spread.

    Upkie also at its coaxial stance, where A loses a rank and the least-norm multipliers are used; the WIP's
    height rows are zero on its planar root and its lateral rows coincide: the least-norm spread splits them.
    """
    if name == "bicycle":
        from wip_pin.bicycle import WhippleParameters, load_whipple

        rm = load_whipple(WhippleParameters.benchmark()).rolling
    elif name == "wip":
        rm = _wip_as_rolling_model()
    elif name == "disc":
        rm = load_rolling_model(ROBOTS / "rolling_disc.urdf")
    else:
        rm = load_tiago() if name == "tiago" else load_upkie()
    data = rm.create_data()
    rng = np.random.default_rng(31)
    configurations = [project_to_manifold(rm, data, _random_configuration(rm, rng)) for _ in range(6)]
    if name == "upkie":
        configurations.append(project_to_manifold(rm, data, starting_configuration(rm.model, rm.wheels)))
    for q in configurations:
        S = distribution_basis(rm, data, q)
        v = S @ rng.normal(size=S.shape[1])
        tau = rng.normal(size=rm.model.nv)
        expected = _reference_contact_forces(rm, data, q, v, tau)
        forces = contact_forces(rm, data, q, v, tau)
        assert forces.shape == (len(rm.wheels), 3) and np.all(np.isfinite(forces))
        assert np.max(np.abs(forces - expected)) <= TWO_PATHS_AGREEMENT * max(1.0, np.max(np.abs(expected)))
