r"""The RK4 hot loop of the Pinocchio closed loop, on Python floats.

A 10 s run at 1 kHz is 40,000 evaluations of the closed-loop field (RK4's
four stages per step). Through numpy arrays each evaluation cost 13.6 us,
of which Pinocchio's calls (the KKT solve, the Coriolis matrix and gravity
for the momentum quadrature) were 4.4 us; the rest was numpy on 3- to
12-vectors, where one call costs more than its arithmetic. Here the same
field works on a list of floats:

* the controller's ``torque_values`` (floats in, floats out);
* q, nu and tau written into numpy views of ``array.array`` buffers;
* the reduced dynamics' evaluator, ``wip.reduced_dynamics.accelerations``
 , which also leaves v = S nu
  in its velocity buffer;
* p_dot = G^T (C^T v + B tau) with Pinocchio's Coriolis matrix; the
  gravity term G^T g is left out where it vanishes
  (:attr:`wip_pin.simulation.invariants.MomentumEvaluator.gravity_pairing_vanishes`);
* the reconstruction and the motor power as float arithmetic.

The values are those of the general path of
:class:`wip_pin.simulation.simulate.ClosedLoop` up to rounding (tests compare both),
and RK4's combination of the stages is numpy's, element by element.

The integrated vector is y = (s, W, int p1_dot, int p2_dot) with s of
:data:`wip_pin.simulation.simulate.STATE_NAMES` (12 floats).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from wip_pin.engine.coordinates import V_FORWARD, V_LATERAL, V_PITCH, V_YAW
from wip_pin.engine.model import WipModel
from wip_pin.exceptions import SimulationError
from wip_pin.simulation.control import Controller, torque_function
from wip_pin.simulation.invariants import MomentumEvaluator

if TYPE_CHECKING:
    from wip_pin.simulation.simulate import PinocchioReducedSystem

#: Length of the system's state (x, y, theta, alpha, phi_left, phi_right, alpha_dot, v, theta_dot).
SYSTEM_STATES = 9

FloatField = Callable[[float, list[float]], list[float]]


class FloatClosedLoop:
    """dy/dt of the Pinocchio system under its controller, y a list of 12 floats.

    Pinocchio's q and the evaluator's nu and tau are numpy views of
    ``array.array`` buffers, so the floats are written into them item by
    item, without a list-to-array conversion per call
    (:meth:`wip_pin.engine.dynamics.ReducedDynamics.float_accelerations`).

    Args:
        wip: The robot (its ``reduced_dynamics``: constant A and S).
        system: Its :class:`wip_pin.simulation.simulate.PinocchioReducedSystem`, whose
            ``fill_values`` writes q (the same q as the general path).
        controller: The torque law.
        momentum: The robot's momentum evaluator (its generators and gravity pairing).
    """

    def __init__(
        self, wip: WipModel, system: PinocchioReducedSystem, controller: Controller, momentum: MomentumEvaluator
    ):
        dynamics = wip.reduced_dynamics
        self.model, self.data = wip.model, wip.data
        #: The reduced dynamics' evaluator on floats;
        #: it leaves v = S nu in :attr:`velocity`.
        self.accelerations = dynamics.float_accelerations
        self.velocity = dynamics.velocity
        self.wheel_v = tuple(int(i) for i in wip.layout.wheel_v)
        self.G_T = momentum.G_T
        self.gravity_pairing_vanishes = momentum.gravity_pairing_vanishes
        self.G_T_B = [tuple(float(c) for c in row) for row in momentum.G_T_B]
        self.fill_configuration = system.fill_values
        self.q = system.q
        self.torque = torque_function(controller)
        self.evaluations = 0

    def __call__(self, t: float, y: list[float]) -> list[float]:
        """dy/dt at (t, y) for the system's 9 states y (the quadratures do not feed back), 12 floats.

        Raises:
            SimulationError: When the derivative is not finite.
        """
        self.evaluations += 1
        x, y_position, theta, alpha, phi_left, phi_right, alpha_dot, forward_velocity, yaw_rate = y
        tau_left, tau_right = self.torque(t, alpha, alpha_dot, forward_velocity, yaw_rate)
        q = self.q
        c, s = self.fill_configuration(q, x, y_position, theta, alpha, phi_left, phi_right)
        alpha_ddot, v_dot, theta_ddot = self.accelerations(
            q, alpha_dot, forward_velocity, yaw_rate, tau_left, tau_right
        )
        velocity = self.velocity
        v = velocity.tolist()
        model, data = self.model, self.data
        # p_dot = G^T (C^T v - g + B tau) (MomentumEvaluator.rates)
        force = np.dot(velocity, pin.computeCoriolisMatrix(model, data, q, velocity))
        if not self.gravity_pairing_vanishes:
            force -= pin.computeGeneralizedGravity(model, data, q)
        p1_dot, p2_dot = np.dot(self.G_T, force).tolist()
        (b11, b12), (b21, b22) = self.G_T_B
        left, right = self.wheel_v
        forward, lateral, wheel_left, wheel_right = v[V_FORWARD], v[V_LATERAL], v[left], v[right]
        out = [
            c * forward - s * lateral,
            s * forward + c * lateral,
            v[V_YAW],
            v[V_PITCH],
            wheel_left,
            wheel_right,
            alpha_ddot,
            v_dot,
            theta_ddot,
            tau_left * wheel_left + tau_right * wheel_right,  # compute_motor_power
            p1_dot + (b11 * tau_left + b12 * tau_right),
            p2_dot + (b21 * tau_left + b22 * tau_right),
        ]
        if not math.isfinite(sum(out)):
            raise SimulationError(
                f"the dynamics became non-finite at t = {t:.6g} s (the integration blew up; "
                "try a smaller dt or tighter tolerances)"
            )
        return out


def rk4_step_floats(f: FloatField, t: float, s: list[float], h: float) -> list[float]:
    """One classical RK4 step of y = (s, quadratures) on lists of floats.

    The arithmetic of ``simulate._rk4_step`` element by element; the stages
    are evaluated at the system's states only (``f`` reads those), the
    quadratures get the same weighted sum of their rates.
    """
    half = 0.5 * h
    system = s[:SYSTEM_STATES]
    k1 = f(t, system)
    k2 = f(t + half, [a + half * b for a, b in zip(system, k1, strict=False)])
    k3 = f(t + half, [a + half * b for a, b in zip(system, k2, strict=False)])
    k4 = f(t + h, [a + h * b for a, b in zip(system, k3, strict=False)])
    sixth = h / 6.0
    return [a + sixth * (b1 + 2.0 * b2 + 2.0 * b3 + b4) for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4, strict=True)]


__all__ = ["FloatClosedLoop", "rk4_step_floats"]
