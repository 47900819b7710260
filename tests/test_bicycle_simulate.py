"""Nonlinear 10 s runs of the benchmark bicycle: weave, self-stability and capsize, and the run's invariants.

The runs start upright at speed with a roll-rate kick. The rates of growth or decay measured on the nonlinear runs
are compared with the eigenvalues of the canonical linearization (tests/test_bicycle_benchmark.py checks those
against the benchmark): a nonlinear model and its linearization must agree for small motions.
"""

from __future__ import annotations

import numpy as np
import pytest

from wip_pin.bicycle import WhippleParameters, compute_canonical_matrices, load_whipple
from wip_pin.bicycle.simulate import simulate_whipple

pytestmark = pytest.mark.slow

DURATION = 10.0  # [s]
#: Acceptance: energy drift (relative), contact heights [m] and contact-point speeds [m/s] over a run.
ENERGY_RTOL = 1e-9
HEIGHT_TOLERANCE = 1e-10
CONTACT_SPEED_TOLERANCE = 1e-12
#: Kicks [rad/s]. At 3 m/s the weave grows as exp(1.71 t), a factor 2.6e7 in 10 s: a kick of 1e-8 rad/s ends near
#: 0.05 rad, still a small lean (a 1e-4 kick makes the bicycle fall over, a lift-off, at 9 s). At 5 and 7 m/s the
#: motions stay within a few hundredths of a radian with a 0.05 rad/s kick.
KICKS = {3.0: 1e-8, 5.0: 0.05, 7.0: 0.05}
#: Growth rates measured by a straight-line fit of log|roll| against time must match the linear eigenvalue's real
#: part to this fraction: the fit also sees the other, faster-decaying modes and, at 3 m/s, the oscillation [-].
RATE_RTOL = 0.05
#: A small run against the published linear model, relative to each state's peak: the nonlinear terms are cubic
#: (~1e-4 at 0.01 rad) and the speed drifts at second order [-].
LINEAR_RTOL = 2e-3
#: The ratio of those differences for kicks a factor 10 apart is 100 for a cubic remainder; a factor this far off
#: would mean a first-order (10x) or a wrong second-order term [-].
CUBIC_SCALING_SLACK = 1.5


@pytest.fixture(scope="module")
def bike():
    return load_whipple(WhippleParameters.benchmark())


@pytest.fixture(scope="module")
def matrices(bike):
    return compute_canonical_matrices(bike)


@pytest.fixture(scope="module")
def runs(bike):
    return {speed: simulate_whipple(bike, speed, roll_rate0=kick, duration=DURATION) for speed, kick in KICKS.items()}


@pytest.mark.parametrize("speed", sorted(KICKS))
def test_invariants(runs, speed):
    run = runs[speed]
    assert np.all(np.isfinite(run.moore_q)) and np.all(np.isfinite(run.energy))
    assert run.t[-1] == pytest.approx(DURATION)
    assert run.energy_drift <= ENERGY_RTOL
    assert np.max(np.abs(run.contact_heights)) <= HEIGHT_TOLERANCE
    assert np.max(run.contact_speeds) <= CONTACT_SPEED_TOLERANCE
    assert np.all(run.normal_forces > 0.0)
    # Uncontrolled and without slip, the speed hardly changes over a small lean.
    assert run.moore_u[-1, 5] == pytest.approx(run.moore_u[0, 5], rel=1e-2)


def _sign_changes(x: np.ndarray) -> int:
    return int(np.sum(np.signbit(x[1:]) != np.signbit(x[:-1])))


def _log_slope(t: np.ndarray, x: np.ndarray) -> float:
    return float(np.polyfit(t, np.log(np.abs(x)), 1)[0])


def test_weave_at_3_m_s_grows_oscillating(runs, matrices):
    run = runs[3.0]
    roll = run.roll
    assert np.max(np.abs(roll[-200:])) > 1e4 * np.max(np.abs(roll[:200]))
    assert _sign_changes(roll[1:]) >= 6
    # The envelope: the roll's peaks between successive zero crossings grow as exp(Re(weave) t).
    crossings = np.flatnonzero(np.signbit(roll[2:]) != np.signbit(roll[1:-1])) + 1
    peaks = [k0 + int(np.argmax(np.abs(roll[k0:k1]))) for k0, k1 in zip(crossings[:-1], crossings[1:], strict=True)]
    weave = max(matrices.eigenvalues(3.0), key=lambda x: x.real)
    assert weave.imag != 0.0
    assert _log_slope(run.t[peaks], roll[peaks]) == pytest.approx(weave.real, rel=RATE_RTOL)


def test_self_stable_at_5_m_s(runs, matrices):
    run = runs[5.0]
    roll = run.roll
    assert np.max(np.abs(roll[-200:])) < 0.05 * np.max(np.abs(roll[:200]))
    late = run.t >= 6.0
    slowest = max(matrices.eigenvalues(5.0).real)
    assert slowest < 0.0
    assert _log_slope(run.t[late], roll[late]) == pytest.approx(slowest, rel=3 * RATE_RTOL)


def test_capsize_at_7_m_s_diverges_slowly_without_oscillating(runs, matrices):
    run = runs[7.0]
    roll = run.roll
    late = run.t >= 5.0
    assert _sign_changes(roll[late]) == 0
    assert np.all(np.diff(np.abs(roll[late])) > 0.0)
    capsize = max(matrices.eigenvalues(7.0), key=lambda x: x.real)
    assert capsize.imag == 0.0 and 0.0 < capsize.real < 0.2
    assert _log_slope(run.t[late], roll[late]) == pytest.approx(capsize.real, rel=RATE_RTOL)
    assert abs(roll[-1]) < 0.1  # slowly: still a small lean after 10 s


def test_a_run_from_a_general_moore_state_keeps_its_invariants(bike):
    """Leaning, steered, yawed and turning: a state of moore_state, simulated for 1 s and read back in Moore's terms."""
    from wip_pin.bicycle import simulate_from_moore

    q, u, u_dot = bike.moore_state(0.4, 0.15, 0.1, -0.2, -4.0 / bike.params.r_R, 0.3)
    run = simulate_from_moore(bike, q, u, duration=1.0)
    np.testing.assert_allclose(run.moore_q[0], q, atol=1e-12)
    np.testing.assert_allclose(run.moore_u[0], u, atol=1e-12)
    # The run's start agrees with moore_state's accelerations: a one-sided second-order difference over the first
    # three outputs (error ~ h^2 u''' / 3 with h = 0.01 s: well under 1 % of the accelerations here).
    h = run.t[1] - run.t[0]
    early = (-3.0 * run.moore_u[0] + 4.0 * run.moore_u[1] - run.moore_u[2]) / (2.0 * h)
    np.testing.assert_allclose(early, u_dot, atol=0.01 * np.max(np.abs(u_dot)))
    assert run.energy_drift <= ENERGY_RTOL
    assert np.max(np.abs(run.contact_heights)) <= HEIGHT_TOLERANCE
    assert np.max(run.contact_speeds) <= CONTACT_SPEED_TOLERANCE


def test_small_motion_follows_the_published_linear_model(bike):
    """Meijaard's Fig. 4 situation (4.6 m/s, a roll-rate kick), small: the nonlinear run against exp(A t) x0, A from
    dynamicisttoolkit's published matrices. The dynamics are odd in the lateral state, so the difference is cubic
    in the amplitude: relative to the peak it falls 100-fold when the kick falls 10-fold (measured 6.9e-5 at
    0.01 rad/s, 6.9e-7 at 0.001 rad/s), which holds only if the linearization is right to first order."""
    dtk_bicycle = pytest.importorskip("dtk.bicycle", reason="dynamicisttoolkit is a test dependency")
    from scipy.linalg import expm

    speed = 4.6
    A, _ = dtk_bicycle.benchmark_state_space(*dtk_bicycle.benchmark_matrices(), speed, 9.81)
    errors = []
    for kick in (0.01, 0.001):
        run = simulate_whipple(bike, speed, roll_rate0=kick, duration=5.0)
        x0 = np.array([0.0, 0.0, kick, 0.0])
        linear = np.array([expm(A * t) @ x0 for t in run.t])
        nonlinear = np.column_stack([run.moore_q[:, 3], run.moore_q[:, 6], run.moore_u[:, 3], run.moore_u[:, 6]])
        errors.append(float(np.max(np.abs(nonlinear - linear) / np.max(np.abs(linear), axis=0))))
    assert errors[0] <= LINEAR_RTOL
    assert 100.0 / CUBIC_SCALING_SLACK <= errors[0] / errors[1] <= 100.0 * CUBIC_SCALING_SLACK
