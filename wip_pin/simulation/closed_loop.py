r"""The integrated field: a system under its controller, plus the invariants' quadratures.

For y = (s, W, I1, I2), with tau = controller.torque(t, alpha, alpha_dot,
v, theta_dot) at the system's :meth:`~wip_pin.simulation.system.ReducedSystem.body_state`:

* s_dot = system.derivative(s, tau), which also gives Pinocchio's q and v
  = S nu of the state;
* W_dot = P = tau_left phi_dot_left_rel + tau_right phi_dot_right_rel, the
  motor power (:func:`wip_pin.engine.dynamics.compute_motor_power`);
* I_dot = p_dot = G^T (C^T v - g + B tau), the momentum rates
  (:meth:`wip_pin.simulation.invariants.MomentumEvaluator.rates`).

The quadratures do not feed back: the field reads the system's states only.
Values are lists of Python floats (see :mod:`wip_pin.simulation.system`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from wip_pin.engine.model import WipModel
from wip_pin.exceptions import SimulationError
from wip_pin.simulation.control import Controller
from wip_pin.simulation.invariants import MomentumEvaluator
from wip_pin.simulation.system import PinocchioMotion, ReducedSystem

#: Number of quadrature states appended to the system's state: W, int p1_dot, int p2_dot.
QUADRATURE_STATES = 3


class ClosedLoop:
    """dy/dt of ``system`` under ``controller`` with the quadratures (see the module docstring).

    Args:
        wip: The robot (the true plant: its momenta and motor power).
        system: The right-hand side.
        controller: The torque law.

    Attributes:
        size: Length of the system's state (y has ``size + 3`` entries).
        evaluations: Number of evaluations so far.
    """

    def __init__(self, wip: WipModel, system: ReducedSystem, controller: Controller):
        self.system = system
        self.controller = controller
        self.size = len(system.state_names)
        self.evaluations = 0
        motion = PinocchioMotion(wip)
        # bound once: the field runs 40,000 times in a 10 s run at 1 kHz
        self._torque = controller.torque
        self._body_state = system.body_state
        self._derivative = system.derivative
        self._momentum_rates = MomentumEvaluator(wip).float_rates
        self._motion, self._q, self._v, self._v_values = motion, motion.q, motion.v, motion.v_values
        self._wheel_v = tuple(int(i) for i in wip.layout.wheel_v)

    def __call__(self, t: float, state: Sequence[float]) -> list[float]:
        """dy/dt (size + 3 floats) at time t [s] and the system's state (size floats).

        The quadratures do not feed back, so the integrators pass the
        system's states only.

        Raises:
            SimulationError: When the derivative is not finite.
        """
        self.evaluations += 1
        tau_left, tau_right = self._torque(t, *self._body_state(state))
        out = self._derivative(state, tau_left, tau_right, self._motion)
        p1_dot, p2_dot = self._momentum_rates(self._q, self._v, tau_left, tau_right)
        v = self._v_values
        left, right = self._wheel_v
        out.append(tau_left * v[left] + tau_right * v[right])  # compute_motor_power
        out.append(p1_dot)
        out.append(p2_dot)
        if not math.isfinite(sum(out)):
            raise SimulationError(
                f"the dynamics became non-finite at t = {t:.6g} s (the integration blew up; "
                "try a smaller dt or tighter tolerances)"
            )
        return out


__all__ = ["QUADRATURE_STATES", "ClosedLoop"]
