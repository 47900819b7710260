"""The canonical linearization against the nonlinear model: other speeds, the KKT path, the engine's linearize."""

from __future__ import annotations

import numpy as np
import pytest

from wip_pin.bicycle import WhippleParameters, compute_canonical_matrices, load_whipple
from wip_pin.bicycle.benchmark import lateral_jacobian
from wip_pin.engine.rolling import kkt_forward_dynamics

#: The lateral Jacobian at speeds not used in the extraction must follow the canonical form's polynomial in v:
#: both sides are Richardson differences good to ~1e-12 of the largest entry [-].
POLYNOMIAL_RTOL = 1e-10
#: Plain central differences of step 1e-5 of the KKT accelerations: truncation ~1e-10, rounding ~1e-11, relative to
#: the largest entry [-].
FINITE_DIFFERENCE_RTOL = 1e-7
#: The engine's own linearization (another state space: Pinocchio's tangent coordinates, 18 states) must have the
#: canonical form's four eigenvalues [1/s]: simple eigenvalues, as accurate as the matrices (~1e-9 relative).
ENGINE_EIGENVALUE_ATOL = 1e-7
#: Its other eigenvalues belong to cyclic coordinates (position, yaw, wheel angles) and are zero, but defective:
#: a Jordan block of size k moves as eps^(1/k) under a perturbation eps, so the engine's ~1e-10 relative accuracy
#: leaves them at ~1e-5 (2 x 2 blocks: the rear contact's position driven by yaw) [1/s].
CYCLIC_EIGENVALUE_ATOL = 1e-4

SPEED = 5.0  # [m/s]


@pytest.fixture(scope="module")
def bike():
    return load_whipple(WhippleParameters.benchmark())


@pytest.fixture(scope="module")
def matrices(bike):
    return compute_canonical_matrices(bike)


@pytest.mark.parametrize("speed", [2.0, 7.5])
def test_lateral_dynamics_are_polynomial_in_speed(bike, matrices, speed):
    predicted = matrices.state_matrix(speed)[2:]
    measured = lateral_jacobian(bike, speed)
    scale = np.max(np.abs(predicted))
    assert np.max(np.abs(measured - predicted)) <= POLYNOMIAL_RTOL * scale


def _kkt_lateral_accelerations(bike, data, state: np.ndarray) -> np.ndarray:
    roll, steer, roll_rate, steer_rate = state
    pitch = bike.solve_pitch(data, 0.0, roll, steer)
    moore_q = np.array([0.0, 0.0, 0.0, roll, pitch, 0.0, steer, 0.0])
    moore_u = bike.dependent_rates(data, moore_q, np.array([roll_rate, -SPEED / bike.params.r_R, steer_rate]))
    q, v = bike.layout.configuration(moore_q), bike.layout.velocity(moore_q, moore_u)
    v_dot, _ = kkt_forward_dynamics(bike.rolling, data, q, v, np.zeros(bike.rolling.model.nv))
    return bike.layout.accelerations(q, v, v_dot)[[3, 6]]


def test_linearization_agrees_with_finite_differences_of_the_nonlinear_kkt_dynamics(bike, matrices):
    """Upright at 5 m/s: d(roll_dd, steer_dd)/d(roll, steer, rates) by plain central differences of the KKT solve."""
    data = bike.create_data()
    h = 1e-5
    columns = []
    for j in range(4):
        step = np.zeros(4)
        step[j] = h
        columns.append(
            (_kkt_lateral_accelerations(bike, data, step) - _kkt_lateral_accelerations(bike, data, -step)) / (2.0 * h)
        )
    numeric = np.column_stack(columns)
    predicted = matrices.state_matrix(SPEED)[2:]
    assert np.max(np.abs(numeric - predicted)) <= FINITE_DIFFERENCE_RTOL * np.max(np.abs(predicted))


@pytest.mark.parametrize("method", ["richardson", "polynomial", "analytic"])
def test_engine_linearization_has_the_canonical_eigenvalues(bike, matrices, method):
    from wip_pin.engine.rolling.linearize import linearize

    moore_q, moore_u, _ = bike.moore_state(0.0, 0.0, 0.0, 0.0, -SPEED / bike.params.r_R, 0.0)
    q0, v0 = bike.layout.configuration(moore_q), bike.layout.velocity(moore_q, moore_u)
    engine = linearize(bike.rolling, q0, v0, method=method).eigenvalues()
    canonical = matrices.eigenvalues(SPEED)
    for value in canonical:
        assert np.min(np.abs(engine - value)) <= ENGINE_EIGENVALUE_ATOL, (value, engine)
    others = sorted(engine, key=lambda x: min(abs(x - c) for c in canonical))[len(canonical) :]
    assert np.max(np.abs(others)) <= CYCLIC_EIGENVALUE_ATOL, others
