"""The simulator: reconstruction, invariants, RK4 order, ground contact, trajectory files, bad input."""

import math

import numpy as np
import pinocchio as pin
import pytest
from helpers.robots import ROBOTS, random_state, relative_difference
from helpers.swinging import swinging_parameters

import wip_pin
from wip_pin.engine.coordinates import rates_from_velocity
from wip_pin.engine.dynamics import compute_momentum_rates, compute_motor_power, compute_nonholonomic_momenta
from wip_pin.simulation.closed_loop import ClosedLoop
from wip_pin.simulation.control import LqrController, SpeedProfile, ZeroTorque, compute_torque_limit, design_lqr
from wip_pin.simulation.integrators import build_time_grid
from wip_pin.simulation.invariants import MomentumEvaluator, compute_run_invariants
from wip_pin.simulation.simulate import SimulationError, SimulationOptions, simulate
from wip_pin.simulation.system import STATE_NAMES, InitialState, PinocchioMotion, PinocchioReducedSystem
from wip_pin.simulation.trajectory import load_trajectory, save_trajectory

#: Rounding-level agreement of two evaluations of the same formula [-]
#: (different order of floating-point operations).
ROUNDING = 1e-12

#: Zero-torque energy drift over 20 s with the adaptive integrator, relative
#: to |E0| [-]: the issue's figure.
ENERGY_DRIFT_TOLERANCE = 1e-9
#: Tolerances of that run: the drift scales with rtol (measured 7e-11 at
#: rtol 1e-11 on both swinging robots, so a factor 14 of margin).
ENERGY_RUN_RTOL = 1e-11
ENERGY_RUN_ATOL = 1e-13
#: Smallest pitch excursion of that run [rad]: the body must really swing
#: (kinetic and potential energy exchanged), not sit at an equilibrium.
SWING_EXCURSION = 3.0

#: RK4 step sizes for the order test [s], run length [s], and the accepted
#: observed order log2(e(dt) / e(dt/2)) of the largest error along the run:
#: 4 up to higher-order terms at these steps (measured 3.8 to 4.3).
ORDER_STEPS = (0.01, 0.005, 0.0025)
ORDER_DURATION = 1.0
ORDER_RANGE = (3.6, 4.4)
#: Start of the zero-torque order run: a swing about the hanging position
#: [rad]. (A swing over the top is pre-asymptotic at these steps: its error
#: first falls like dt^5 on the default robot.)
ORDER_SWING_ALPHA0 = math.pi - 1.0
#: A torque limit no run of the order test reaches [N m].
UNSATURATED_LIMIT = 1e9
#: Reference of the order test: DOP853 this tight has an error ~1e-12, far
#: below the RK4 errors (>= 1e-9 at dt = 5 ms).
REFERENCE_RTOL = 1e-13
REFERENCE_ATOL = 1e-14

#: Largest contact-point speed of a simulated run [m/s]: v = S nu satisfies
#: the rolling constraints to rounding.
CONTACT_SPEED_TOLERANCE = 1e-13

#: Momentum equations against the trajectory's p, relative to the momentum
#: scale, for RK4 at dt = 1 ms on a saturating closed loop [-] (measured
#: 3e-9 on the default robot, 4e-10 on the Segway; RK4's error shrinks as dt^4).
MOMENTUM_TOLERANCE_RK4 = 1e-7
#: Energy balance E - E0 - int P dt relative to |E0| for the same run [-]
#: (measured 1e-7 and 6e-9).
ENERGY_BALANCE_TOLERANCE_RK4 = 1e-6
#: The same from the samples alone (Simpson), where quadrature error at the
#: saturation kinks and the fast closed-loop mode dominates [-] (measured 9e-5 and 2e-5).
ENERGY_BALANCE_TOLERANCE_SIMPSON = 1e-3
#: The motors' work must exceed the energy-balance residual by this factor,
#: so that the balance checks something [-].
NONTRIVIAL_BALANCE = 1e3
#: A torque record off by 10 % must break the energy balance by far more
#: than the tolerance [-].
WRONG_TORQUE_FACTOR = 1.1

#: Last sample of a run stopped by the ground: its clearance [m], from the
#: bisection to 1e-12 s (RK4) or solve_ivp's event root finding.
CONTACT_CLEARANCE_TOLERANCE = 1e-9

#: Ground-contact time of RK4 at dt = 1 ms against the adaptive event [s]
#: (RK4's error; measured 4e-13 s).
CONTACT_TIME_AGREEMENT = 1e-9

#: Agreement of the momentum-form integration with the Pinocchio system
#: (both adaptive at rtol 1e-11) over a 2 s swing, relative [-]: the
#: integrator tolerance (measured 4e-10 and 5e-12).
PLUGIN_AGREEMENT = 1e-8


@pytest.fixture(params=sorted(ROBOTS))
def swinging_wip(request) -> wip_pin.WipModel:
    return wip_pin.load_wip(swinging_parameters(ROBOTS[request.param]()))


def random_simulation_state(wip, rng):
    q, v, tau = random_state(wip, rng)
    paper = wip_pin.paper_configuration(wip.layout, q)
    nu = np.array([v[3], v[0], v[2]])
    state = np.concatenate([paper, nu])
    return state, q, v, tau


def test_configuration_matches_wip_configuration(wip, rng):
    system = PinocchioReducedSystem(wip)
    states = rng.uniform(-10, 10, size=(50, len(STATE_NAMES)))
    for state, q in zip(states, system.configurations(states), strict=True):
        expected = wip.configuration(*state[:6])
        assert np.max(np.abs(q - expected)) < ROUNDING
        assert abs(q[2] ** 2 + q[3] ** 2 - 1.0) < ROUNDING


def test_reconstruction_matches_pinocchio_rates(wip, rng):
    """(x, y, theta, alpha, phi)_dot of the state = P(q) v from wip_pin.engine.coordinates, a second derivation."""
    system = PinocchioReducedSystem(wip)
    motion = PinocchioMotion(wip)
    for _ in range(50):
        state, q, v, tau = random_simulation_state(wip, rng)
        derivative = system.derivative(state.tolist(), *tau.tolist(), motion)
        expected = rates_from_velocity(wip.layout, q, v)
        assert relative_difference(np.array(derivative[:6]), expected) < ROUNDING
        assert np.max(np.abs(motion.q - wip.configuration(*state[:6]))) < ROUNDING
        assert relative_difference(motion.v, v) < ROUNDING


def test_accelerations_match_the_constrained_dynamics(wip, rng):
    system = PinocchioReducedSystem(wip)
    motion = PinocchioMotion(wip)
    for _ in range(50):
        state, q, v, tau = random_simulation_state(wip, rng)
        derivative = system.derivative(state.tolist(), *tau.tolist(), motion)
        expected = wip_pin.compute_constrained_dynamics(wip, q, v, tau).nu_dot
        assert relative_difference(np.array(derivative[6:]), expected) < ROUNDING


def test_closed_loop_field_is_the_engine_functions_put_together(wip, rng):
    """The field against a slow reference: the controller, the projection, P(q) v, the motor power, p_dot."""
    controller = design_lqr(wip, compute_torque_limit(wip), SpeedProfile((0.0, 1.0), (0.0, 0.4), (0.0, 0.3)))
    field = ClosedLoop(wip, PinocchioReducedSystem(wip), controller)
    for _ in range(30):
        state, q, v, _ = random_simulation_state(wip, rng)
        t = float(rng.uniform(0.0, 1.5))
        tau = np.array(controller.torque(t, state[3], *state[6:9]))
        expected = np.concatenate(
            [
                rates_from_velocity(wip.layout, q, v),
                wip_pin.compute_constrained_dynamics(wip, q, v, tau).nu_dot,
                [compute_motor_power(wip, v, tau)],
                compute_momentum_rates(wip, q, v, tau),
            ]
        )
        assert relative_difference(np.array(field(t, state.tolist())), expected) < ROUNDING
    assert field.evaluations == 30


def test_lean_momenta_match_the_core_functions(wip, rng):
    evaluator = MomentumEvaluator(wip)
    for _ in range(30):
        q, v, tau = random_state(wip, rng)
        p = evaluator.momenta(q, v)
        assert relative_difference(p, compute_nonholonomic_momenta(wip, q, v)) < ROUNDING
        assert relative_difference(evaluator.rates(q, v, tau), compute_momentum_rates(wip, q, v, tau)) < ROUNDING
        assert np.max(np.abs(p)) <= evaluator.bound(q, v) * (1.0 + ROUNDING)


def test_time_grid_ends_at_the_duration():
    grid = build_time_grid(1.0, 0.3)
    assert grid[0] == 0.0 and grid[-1] == 1.0 and np.all(np.diff(grid) > 0)
    assert np.allclose(np.diff(grid)[:-1], 0.3)
    assert len(build_time_grid(1.0, 0.1)) == 11


def test_zero_torque_energy_drift_over_20_s(swinging_wip):
    initial = InitialState(alpha=0.3, forward_velocity=0.5, yaw_rate=0.8)
    options = SimulationOptions(20.0, dt=0.01, integrator="adaptive", rtol=ENERGY_RUN_RTOL, atol=ENERGY_RUN_ATOL)
    trajectory = simulate(swinging_wip, initial, options)
    assert trajectory.metadata["outcome"] == "completed" and trajectory.duration == 20.0
    assert np.ptp(trajectory.q_paper[:, 3]) > SWING_EXCURSION
    drift = np.max(np.abs(trajectory.energy - trajectory.energy[0])) / abs(trajectory.energy[0])
    assert drift < ENERGY_DRIFT_TOLERANCE
    invariants = trajectory.metadata["invariants"]
    assert invariants["zero_torque"] and invariants["energy_balance_relative"] == pytest.approx(drift, rel=ROUNDING)
    assert invariants["constraint_residual"] < CONTACT_SPEED_TOLERANCE


def _samples_on(trajectory, times):
    """(q, nu) rows of a trajectory at given sample times (which it must contain)."""
    index = np.searchsorted(trajectory.time, times)
    assert np.allclose(trajectory.time[index], times, rtol=0.0, atol=ROUNDING)
    return np.hstack([trajectory.q, trajectory.nu])[index]


@pytest.mark.parametrize("controlled", [False, True], ids=["zero_torque", "lqr"])
def test_rk4_global_error_is_fourth_order(swinging_wip, controlled):
    """Halving dt divides the largest error along the run by 16: the manifold update keeps RK4's order."""
    if controlled:
        design = design_lqr(swinging_wip, compute_torque_limit(swinging_wip))
        # the same gains without saturation: the order needs a smooth closed loop
        controller: LqrController | ZeroTorque = LqrController(design.gains, UNSATURATED_LIMIT)
        initial = InitialState(alpha=0.05, forward_velocity=0.2, yaw_rate=0.5)
    else:
        controller = ZeroTorque()
        initial = InitialState(alpha=ORDER_SWING_ALPHA0, forward_velocity=0.5, yaw_rate=0.8)
    options = SimulationOptions(
        ORDER_DURATION, dt=ORDER_STEPS[0], integrator="adaptive", rtol=REFERENCE_RTOL, atol=REFERENCE_ATOL
    )
    reference = simulate(swinging_wip, initial, options, controller)
    errors = []
    for dt in ORDER_STEPS:
        run = simulate(swinging_wip, initial, SimulationOptions(ORDER_DURATION, dt=dt), controller)
        difference = _samples_on(run, reference.time) - _samples_on(reference, reference.time)
        errors.append(float(np.max(np.linalg.norm(difference, axis=1))))
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(len(errors) - 1)]
    assert all(ORDER_RANGE[0] < order < ORDER_RANGE[1] for order in orders), (errors, orders)


def test_invariants_of_a_saturating_closed_loop(wip):
    """Recovery from 0.3 rad (torque saturated at first): momentum equations and energy balance hold."""
    limit = compute_torque_limit(wip)
    controller = design_lqr(wip, limit)
    trajectory = simulate(wip, InitialState(alpha=0.3), SimulationOptions(2.0, dt=1e-3), controller)
    assert np.max(np.abs(trajectory.tau)) == pytest.approx(limit, rel=ROUNDING)  # it did saturate
    invariants = trajectory.metadata["invariants"]
    assert invariants["quadrature"] == "ode"
    assert invariants["momentum_relative"] < MOMENTUM_TOLERANCE_RK4
    assert invariants["energy_balance_relative"] < ENERGY_BALANCE_TOLERANCE_RK4
    assert invariants["constraint_residual"] < CONTACT_SPEED_TOLERANCE
    assert abs(invariants["motor_work"]) > NONTRIVIAL_BALANCE * invariants["energy_balance_residual"]
    rebuilt = compute_run_invariants(wip, trajectory)
    assert rebuilt.quadrature == "simpson"
    assert rebuilt.energy_balance_relative < ENERGY_BALANCE_TOLERANCE_SIMPSON
    wrong = wip_pin.simulation.trajectory.Trajectory(
        **{
            **{name: getattr(trajectory, name) for name in ("time", "q", "q_paper", "nu", "energy", "momenta")},
            "tau": WRONG_TORQUE_FACTOR * trajectory.tau,
            "constraint_residual": trajectory.constraint_residual,
            "urdf": trajectory.urdf,
            "params": trajectory.params,
            "gravity": trajectory.gravity,
        }
    )
    broken = compute_run_invariants(wip, wrong)
    assert broken.energy_balance_relative > ENERGY_BALANCE_TOLERANCE_SIMPSON
    assert broken.energy_balance_relative > 10 * rebuilt.energy_balance_relative
    assert broken.momentum_relative > 10 * rebuilt.momentum_relative


@pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
def test_an_unpowered_fall_ends_cleanly_at_the_ground(default_wip, tmp_path, integrator):
    options = SimulationOptions(60.0, dt=0.005, integrator=integrator)
    trajectory = simulate(default_wip, InitialState(alpha=0.5), options)
    assert trajectory.metadata["outcome"] == "ground_contact"
    (event,) = trajectory.metadata["events"]
    assert event["kind"] == "ground_contact" and "ground" in event["message"]
    assert trajectory.time[-1] == event["time"] < 60.0
    clearances = np.array([default_wip.ground_clearance(a) for a in trajectory.q_paper[:, 3]])
    assert abs(clearances[-1]) < CONTACT_CLEARANCE_TOLERANCE
    assert np.all(clearances[:-1] > 0.0)
    path = tmp_path / "fall.npz"
    save_trajectory(trajectory, path)
    loaded = load_trajectory(path)
    assert loaded.metadata["events"] == trajectory.metadata["events"]
    assert np.array_equal(loaded.q, trajectory.q)


def test_rk4_and_adaptive_find_the_same_contact(default_wip):
    runs = [
        simulate(
            default_wip, InitialState(alpha=0.5), SimulationOptions(5.0, dt=1e-3, integrator=name, rtol=ENERGY_RUN_RTOL)
        )
        for name in ("rk4", "adaptive")
    ]
    times = [run.metadata["events"][0]["time"] for run in runs]
    assert abs(times[0] - times[1]) < CONTACT_TIME_AGREEMENT


def test_trajectory_file_holds_everything_for_replay(default_wip, tmp_path):
    controller = design_lqr(default_wip, compute_torque_limit(default_wip))
    trajectory = simulate(default_wip, InitialState(alpha=0.1), SimulationOptions(0.5), controller)
    path = tmp_path / "run.npz"
    save_trajectory(trajectory, path)
    loaded = load_trajectory(path)
    for name in ("time", "q", "q_paper", "nu", "tau", "energy", "momenta", "constraint_residual"):
        assert np.array_equal(getattr(loaded, name), getattr(trajectory, name)), name
    assert loaded.metadata == trajectory.metadata
    assert loaded.params == default_wip.params
    replayed = wip_pin.load_wip(loaded.urdf)
    assert replayed.model.nq == default_wip.model.nq
    for q in loaded.q[:: len(loaded) // 5]:
        assert wip_pin.compute_energy(replayed, q, np.zeros(6)) == pytest.approx(
            wip_pin.compute_potential_energy(default_wip, q), rel=ROUNDING
        )


def test_q_paper_is_consistent_with_q(default_wip):
    trajectory = simulate(
        default_wip,
        InitialState(alpha=0.2, forward_velocity=0.5, yaw_rate=2.0),
        SimulationOptions(3.0, dt=0.01),
        design_lqr(default_wip, compute_torque_limit(default_wip), SpeedProfile.constant(0.5, 3.0)),
    )
    assert np.ptp(np.unwrap(trajectory.q_paper[:, 2])) > 2 * math.pi  # heading went round: wrapping exercised
    for q, paper in zip(trajectory.q, trajectory.q_paper, strict=True):
        assert np.max(np.abs(wip_pin.paper_configuration(default_wip.layout, q) - paper)) == 0.0
        assert abs(math.hypot(q[2], q[3]) - 1.0) < ROUNDING


class MomentumFormSystem:
    """A second right-hand side through the plug-in boundary: state (x, y, theta, alpha, phi, alpha_dot, p1, p2).

    (v, theta_dot) come from (alpha_dot, p1, p2) through G^T M S, the
    momenta evolve by Pinocchio's momentum equations (Coriolis matrix and
    gravity), only alpha_ddot comes from the projection: a different set of
    equations from the body-velocity ones the simulator integrates.
    """

    name = "momentum_form"
    state_names = ("x", "y", "theta", "alpha", "phi_left", "phi_right", "alpha_dot", "p1", "p2")

    def __init__(self, wip):
        self.inner = PinocchioReducedSystem(wip)
        self.momentum = MomentumEvaluator(wip)
        self.S = wip.reduced_dynamics.S
        self.wip = wip
        self.data = wip.model.createData()

    def _nu(self, state):
        q = self.wip.configuration(*state[:6])
        coupling = self.momentum.G_T @ pin.crba(self.wip.model, self.data, q) @ self.S  # (2, 3)
        rhs = np.array(state[7:9]) - coupling[:, 0] * state[6]
        v_and_yaw = np.linalg.solve(coupling[:, 1:], rhs)
        return q, np.array([state[6], v_and_yaw[0], v_and_yaw[1]])

    def initial_state(self, initial):
        s = self.inner.initial_state(initial)
        q = self.wip.configuration(*s[:6])
        p = self.momentum.momenta(q, self.S @ np.array(s[6:]))
        return [*s[:7], *p.tolist()]

    def body_state(self, state):
        return (state[3], *self._nu(state)[1].tolist())

    def derivative(self, state, tau_left, tau_right, motion):
        q, nu = self._nu(state)
        inner = self.inner.derivative([*state[:6], *nu.tolist()], tau_left, tau_right, motion)
        p_dot = self.momentum.rates(q, self.S @ nu, np.array([tau_left, tau_right]))
        return [*inner[:7], *p_dot.tolist()]


def test_a_second_right_hand_side_plugs_in_and_agrees(swinging_wip):
    initial = InitialState(alpha=0.3, forward_velocity=0.5, yaw_rate=0.8)
    options = SimulationOptions(2.0, dt=0.01, integrator="adaptive", rtol=ENERGY_RUN_RTOL, atol=ENERGY_RUN_ATOL)
    body = simulate(swinging_wip, initial, options)
    momentum = simulate(swinging_wip, initial, options, system=MomentumFormSystem(swinging_wip))
    assert momentum.metadata["system"] == "momentum_form"
    assert relative_difference(momentum.q, body.q) < PLUGIN_AGREEMENT
    assert relative_difference(momentum.nu, body.nu) < PLUGIN_AGREEMENT


class NanAfter:
    name = "nan_after"

    def __init__(self, t):
        self.t = t

    def torque(self, t, alpha, alpha_dot, forward_velocity, yaw_rate):
        return (math.nan, math.nan) if t > self.t else (0.0, 0.0)

    def describe(self):
        return {"name": self.name}


@pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
def test_a_blow_up_raises_instead_of_returning_nan(default_wip, integrator):
    with pytest.raises(SimulationError, match="non-finite"):
        simulate(default_wip, InitialState(alpha=0.1), SimulationOptions(1.0, integrator=integrator), NanAfter(0.05))


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: SimulationOptions(0.0), "duration"),
        (lambda: SimulationOptions(-1.0), "duration"),
        (lambda: SimulationOptions(float("nan")), "duration"),
        (lambda: SimulationOptions(1.0, dt=0.0), "dt"),
        (lambda: SimulationOptions(1.0, dt=2.0), "dt"),
        (lambda: SimulationOptions(1e6, dt=1e-6), "dt"),
        (lambda: SimulationOptions(1.0, rtol=0.0), "rtol"),
        (lambda: SimulationOptions(1.0, atol=-1.0), "atol"),
        (lambda: SimulationOptions(1.0, integrator="euler"), "integrator"),
    ],
)
def test_bad_options_raise_wip_errors_naming_the_field(make, field):
    with pytest.raises(wip_pin.WipError, match=field):
        make()


@pytest.mark.parametrize(
    ("initial", "field"),
    [
        (InitialState(alpha=float("nan")), "alpha"),
        (InitialState(alpha=2.0), "alpha"),
        (InitialState(forward_velocity=float("inf")), "forward_velocity"),
    ],
)
def test_bad_initial_states_are_refused(default_wip, initial, field):
    with pytest.raises(wip_pin.StateError, match=field):
        simulate(default_wip, initial, SimulationOptions(1.0))


#: An off-axis wheel centre of mass [m]: gravity then pairs with the rolling
#: generator, by m_wheel g 0.01 ~ 0.02 N m on the default robot.
WHEEL_COM_OFFSET = 0.01


def test_momentum_rates_keep_gravity_where_its_pairing_does_not_vanish(default_wip, rng):
    """Symmetric robot: G^T g = 0; off-axis wheel centre of mass: it is not, and both rates match the engine's."""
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
            assert relative_difference(evaluator.rates(q, v, tau), compute_momentum_rates(wip, q, v, tau)) < ROUNDING
            gravity = pin.computeGeneralizedGravity(wip.model, wip.model.createData(), q)
            gravity_pairing = max(gravity_pairing, float(np.max(np.abs(evaluator.G_T @ gravity))))
        assert (gravity_pairing < ROUNDING) is vanishes


def test_any_controller_with_the_protocol_runs_and_its_torques_are_stored(wip):
    class Proportional:
        name = "proportional"

        def torque(self, t, alpha, alpha_dot, forward_velocity, yaw_rate):
            return (2.0 * alpha + 0.1 * alpha_dot, 2.0 * alpha - 0.1 * yaw_rate)

        def describe(self):
            return {"name": self.name}

    controller = Proportional()
    run = simulate(wip, InitialState(alpha=0.05), SimulationOptions(0.2, dt=1e-3), controller)
    assert run.metadata["controller"] == {"name": "proportional"}
    for k in (0, len(run) // 2, len(run) - 1):
        expected = controller.torque(run.time[k], run.q_paper[k, 3], *run.nu[k])
        assert np.array_equal(run.tau[k], expected)


#: The simulator's RK4 run against the plain reference (numpy RK4 on the
#: projection) over REFERENCE_STEPS steps of a saturating closed loop,
#: relative per state component over the run [-]: KKT solve and projection
#: agree to ~1e-15 per evaluation and the stable closed loop does not grow
#: the difference (measured 1e-15 on both robots).
REFERENCE_AGREEMENT = 1e-12
REFERENCE_STEPS = 300
REFERENCE_DT = 1e-3  # [s]


def test_rk4_run_agrees_with_a_plain_numpy_rk4_on_the_projection(wip):
    """The float field and its RK4 (the only ones) against tests/helpers/reference_rk4.py, step by step."""
    from helpers.reference_rk4 import reference_rk4

    from wip_pin.simulation.integrators import Ground, integrate_rk4

    limit = compute_torque_limit(wip)
    controller = design_lqr(wip, limit, SpeedProfile((0.0, 0.2), (0.0, 0.5), (0.0, 0.4)))
    initial = InitialState(x=0.3, y=-0.2, theta=0.7, alpha=0.3, phi_left=0.4, phi_right=-1.1, yaw_rate=0.2)
    system = PinocchioReducedSystem(wip)
    y0 = [*system.initial_state(initial), 0.0, 0.0, 0.0]
    field = ClosedLoop(wip, system, controller)
    grid = REFERENCE_DT * np.arange(REFERENCE_STEPS + 1)
    never = Ground(lambda y: 1.0, 3, (-math.pi, math.pi))
    times, ys, contact = integrate_rk4(field.field, never, y0, grid, len(STATE_NAMES))
    assert contact is None and field.evaluations == 4 * REFERENCE_STEPS
    expected = reference_rk4(wip, controller, np.array(y0), REFERENCE_DT, REFERENCE_STEPS)
    taus = np.array([controller.torque(t, y[3], *y[6:9]) for t, y in zip(times, ys, strict=True)])
    assert np.max(np.abs(taus)) == pytest.approx(limit, rel=ROUNDING)  # the run saturates: the clipping is exercised
    scale = np.maximum(np.max(np.abs(expected), axis=0), 1e-300)
    assert np.max(np.abs(ys - expected) / scale) < REFERENCE_AGREEMENT
