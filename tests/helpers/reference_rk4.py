"""A slow, plain reference for the simulator's closed loop and RK4: numpy arrays and the engine's projection.

The simulator's field works on lists of Python floats with Pinocchio's KKT
solve and reused buffers; this reference rebuilds each piece the
straightforward way, from functions that share no code with that path:

* q from the paper coordinates by :meth:`WipModel.configuration`, v = S nu
  with S from :func:`compute_distribution_basis`;
* nu_dot from :func:`compute_constrained_dynamics` (the projection onto D,
  S^T M S nu_dot = S^T (B tau - h - M S_dot nu));
* the configuration rates from :func:`rates_from_velocity` (P(q) v);
* the motor power from :func:`compute_motor_power`, the momentum rates from
  :func:`compute_momentum_rates` (generators and Coriolis matrix rebuilt at
  every call);
* one classical RK4 step written on numpy arrays.
"""

from __future__ import annotations

import numpy as np

import wip_pin
from wip_pin.engine.constraints import compute_distribution_basis
from wip_pin.engine.coordinates import rates_from_velocity
from wip_pin.engine.dynamics import compute_constrained_dynamics, compute_momentum_rates, compute_motor_power


def reference_field(wip: wip_pin.WipModel, controller, t: float, y: np.ndarray) -> np.ndarray:
    """dy/dt for y = (x, y, theta, alpha, phi_left, phi_right, alpha_dot, v, theta_dot, W, I1, I2)."""
    q = wip.configuration(*y[:6])
    nu = y[6:9]
    v = compute_distribution_basis(wip, q, "body") @ nu
    tau = np.array(controller.torque(t, float(y[3]), *(float(x) for x in nu)))
    return np.concatenate(
        [
            rates_from_velocity(wip.layout, q, v),
            compute_constrained_dynamics(wip, q, v, tau).nu_dot,
            [compute_motor_power(wip, v, tau)],
            compute_momentum_rates(wip, q, v, tau),
        ]
    )


def reference_rk4(wip: wip_pin.WipModel, controller, y0: np.ndarray, dt: float, steps: int) -> np.ndarray:
    """Classical RK4 of :func:`reference_field` from y0 with a fixed step dt [s]: y at every step (steps + 1, 12)."""
    ys = np.empty((steps + 1, len(y0)))
    ys[0] = y0
    for k in range(steps):
        t, y = k * dt, ys[k]
        k1 = reference_field(wip, controller, t, y)
        k2 = reference_field(wip, controller, t + dt / 2, y + dt / 2 * k1)
        k3 = reference_field(wip, controller, t + dt / 2, y + dt / 2 * k2)
        k4 = reference_field(wip, controller, t + dt, y + dt * k3)
        ys[k + 1] = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ys
