"""Coordinate maps between Pinocchio and the paper."""

import numpy as np
import pinocchio as pin
import pytest

import wip_pin
from wip_pin.engine.coordinates import rates_matrix


@pytest.mark.parametrize("wheel_angles", wip_pin.WHEEL_ANGLE_CONVENTIONS)
def test_configuration_round_trip(default_wip, rng, wheel_angles):
    layout = default_wip.layout
    for _ in range(20):
        paper = np.array(
            [*rng.uniform(-3, 3, 2), *rng.uniform(-np.pi, np.pi, 1), rng.uniform(-1, 1), *rng.uniform(-3, 3, 2)]
        )
        q = wip_pin.build_configuration(layout, *paper, wheel_angles=wheel_angles)
        back = wip_pin.paper_configuration(layout, q, wheel_angles)
        wrap = lambda x: np.arctan2(np.sin(x), np.cos(x))  # noqa: E731
        np.testing.assert_allclose(back[:4], paper[:4], atol=1e-14)
        np.testing.assert_allclose(wrap(back[4:] - paper[4:]), 0, atol=1e-14)
        assert np.linalg.norm(q[2:4]) == pytest.approx(1.0)  # cos/sin slots stay on the circle


def test_absolute_angle_is_pitch_plus_relative(default_wip):
    q = default_wip.configuration(alpha=0.3, phi_left=0.2, phi_right=-0.1)
    absolute = wip_pin.paper_configuration(default_wip.layout, q, "absolute")
    assert absolute[4] == pytest.approx(0.5) and absolute[5] == pytest.approx(0.2)
    assert wip_pin.absolute_wheel_angle(0.3, 0.2) == pytest.approx(0.5)
    assert wip_pin.relative_wheel_angle(0.3, 0.5) == pytest.approx(0.2)


@pytest.mark.parametrize("wheel_angles", wip_pin.WHEEL_ANGLE_CONVENTIONS)
def test_rates_match_finite_differences_of_the_paper_coordinates(default_wip, rng, wheel_angles):
    """P(q) v is d/dt of paper_configuration along q(t) = q (+) t v."""
    wip = default_wip
    step = 1e-6
    for _ in range(20):
        q = wip.configuration(theta=rng.uniform(-3, 3), alpha=rng.uniform(-1, 1))
        v = rng.normal(size=6)
        plus = wip_pin.paper_configuration(wip.layout, pin.integrate(wip.model, q, step * v), wheel_angles)
        minus = wip_pin.paper_configuration(wip.layout, pin.integrate(wip.model, q, -step * v), wheel_angles)
        fd = (plus - minus) / (2 * step)
        np.testing.assert_allclose(wip_pin.rates_from_velocity(wip.layout, q, v, wheel_angles), fd, atol=1e-8)
        back = wip_pin.velocity_from_rates(wip.layout, q, rates_matrix(wip.layout, q, wheel_angles) @ v, wheel_angles)
        np.testing.assert_allclose(back, v, atol=1e-13)


def test_unknown_convention(default_wip):
    with pytest.raises(wip_pin.ChoiceError, match="absolute, relative"):
        default_wip.configuration(wheel_angles="sideways")
