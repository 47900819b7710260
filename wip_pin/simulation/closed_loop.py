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
from collections.abc import Callable, Sequence

from wip_pin.engine.model import WipModel
from wip_pin.exceptions import SimulationError
from wip_pin.simulation.control import Controller
from wip_pin.simulation.invariants import MomentumEvaluator
from wip_pin.simulation.system import PinocchioMotion, ReducedSystem

#: Number of quadrature states appended to the system's state: W, int p1_dot, int p2_dot.
QUADRATURE_STATES = 3


class ClosedLoop:
    """dy/dt of ``system`` under ``controller`` with the quadratures (see the module docstring).

    Calling the object evaluates the field; :attr:`field` is the same function without the
    object around it (the integrators take it: it runs 40,000 times in a 10 s run at 1 kHz).

    Args:
        wip: The robot (the true plant: its momenta and motor power).
        system: The right-hand side.
        controller: The torque law.

    Attributes:
        size: Length of the system's state (y has ``size + 3`` entries).
        field: f(t, state) -> dy/dt, see :meth:`__call__`.
    """

    def __init__(self, wip: WipModel, system: ReducedSystem, controller: Controller):
        self.system = system
        self.controller = controller
        self.size = len(system.state_names)
        self._count = [0]
        self.field = self._bind_field(wip)

    @property
    def evaluations(self) -> int:
        """Number of evaluations so far."""
        return self._count[0]

    def __call__(self, t: float, state: Sequence[float]) -> list[float]:
        """dy/dt (size + 3 floats) at time t [s] and the system's state (size floats).

        The quadratures do not feed back, so the integrators pass the
        system's states only.

        Raises:
            SimulationError: When the derivative is not finite.
        """
        return self.field(t, state)

    def _bind_field(self, wip: WipModel) -> Callable[[float, Sequence[float]], list[float]]:
        """The field as a closure over its parts (local names, no attribute look-ups per call)."""
        count = self._count
        torque = self.controller.torque
        body_state = self.system.body_state
        derivative = self.system.derivative
        momentum_rates = MomentumEvaluator(wip).float_rates
        motion = PinocchioMotion(wip)
        q, v, v_values = motion.q, motion.v, motion.v_values
        left, right = (int(i) for i in wip.layout.wheel_v)
        isfinite = math.isfinite

        def field(t: float, state: Sequence[float]) -> list[float]:
            """dy/dt at time t [s] and the system's state."""
            count[0] += 1
            alpha, alpha_dot, forward_velocity, yaw_rate = body_state(state)
            tau_left, tau_right = torque(t, alpha, alpha_dot, forward_velocity, yaw_rate)
            out = derivative(state, tau_left, tau_right, motion)
            p1_dot, p2_dot = momentum_rates(q, v, tau_left, tau_right)
            out += (tau_left * v_values[left] + tau_right * v_values[right], p1_dot, p2_dot)  # compute_motor_power
            if not isfinite(sum(out)):
                raise SimulationError(
                    f"the dynamics became non-finite at t = {t:.6g} s (the integration blew up; "
                    "try a smaller dt or tighter tolerances)"
                )
            return out

        return field


__all__ = ["QUADRATURE_STATES", "ClosedLoop"]
