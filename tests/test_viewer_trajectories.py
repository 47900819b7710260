"""Kinematic trajectories for the viewer tests, and checks that they are what they claim.

The viewer tests must not depend on the simulator, so they replay motions
written down by hand: the robot rolling without slipping at constant speed
v and yaw rate w, at a constant pitch alpha. In closed form (heading theta0
at t = 0, start at the origin)::

    theta(t) = theta0 + w t
    x(t), y(t) = v t (cos theta0, sin theta0)                       if w = 0
               = (v / w) (sin theta - sin theta0, cos theta0 - cos theta)  else
    phi_left(t)  = (v - w d / 2) t / r     (wheel angles relative to the body)
    phi_right(t) = (v + w d / 2) t / r

Every other field of the trajectory is filled by the core's functions
(paper coordinates, energy, momenta, contact speeds), and the tests below
check that the motion satisfies the rolling constraints, so that a viewer
test never replays an impossible motion.
"""

from __future__ import annotations

import numpy as np
from helpers.robots import segway_parameters
from helpers.viewer_motions import ROLLING_TOLERANCE, rolling_trajectory

import wip_pin
from wip_pin.simulation.trajectory import load_trajectory, save_trajectory

#: Relative error of wheel rates from finite differences of the stored angles
#: [-]: the angles are linear in time, so only the rounding of atan2 (1e-16 rad)
#: divided by the 5 ms step remains (about 1e-13).
WHEEL_RATE_TOLERANCE = 1e-9
#: Largest energy change along a constant-velocity motion at constant pitch,
#: relative to the energy [-] (rounding only: kinetic and potential energy
#: are both constant).
ENERGY_TOLERANCE = 1e-12


def test_rolling_motions_satisfy_the_rolling_constraints():
    for params in (wip_pin.WipParameters.default(), segway_parameters()):
        for yaw_rate in (0.0, 0.8):
            _, trajectory = rolling_trajectory(params, yaw_rate=yaw_rate, heading=0.4, alpha=0.15, rate=20.0)
            assert np.max(trajectory.constraint_residual) <= ROLLING_TOLERANCE
            energy = trajectory.energy
            assert np.ptp(energy) <= ENERGY_TOLERANCE * np.max(np.abs(energy))


def test_wheel_angles_follow_the_wheel_speeds():
    """Finite differences of the stored wheel angles give (v -/+ w d/2) / r (a second derivation)."""
    wip, trajectory = rolling_trajectory(yaw_rate=0.8, rate=200.0, duration=0.5)
    dt = np.diff(trajectory.time)
    for column, sign in ((4, -1.0), (5, 1.0)):
        rates = np.diff(np.unwrap(trajectory.q_paper[:, column])) / dt
        expected = (0.5 + sign * 0.8 * wip.track_width / 2.0) / wip.wheel_radius
        np.testing.assert_allclose(rates, expected, rtol=WHEEL_RATE_TOLERANCE)


def test_rolling_trajectory_survives_the_file_format(tmp_path):
    _, trajectory = rolling_trajectory(duration=0.5)
    save_trajectory(trajectory, tmp_path / "run.npz")
    loaded = load_trajectory(tmp_path / "run.npz")
    np.testing.assert_array_equal(loaded.q, trajectory.q)
    assert loaded.urdf == trajectory.urdf
