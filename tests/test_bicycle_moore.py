"""Moore's coordinates: maps to Pinocchio both ways, moore_state, and Basu-Mandal et al.'s nonlinear benchmark."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from helpers.dtk_reference import dtk_bicycle

from wip_pin.bicycle import WhippleParameters, load_whipple
from wip_pin.engine.rolling import compute_contact_heights, constraint_matrix
from wip_pin.exceptions import StateError

#: Basu-Mandal, Chatterjee & Papadopoulos 2007, Table 1, print 12-14 significant digits of accelerations of
#: order 1-8: the last printed digit is ~1e-12 [m/s^2, rad/s^2].
BASU_MANDAL_ATOL = 1e-11
#: Round trips through trigonometric functions: a few ulps [rad, m].
ROUND_TRIP_TOLERANCE = 1e-14
#: Central differences with step 1e-6 on functions of order 1: truncation ~1e-12, rounding ~1e-10.
FINITE_DIFFERENCE_TOLERANCE = 1e-8
#: Contact heights and rolling rows at a state built by moore_state: rounding [m, m/s].
ON_MANIFOLD_TOLERANCE = 1e-13


@pytest.fixture(scope="module")
def bike():
    return load_whipple(WhippleParameters.benchmark())


def _random_moore(rng: np.random.Generator) -> np.ndarray:
    q = rng.uniform(-1.0, 1.0, 8)
    q[3] *= 0.5  # roll within +-0.5 rad (the map's roll is in [-pi/2, pi/2])
    q[5] *= 3.0
    q[7] *= 3.0
    return q


def test_configuration_round_trip(bike):
    rng = np.random.default_rng(0)
    for _ in range(50):
        moore_q = _random_moore(rng)
        back = bike.layout.coordinates(bike.layout.configuration(moore_q))
        np.testing.assert_allclose(back, moore_q, atol=ROUND_TRIP_TOLERANCE)


def test_rear_contact_is_on_the_ground_at_q1_q2(bike):
    """Pinocchio's rear contact point (the engine's) is at (q1, -q2, 0) in the z-up world for any Moore q."""
    rng = np.random.default_rng(1)
    data = bike.create_data()
    rear = next(i for i, w in enumerate(bike.rolling.wheels) if w.joint == "rear_wheel_joint")
    from wip_pin.engine.rolling import compute_contact_points

    for _ in range(20):
        moore_q = _random_moore(rng)
        points = compute_contact_points(
            bike.rolling.model, data.data, bike.rolling.wheels, bike.layout.configuration(moore_q)
        )
        np.testing.assert_allclose(points[rear], [moore_q[0], -moore_q[1], 0.0], atol=ROUND_TRIP_TOLERANCE)


def test_velocity_is_the_derivative_of_the_configuration(bike):
    rng = np.random.default_rng(2)
    model = bike.rolling.model
    h = 1e-6
    for _ in range(20):
        moore_q, moore_u = _random_moore(rng), rng.standard_normal(8)
        forward = bike.layout.configuration(moore_q + h * moore_u)
        backward = bike.layout.configuration(moore_q - h * moore_u)
        numeric = pin.difference(model, backward, forward) / (2.0 * h)
        np.testing.assert_allclose(bike.layout.velocity(moore_q, moore_u), numeric, atol=FINITE_DIFFERENCE_TOLERANCE)
        q = bike.layout.configuration(moore_q)
        back = bike.layout.rates(q, bike.layout.velocity(moore_q, moore_u))
        np.testing.assert_allclose(back, moore_u, atol=ROUND_TRIP_TOLERANCE * 10)


def test_accelerations_are_the_second_derivative(bike):
    """Along m(t) = m0 + u0 t + a t^2 / 2, the map of (q, v, v_dot) gives back a (v_dot by central differences)."""
    rng = np.random.default_rng(3)
    h = 1e-5
    for _ in range(10):
        m0, u0, a = _random_moore(rng), rng.standard_normal(8), rng.standard_normal(8)

        def velocity(t, m0=m0, u0=u0, a=a):
            return bike.layout.velocity(m0 + u0 * t + 0.5 * a * t * t, u0 + a * t)

        v_dot = (velocity(h) - velocity(-h)) / (2.0 * h)
        q = bike.layout.configuration(m0)
        got = bike.layout.accelerations(q, velocity(0.0), v_dot)
        np.testing.assert_allclose(got, a, atol=1e-7)


def test_moore_state_upright_straight_running(bike):
    p = bike.params
    speed = 5.0
    q, u, u_dot = bike.moore_state(0.0, 0.0, 0.0, 0.0, -speed / p.r_R, 0.0)
    assert q[4] == pytest.approx(p.lam, abs=1e-15)
    np.testing.assert_allclose(u, [speed, 0, 0, 0, 0, -speed / p.r_R, 0, -speed / p.r_F], atol=1e-13)
    np.testing.assert_allclose(u_dot, 0.0, atol=1e-12)


def test_moore_state_is_on_the_contact_manifold(bike):
    data = bike.create_data()
    q, u, _ = bike.moore_state(0.3, 0.2, -0.4, 0.5, -12.0, 0.7, steer_torque=1.0)
    config = bike.layout.configuration(q)
    heights = compute_contact_heights(bike.rolling.model, data.data, bike.rolling.wheels, config, 0.0)
    np.testing.assert_allclose(heights, 0.0, atol=ON_MANIFOLD_TOLERANCE)
    A = constraint_matrix(bike.rolling, data, config)
    np.testing.assert_allclose(A @ bike.layout.velocity(q, u), 0.0, atol=ON_MANIFOLD_TOLERANCE * 100)
    assert (q[3], q[6], u[3], u[5], u[6]) == (0.2, -0.4, 0.5, -12.0, 0.7)


def test_pitch_agrees_with_dynamicisttoolkit(bike):
    d1, d2, d3 = bike.params.moore_geometry()
    reference = dtk_bicycle().benchmark_to_moore(dtk_bicycle().benchmark_parameters())
    assert (d1, d2, d3) == pytest.approx((reference["d1"], reference["d2"], reference["d3"]), abs=1e-15)
    for roll, steer in [(0.0, 0.0), (0.3, 0.5), (-0.6, 0.2), (0.1, -1.0)]:
        data = bike.create_data()
        pitch = bike.solve_pitch(data, 0.0, roll, steer)
        expected = dtk_bicycle().pitch_from_roll_and_steer(roll, steer, 0.35, 0.3, d1, d2, d3)
        assert pitch == pytest.approx(expected, abs=1e-12)


def test_basu_mandal_table_one(bike):
    """The nonlinear accelerations at Basu-Mandal et al.'s state (large roll, steer and rates), 12-14 digits."""
    lam, r_R = bike.params.lam, bike.params.r_R
    moore = dtk_bicycle().basu_to_moore_input(dtk_bicycle().basu_table_one_input(), r_R, lam)
    q, u, u_dot = bike.moore_state(moore["q3"], moore["q4"], moore["q7"], moore["u4"], moore["u6"], moore["u7"])
    assert q[4] == pytest.approx(moore["q5"], abs=1e-12)
    for i in (1, 3, 5, 8):  # the dependent rates (u2 is Basu-Mandal's lateral velocity, ~1e-14 there)
        assert u[i - 1] == pytest.approx(moore[f"u{i}"], abs=1e-12), f"u{i}"
    moore.update({f"u{i + 1}p": float(u_dot[i]) for i in range(8)})
    moore["q2"] = 0.0  # moore_state puts the rear contact at the origin; accelerations do not depend on it
    ours = dtk_bicycle().moore_to_basu(moore, r_R, lam)
    for name, expected in dtk_bicycle().basu_table_one_output().items():
        assert ours[name] == pytest.approx(expected, abs=BASU_MANDAL_ATOL), name


@pytest.mark.parametrize("field", ["roll", "steer_rate", "steer_torque"])
def test_moore_state_refuses_non_finite_inputs(bike, field):
    values = dict(yaw=0.0, roll=0.0, steer=0.0, roll_rate=0.0, rear_wheel_rate=-10.0, steer_rate=0.0)
    values[field] = math.nan
    with pytest.raises(StateError, match=field):
        bike.moore_state(**values)


def test_moore_state_refuses_a_lean_with_no_ground_contact(bike):
    with pytest.raises(StateError, match="touch the ground"):
        bike.moore_state(0.0, 1.55, 1.5, 0.0, 0.0, 0.0)


def test_load_from_urdf_file(tmp_path, bike):
    path = tmp_path / "bike.urdf"
    path.write_text(bike.urdf)
    again = load_whipple(path)
    assert again.params == bike.params
    assert [w.joint for w in again.rolling.wheels] == [w.joint for w in bike.rolling.wheels]
    assert again.rolling.rank == 6 and again.rolling.dimension_of_D == 3


def test_torques_are_conjugate_to_moores_coordinates(bike):
    """The power of the generalized force is T_delta u7 + T_rear u6 + T_phi u4 at any state (virtual work)."""
    rng = np.random.default_rng(4)
    for _ in range(20):
        moore_q, moore_u = _random_moore(rng), rng.standard_normal(8)
        q = bike.layout.configuration(moore_q)
        v = bike.layout.velocity(moore_q, moore_u)
        steer, rear, roll = rng.standard_normal(3)
        tau = bike.generalized_force(q, steer_torque=steer, rear_wheel_torque=rear, roll_torque=roll)
        assert tau @ v == pytest.approx(steer * moore_u[6] + rear * moore_u[5] + roll * moore_u[3], abs=1e-12)
