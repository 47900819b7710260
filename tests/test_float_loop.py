"""The simulator's fast paths against the general ones they replace in the hot loop.

The float field (:mod:`wip_pin.simulation.float_loop`), the KKT solve from crba and
nonLinearEffects, the vectorised configurations and torques, and the
gravity term the momentum rates leave out: each is compared with the
slower computation it stands for, on random states.
"""

import numpy as np
import pinocchio as pin
import pytest
from robots import random_state, relative_difference

import wip_pin
from wip_pin.engine.dynamics import compute_kkt_dynamics, compute_momentum_rates
from wip_pin.simulation.control import (
    SpeedProfile,
    ZeroTorque,
    compute_torque_limit,
    design_lqr,
    sample_torques,
    torque_function,
)
from wip_pin.simulation.float_loop import rk4_step_floats
from wip_pin.simulation.invariants import MomentumEvaluator
from wip_pin.simulation.simulate import (
    STATE_NAMES,
    ClosedLoop,
    InitialState,
    PinocchioReducedSystem,
    SimulationOptions,
    _rk4_step,
    integrate_rk4,
    simulate,
)

#: Two evaluations of the same quantities in a different order of
#: floating-point operations [-] (relative to the largest component).
ROUNDING = 1e-12
#: The same after 2000 RK4 steps of a closed loop, whose fast mode
#: amplifies rounding differences [-] (measured ~1e-14).
RUN_ROUNDING = 1e-10
#: An off-axis wheel centre of mass [m]: gravity then pairs with the rolling
#: generator, by m_wheel g 0.01 ~ 0.02 N m on the default robot.
WHEEL_COM_OFFSET = 0.01


def _reference():
    return SpeedProfile((0.0, 0.5, 1.0), (0.0, 0.4, -0.2), (0.0, 0.3, 0.6))


def _random_y(wip, rng):
    state = np.concatenate([rng.uniform(-2.0, 2.0, 3), [rng.uniform(-0.5, 0.5)], rng.uniform(-3.0, 3.0, 5)])
    return np.concatenate([state, rng.normal(size=3)])


@pytest.fixture
def closed_loop(wip):
    controller = design_lqr(wip, compute_torque_limit(wip), _reference())
    return ClosedLoop(wip, PinocchioReducedSystem(wip), controller, len(STATE_NAMES))


def _general_field(closed_loop, t, y):
    """The general path of ClosedLoop (system.derivative, MomentumEvaluator.rates)."""
    fast = closed_loop.float_field
    closed_loop.float_field = None
    try:
        return closed_loop(t, y)
    finally:
        closed_loop.float_field = fast


def test_float_field_equals_the_general_field(closed_loop, rng):
    assert closed_loop.float_field is not None
    for _ in range(100):
        t, y = float(rng.uniform(0.0, 1.5)), _random_y(closed_loop.wip, rng)
        fast = np.array(closed_loop.float_field(t, y[:9].tolist()))
        general = _general_field(closed_loop, t, y)
        assert np.all(np.isfinite(fast))
        assert relative_difference(fast, general) < ROUNDING
        assert relative_difference(closed_loop(t, y), general) < ROUNDING  # the array interface uses it


def test_float_rk4_step_equals_the_array_step(closed_loop, rng):
    for _ in range(20):
        t, y, h = float(rng.uniform(0.0, 1.5)), _random_y(closed_loop.wip, rng), 1e-3
        fast = np.array(rk4_step_floats(closed_loop.float_field, t, y.tolist(), h))
        general = _rk4_step(lambda t_, y_: _general_field(closed_loop, t_, y_), t, y, h)
        assert relative_difference(fast, general) < ROUNDING


def test_float_run_equals_the_array_run(wip):
    """integrate_rk4 with and without the float path: the same trajectory, to rounding."""
    controller = design_lqr(wip, compute_torque_limit(wip), _reference())
    system = PinocchioReducedSystem(wip)
    y0 = np.concatenate([system.initial_state(InitialState(alpha=0.2, yaw_rate=0.3)), np.zeros(3)])
    times = np.linspace(0.0, 2.0, 2001)
    lo, hi = wip.clear_tilt_range()

    def clearance(y):
        return wip.ground_clearance(float(y[3]))

    fast_loop = ClosedLoop(wip, system, controller, 9)
    _, fast, _ = integrate_rk4(fast_loop, clearance, y0, times, clear_pitch=(lo, hi))
    general_loop = ClosedLoop(wip, PinocchioReducedSystem(wip), controller, 9)
    general_loop.float_field = None
    _, general, _ = integrate_rk4(general_loop, clearance, y0, times)
    scale = np.max(np.abs(general), axis=0) + 1.0
    assert np.max(np.abs(fast - general) / scale) < RUN_ROUNDING
    assert fast_loop.evaluations == general_loop.evaluations == 4 * 2000


def test_kkt_solve_from_crba_and_nle_equals_pinocchios_full_call(wip, rng):
    """ReducedDynamics' three-call KKT solve against pin.forwardDynamics(q, v, ...) and the module's KKT."""
    dynamics = wip.reduced_dynamics
    data = wip.model.createData()
    zero = np.zeros(dynamics.A.shape[0])
    for _ in range(100):
        q, v, tau = random_state(wip, rng)
        nu = v[list(dynamics._nu_index)]
        v = dynamics.S @ nu
        generalized = wip.actuation_matrix() @ tau
        full = pin.forwardDynamics(wip.model, data, q, v, generalized, dynamics.A, zero, 0.0)
        lean = dynamics.accelerations(q, nu, tau)
        assert relative_difference(lean, full[list(dynamics._nu_index)]) < ROUNDING
        a, _ = compute_kkt_dynamics(wip, q, v, tau)
        assert relative_difference(lean, a[list(dynamics._nu_index)]) < ROUNDING


def test_vectorised_configurations_equal_the_row_by_row_fill(wip, rng):
    system = PinocchioReducedSystem(wip)
    states = rng.uniform(-10.0, 10.0, size=(200, len(STATE_NAMES)))
    rows = np.array([system.configuration(state) for state in states])
    assert np.max(np.abs(system.configurations(states) - rows)) < ROUNDING


def test_vectorised_torques_equal_the_controller_sample_by_sample(wip, rng):
    controller = design_lqr(wip, compute_torque_limit(wip), _reference())
    times = np.concatenate([rng.uniform(-0.5, 2.0, 500), [0.0, 0.5, 1.0]])
    alpha = rng.uniform(-0.6, 0.6, times.shape[0])  # large enough to saturate
    nu = rng.normal(size=(times.shape[0], 3))
    expected = np.array([controller.torque(t, a, n) for t, a, n in zip(times, alpha, nu, strict=True)])
    assert np.any(np.abs(expected) == controller.torque_limit)  # clipping is exercised
    assert np.array_equal(sample_torques(controller, times, alpha, nu), expected)
    values = torque_function(controller)
    assert np.array_equal(np.array([values(t, a, *n) for t, a, n in zip(times, alpha, nu, strict=True)]), expected)
    assert np.array_equal(sample_torques(ZeroTorque(), times, alpha, nu), np.zeros((times.shape[0], 2)))


def test_a_controller_without_fast_paths_still_works(wip, rng):
    class Proportional:
        name = "proportional"

        def torque(self, t, alpha, nu):
            return np.array([2.0 * alpha + 0.1 * nu[0], 2.0 * alpha - 0.1 * nu[2]])

        def describe(self):
            return {"name": self.name}

    controller = Proportional()
    times, alpha, nu = np.linspace(0, 1, 7), rng.normal(size=7), rng.normal(size=(7, 3))
    expected = np.array([controller.torque(t, a, n) for t, a, n in zip(times, alpha, nu, strict=True)])
    assert np.array_equal(sample_torques(controller, times, alpha, nu), expected)
    run = simulate(wip, InitialState(alpha=0.05), SimulationOptions(0.2, dt=1e-3), controller)
    assert np.array_equal(run.tau[-1], controller.torque(run.time[-1], run.q_paper[-1, 3], run.nu[-1]))


def test_gravity_is_left_out_only_where_its_pairing_vanishes(default_wip, rng):
    """Symmetric robot: G^T g = 0 and the rates omit it; off-axis wheel COM: it is kept, and both match the core."""
    text = wip_pin.build_urdf(wip_pin.WipParameters.default())
    marker = '<link name="left_wheel">\n    <inertial>\n      <origin xyz="0 0 0" rpy="0 0 0"/>'
    assert marker in text
    unbalanced = wip_pin.load_wip(text.replace(marker, marker.replace('xyz="0 0 0"', f'xyz="{WHEEL_COM_OFFSET} 0 0"')))
    for wip, vanishes in ((default_wip, True), (unbalanced, False)):
        evaluator = MomentumEvaluator(wip)
        assert evaluator.gravity_pairing_vanishes is vanishes
        gravity_pairing = 0.0
        for _ in range(30):
            q, v, tau = random_state(wip, rng)
            expected = compute_momentum_rates(wip, q, v, tau)
            assert relative_difference(evaluator.rates(q, v, tau), expected) < ROUNDING
            gravity_pairing = max(
                gravity_pairing,
                float(np.max(np.abs(evaluator.G_T @ pin.computeGeneralizedGravity(wip.model, wip.data, q)))),
            )
        assert (gravity_pairing < ROUNDING) is vanishes


def test_the_evaluator_for_non_adjacent_wheel_slots_agrees(wip, rng):
    """The closure that writes B tau slot by slot (wheel joints apart in v) equals the one that writes a view."""
    from wip_pin.engine.dynamics import ReducedDynamics

    dynamics = ReducedDynamics(wip)
    assert dynamics._wheel_slice is not None  # the WIP's wheels are adjacent: the view path is the default
    dynamics._wheel_slice = None
    apart = dynamics._bind_accelerations()
    adjacent = wip.reduced_dynamics.accelerations
    for _ in range(30):
        q, v, tau = random_state(wip, rng)
        nu = v[list(wip.reduced_dynamics._nu_index)]
        assert relative_difference(apart(q, nu, tau), adjacent(q, nu, tau)) < ROUNDING
