"""Corrected forms hold on states and robots not used to write them; the corrected
Case I and Case II systems reproduce Pinocchio's dynamics."""

import pytest
from helpers.robots import odd_robot, random_state, relative_difference, segway_parameters

import wip_pin
from wip_pin.engine.dynamics import compute_momentum_rates
from wip_pin.paper import HOLDS_TOLERANCE, run_check
from wip_pin.paper.corrected_systems import Case2Constants, case1_accelerations, case2_rates, case2_velocities

#: Agreement of the closed-form corrected systems with Pinocchio's KKT solve [-]:
#: direct solves of well-conditioned systems, rounding-level (~1e-13).
SYSTEM_AGREEMENT = 1e-10


@pytest.mark.parametrize(
    ("name", "params", "seed"),
    [("default", wip_pin.WipParameters.default(), 2024), ("segway", segway_parameters(), 7), ("odd", odd_robot(), 99)],
)
def test_every_corrected_form_holds(name, params, seed):
    report = run_check(params, states=400, seed=seed, units=False)
    for result in report.results:
        if result.entry.has_alternative:
            assert result.alternative_max_rel_residual < HOLDS_TOLERANCE, (name, result.entry.id)
        assert result.corrected_holds in (True, None), result.entry.id


@pytest.mark.parametrize("params", [wip_pin.WipParameters.default(), segway_parameters(), odd_robot()])
def test_corrected_case1_system_reproduces_pinocchio(params, rng):
    wip = wip_pin.load_wip(params)
    for _ in range(100):
        q, v, tau = random_state(wip, rng)
        a, _ = wip_pin.compute_kkt_dynamics(wip, q, v, tau)
        rates = wip_pin.rates_from_velocity(wip.layout, q, v, "absolute")
        # pitch and wheel rows of P do not depend on q, so they map accelerations too
        accelerations = wip_pin.rates_from_velocity(wip.layout, q, a, "absolute")
        predicted = case1_accelerations(params, q[4], rates[3], rates[4], rates[5], tau[0], tau[1])
        assert relative_difference(predicted, accelerations[3:6]) < SYSTEM_AGREEMENT


@pytest.mark.parametrize("params", [wip_pin.WipParameters.default(), segway_parameters(), odd_robot()])
def test_corrected_case2_system_reproduces_pinocchio(params, rng):
    wip = wip_pin.load_wip(params)
    constants = Case2Constants.from_parameters(params)
    for _ in range(100):
        q, v, tau = random_state(wip, rng)
        a, _ = wip_pin.compute_kkt_dynamics(wip, q, v, tau)
        p1, p2 = wip_pin.compute_nonholonomic_momenta(wip, q, v)
        alpha_ddot, p1_dot, p2_dot = case2_rates(constants, q[4], v[3], p1, p2, tau[0], tau[1])
        assert relative_difference(alpha_ddot, a[3]) < SYSTEM_AGREEMENT
        # momentum rates against the Coriolis-matrix path (not the one the check uses)
        assert relative_difference([p1_dot, p2_dot], compute_momentum_rates(wip, q, v, tau)) < SYSTEM_AGREEMENT
        forward, yaw_rate, _ = case2_velocities(constants, q[4], v[3], p1, p2)
        assert relative_difference([forward, yaw_rate], [v[0], v[2]]) < SYSTEM_AGREEMENT
