"""The LQR at upright and the scenarios it must meet on the full Pinocchio dynamics."""

import math

import numpy as np
import pytest
import scipy.linalg
from helpers.robots import ROBOTS, relative_difference

import wip_pin
from wip_pin.engine.coordinates import V_FORWARD, V_PITCH, V_YAW
from wip_pin.engine.dynamics import body_state
from wip_pin.simulation.control import (
    TORQUE_LIMIT_HOLD_TILT,
    LqrController,
    LqrWeights,
    SpeedProfile,
    compute_linearisation,
    compute_lqr_gains,
    compute_torque_limit,
    design_lqr,
    linearise_upright,
)
from wip_pin.simulation.scenarios import (
    EIGHT_RADIUS,
    ROBUSTNESS_FACTOR,
    ROBUSTNESS_FIELDS,
    SCENARIOS,
    evaluate_scenario,
    get_scenario,
    robustness_corners,
    run_scenario,
)

#: Finite-difference step of the second linearisation, through the KKT
#: solve [state units, N m]: ten times the first, so the two differ in
#: path and in step.
KKT_LINEARISATION_STEP = 1e-4
#: Agreement of the two linearisations relative to each matrix's norm [-]:
#: truncation ~ step^2 |f'''| ~ 1e-7 for the larger step dominates
#: (measured 2e-8 for A and 3e-16 for B, which is exactly linear in tau).
LINEARISATION_AGREEMENT = 1e-6
#: Entries that the robot's left-right symmetry makes zero or equal at rest,
#: relative to the matrix norm [-] (finite-difference rounding; measured 1e-16).
SYMMETRY_TOLERANCE = 1e-8
#: Gains from scipy's Riccati solver against the Hamiltonian eigenvector
#: construction, relative [-] (both backward stable; measured 3e-13).
GAIN_AGREEMENT = 1e-8
#: Hold torque from Pinocchio's gravity against m_b g b sin(alpha), relative [-].
HOLD_TORQUE_AGREEMENT = 1e-12
#: Rounding of the controller's arithmetic [N m].
TORQUE_ROUNDING = 1e-12

#: Energy balance relative to |E0| of every scenario run (RK4, dt = 2 ms,
#: with saturation in the recovery) [-]: measured at most 1.3e-6.
SCENARIO_ENERGY_BALANCE = 1e-5
#: Momentum equations of every scenario run, relative [-] (measured <= 5e-8).
SCENARIO_MOMENTUM = 1e-6
#: Contact-point speed of every scenario run [m/s].
SCENARIO_CONTACT_SPEED = 1e-13
#: The figure eight's circles: each lobe reaches 2 R to the side, within
#: this fraction of R [-] (tracking lag shifts it by a few percent).
EIGHT_LOBE_TOLERANCE = 0.1
#: The heading of the figure eight: +2 pi then back to 0, within [rad].
EIGHT_HEADING_TOLERANCE = 0.1
#: RK4 step of the robustness runs [s]: twice the default, still far inside
#: RK4's stability region for the closed-loop poles (|lambda| dt < 0.8).
ROBUSTNESS_DT = 4e-3
#: Random corners per robot in the robustness test, besides all-low and all-high.
ROBUSTNESS_TEST_CORNERS = 4


def kkt_reduced_accelerations(wip):
    """nu_dot from Pinocchio's KKT solve (pin.forwardDynamics), the second path."""

    def accelerations(alpha, nu, tau):
        q, v = body_state(wip, alpha, *nu)
        a, _ = wip_pin.compute_kkt_dynamics(wip, q, v, tau)
        return np.array([a[V_PITCH], a[V_FORWARD], a[V_YAW]])

    return accelerations


@pytest.mark.parametrize(("v0", "w0"), [(0.0, 0.0), (1.0, 0.5)])
def test_linearisation_agrees_with_the_kkt_path(wip, v0, w0):
    projected = linearise_upright(wip, v0, w0)
    kkt = compute_linearisation(kkt_reduced_accelerations(wip), v0, w0, step=KKT_LINEARISATION_STEP)
    assert relative_difference(projected.A, kkt.A) < LINEARISATION_AGREEMENT
    assert relative_difference(projected.B, kkt.B) < LINEARISATION_AGREEMENT


def test_linearisation_at_rest_decouples_yaw_by_symmetry(wip):
    """At rest, upright: the sum of the torques drives (alpha, v), their difference drives theta_dot only."""
    model = linearise_upright(wip)
    A, B = model.A, model.B
    scale_a, scale_b = np.linalg.norm(A), np.linalg.norm(B)
    assert np.max(np.abs(A[3])) < SYMMETRY_TOLERANCE * scale_a
    assert np.max(np.abs(A[:, 3])) < SYMMETRY_TOLERANCE * scale_a
    assert np.max(np.abs(B[:3, 0] - B[:3, 1])) < SYMMETRY_TOLERANCE * scale_b
    assert abs(B[3, 0] + B[3, 1]) < SYMMETRY_TOLERANCE * scale_b
    assert A[1, 0] > 0.0  # upright is unstable: gravity tips the body further
    assert B[1, 0] < 0.0 < B[2, 0]  # a forward torque pitches the body back and drives forward
    assert B[3, 1] > 0.0  # more torque on the right wheel turns left (counter-clockwise)


def hamiltonian_gains(A, B, Q, R):
    """LQR gains from the stable invariant subspace of the Hamiltonian matrix (a second construction)."""
    n = A.shape[0]
    R_inv = np.linalg.inv(R)
    H = np.block([[A, -B @ R_inv @ B.T], [-Q, -A.T]])
    values, vectors = scipy.linalg.eig(H)
    stable = vectors[:, values.real < 0]
    P = np.real(stable[n:] @ np.linalg.inv(stable[:n]))
    return R_inv @ B.T @ P


def test_lqr_gains_and_stability(wip):
    limit = compute_torque_limit(wip)
    controller = design_lqr(wip, limit)
    Q, R = LqrWeights().matrices(limit)
    assert (
        relative_difference(
            controller.gains, hamiltonian_gains(controller.linear_model.A, controller.linear_model.B, Q, R)
        )
        < GAIN_AGREEMENT
    )
    assert relative_difference(controller.gains, compute_lqr_gains(controller.linear_model, Q, R)) == 0.0
    poles = controller.closed_loop_poles()
    assert np.all(poles.real < 0.0)
    open_loop = np.linalg.eigvals(controller.linear_model.A)
    assert np.max(open_loop.real) > 0.0  # the plant alone is unstable


def test_torque_limit_is_half_the_hold_torque(wip):
    p = wip.params
    hold = p.body_mass * p.gravity * p.com_distance * math.sin(TORQUE_LIMIT_HOLD_TILT)
    assert compute_torque_limit(wip) == pytest.approx(0.5 * hold, rel=HOLD_TORQUE_AGREEMENT)


def test_controller_clips_each_motor(default_wip):
    limit = compute_torque_limit(default_wip)
    controller = design_lqr(default_wip, limit, SpeedProfile.constant(0.3, -0.2))
    nu_small = np.array([0.001, 0.3, -0.2])
    expected = -controller.gains @ np.array([0.001, nu_small[0], 0.0, 0.0])
    assert np.max(np.abs(np.array(controller.torque(0.0, 0.001, *nu_small)) - expected)) < TORQUE_ROUNDING
    for alpha in (-1.0, 1.0):
        tau = np.array(controller.torque(0.0, alpha, 5.0 * alpha, 0.0, 3.0))
        assert np.all(np.abs(tau) <= limit) and np.max(np.abs(tau)) == limit


def test_speed_profile_interpolates_and_holds():
    profile = SpeedProfile((0.0, 2.0), (0.0, 1.0), (0.0, -0.5))
    assert profile.at(1.0) == (0.5, -0.25)
    assert profile.at(10.0) == (1.0, -0.5)
    assert np.array_equal(profile.sample(np.array([0.0, 2.0])), [[0.0, 0.0], [1.0, -0.5]])
    for bad in [((0.0, 0.0), (0, 1), (0, 0)), ((1.0,), (0,), (0,)), ((0.0, 1.0), (0.0, math.nan), (0, 0))]:
        with pytest.raises(wip_pin.StateError):
            SpeedProfile(*bad)


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_scenario_meets_its_figures(wip, name):
    scenario = get_scenario(name)
    trajectory, result = run_scenario(wip, scenario)
    assert trajectory.metadata["system"] == "pinocchio"  # the full nonlinear dynamics
    assert trajectory.metadata["outcome"] == "completed"
    figures = scenario.figures
    limit = compute_torque_limit(wip)
    assert result.judged and result.passed, result.failures
    assert result.settling_time is not None and result.settling_time <= figures.settle_within
    assert result.alpha_error < figures.alpha_band
    assert result.velocity_error < figures.velocity_tolerance
    assert result.yaw_rate_error < figures.yaw_rate_tolerance
    assert result.peak_torque <= limit + TORQUE_ROUNDING
    assert np.max(np.abs(trajectory.tau)) == result.peak_torque
    invariants = trajectory.metadata["invariants"]
    assert invariants["energy_balance_relative"] < SCENARIO_ENERGY_BALANCE
    assert invariants["momentum_relative"] < SCENARIO_MOMENTUM
    assert invariants["constraint_residual"] < SCENARIO_CONTACT_SPEED
    assert trajectory.metadata["scenario_result"] == result.to_dict()
    if name == "recover":
        assert result.saturated_fraction > 0.0  # the recovery does use the whole torque
    if name == "figure_eight":
        assert result.closure_distance is not None and result.closure_distance <= figures.closure_tolerance
        y = trajectory.q_paper[:, 1]
        assert abs(y.max() - 2 * EIGHT_RADIUS) < EIGHT_LOBE_TOLERANCE * EIGHT_RADIUS
        assert abs(y.min() + 2 * EIGHT_RADIUS) < EIGHT_LOBE_TOLERANCE * EIGHT_RADIUS
        heading = np.unwrap(trajectory.q_paper[:, 2])
        assert abs(heading.max() - 2 * math.pi) < EIGHT_HEADING_TOLERANCE
        assert abs(heading[-1]) < EIGHT_HEADING_TOLERANCE


def test_a_weak_motor_fails_the_recovery(default_wip):
    """The verdict can fail: with a tenth of the torque the body cannot be caught."""
    scenario = get_scenario("recover")
    trajectory, result = run_scenario(default_wip, scenario, torque_limit=0.1 * compute_torque_limit(default_wip))
    assert result.reached_ground and not result.passed
    assert any("ground" in failure for failure in result.failures)
    assert trajectory.metadata["outcome"] == "ground_contact"


def test_a_free_run_is_measured_but_not_judged(default_wip):
    from wip_pin.simulation.scenarios import free_scenario

    scenario = free_scenario(0.1, 2.0, "lqr", 0.2, 0.0)
    trajectory, result = run_scenario(default_wip, scenario)
    assert not result.judged and not result.passed and not result.failures
    assert result == evaluate_scenario(trajectory, scenario, compute_torque_limit(default_wip))
    with pytest.raises(wip_pin.ChoiceError, match="lqr"):
        free_scenario(0.1, 2.0, "pid")
    with pytest.raises(wip_pin.ChoiceError, match="figure_eight"):
        get_scenario("nope")


def test_robustness_corners_cover_every_parameter(default_wip):
    corners = robustness_corners(default_wip.params, random_corners=ROBUSTNESS_TEST_CORNERS)
    labels = [label for label, _ in corners]
    assert labels[0] == "-" * len(ROBUSTNESS_FIELDS) and labels[1] == "+" * len(ROBUSTNESS_FIELDS)
    assert len(set(labels)) == len(labels) == 2 + ROBUSTNESS_TEST_CORNERS
    nominal = default_wip.params
    for label, params in corners:
        for sign, name in zip(label, ROBUSTNESS_FIELDS, strict=True):
            expected = 1.0 + (ROBUSTNESS_FACTOR if sign == "+" else -ROBUSTNESS_FACTOR)
            ratio = np.asarray(getattr(params, name)) / np.asarray(getattr(nominal, name))
            assert np.allclose(ratio, expected, rtol=TORQUE_ROUNDING)


@pytest.mark.parametrize("robot", sorted(ROBOTS))
@pytest.mark.parametrize("name", ["recover", "drive"])
def test_stays_upright_with_20_percent_model_errors(robot, name):
    """A controller designed on a model with every parameter off by +-20 % still meets the (robust) figures."""
    wip = wip_pin.load_wip(ROBOTS[robot]())
    scenario = get_scenario(name)
    for label, params in robustness_corners(wip.params, random_corners=ROBUSTNESS_TEST_CORNERS):
        trajectory, result = run_scenario(wip, scenario, dt=ROBUSTNESS_DT, model_wip=wip_pin.load_wip(params))
        assert trajectory.metadata["outcome"] == "completed", label
        assert result.passed, (label, result.failures)
        assert result.settling_time <= scenario.figures.robust_settle_within


def test_gains_differ_for_a_wrong_model(default_wip):
    """The sweep does test something: the wrong models give different gains."""
    limit = compute_torque_limit(default_wip)
    nominal = design_lqr(default_wip, limit).gains
    for _, params in robustness_corners(default_wip.params, random_corners=2):
        wrong = design_lqr(wip_pin.load_wip(params), limit).gains
        assert relative_difference(wrong, nominal) > ROBUSTNESS_FACTOR / 10


def test_lqr_controller_validates_its_inputs():
    with pytest.raises(wip_pin.StateError, match="gains"):
        LqrController(np.zeros((3, 4)), 1.0)
    with pytest.raises(wip_pin.StateError, match="torque_limit"):
        LqrController(np.zeros((2, 4)), 0.0)
    with pytest.raises(wip_pin.StateError, match="weights.alpha"):
        LqrWeights(alpha=-1.0).matrices(1.0)


def test_speed_profile_at_is_np_interp_bit_for_bit():
    """The controller's reference on floats against np.interp: knots, between them, before and after."""
    profile = SpeedProfile((0.0, 0.3, 1.7, 2.0, 5.5), (0.0, 0.7, 0.7, -0.2, 1.3), (0.1, -0.4, 0.9, 0.9, 0.0))
    times = np.concatenate([np.linspace(-1.0, 7.0, 4001), profile.times, np.random.default_rng(3).uniform(0, 6, 2000)])
    expected = profile.sample(times)
    assert np.array_equal(np.array([profile.at(t) for t in times.tolist()]), expected)
    constant = SpeedProfile.constant(0.4, -0.1)
    assert constant.at(-1.0) == constant.at(0.0) == constant.at(1e9) == (0.4, -0.1)
