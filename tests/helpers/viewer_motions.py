"""Kinematic trajectories for the viewer tests: the robot rolling without slipping, written in closed form.

The viewer tests must not depend on the simulator, so they replay motions
written down by hand (see ``tests/test_viewer_trajectories.py``, which
checks that they satisfy the rolling constraints).
"""

from __future__ import annotations

import math

import numpy as np

import wip_pin
from wip_pin.engine.constraints import compute_contact_velocities, compute_distribution_basis
from wip_pin.engine.dynamics import compute_energy, compute_nonholonomic_momenta
from wip_pin.simulation.trajectory import Trajectory

#: Largest contact-point speed of a hand-written rolling motion [m/s]: the
#: wheel angles are exact, so only rounding remains.
ROLLING_TOLERANCE = 1e-12


def rolling_pose(wip: wip_pin.WipModel, t: float, speed: float, yaw_rate: float, heading: float):
    """(x, y, theta, phi_left, phi_right) at time t of the closed-form motion above."""
    theta = heading + yaw_rate * t
    if yaw_rate == 0.0:
        x, y = speed * t * math.cos(heading), speed * t * math.sin(heading)
    else:
        x = speed / yaw_rate * (math.sin(theta) - math.sin(heading))
        y = speed / yaw_rate * (math.cos(heading) - math.cos(theta))
    half = wip.track_width / 2.0
    r = wip.wheel_radius
    return x, y, theta, (speed - yaw_rate * half) * t / r, (speed + yaw_rate * half) * t / r


def rolling_trajectory(
    params: wip_pin.WipParameters | None = None,
    *,
    speed: float = 0.5,
    yaw_rate: float = 0.0,
    heading: float = 0.0,
    alpha: float = 0.0,
    duration: float = 2.0,
    rate: float = 100.0,
) -> tuple[wip_pin.WipModel, Trajectory]:
    """The robot rolling at constant speed [m/s] and yaw rate [rad/s], pitch alpha [rad].

    Returns:
        The robot and its trajectory sampled at ``rate`` [Hz] for ``duration`` [s].
    """
    params = params or wip_pin.WipParameters.default()
    wip = wip_pin.load_wip(params)
    time = np.arange(round(duration * rate) + 1) / rate
    nu = np.array([0.0, speed, yaw_rate])
    rows = {name: [] for name in ("q", "q_paper", "energy", "momenta", "constraint_residual")}
    for t in time:
        x, y, theta, phi_left, phi_right = rolling_pose(wip, float(t), speed, yaw_rate, heading)
        q = wip.configuration(x=x, y=y, theta=theta, alpha=alpha, phi_left=phi_left, phi_right=phi_right)
        v = compute_distribution_basis(wip, q, "body") @ nu
        rows["q"].append(q)
        rows["q_paper"].append(wip_pin.paper_configuration(wip.layout, q))
        rows["energy"].append(compute_energy(wip, q, v))
        rows["momenta"].append(compute_nonholonomic_momenta(wip, q, v))
        rows["constraint_residual"].append(float(np.max(np.abs(compute_contact_velocities(wip, q, v)))))
    n = len(time)
    trajectory = Trajectory(
        time=time,
        nu=np.tile(nu, (n, 1)),
        tau=np.zeros((n, 2)),
        urdf=wip.urdf,
        params=params,
        gravity=params.gravity,
        metadata={"integrator": "closed form (tests/test_viewer_trajectories.py)"},
        **{name: np.array(values, dtype=float) for name, values in rows.items()},
    )
    return wip, trajectory
