r"""What the simulator integrates: the :class:`ReducedSystem` protocol and the Pinocchio system.

The Pinocchio system's state is a plain vector in R^9 (:data:`STATE_NAMES`)::

    s = (x, y, theta, alpha, phi_left, phi_right, alpha_dot, v, theta_dot)

with theta and the wheel angles (relative to the body) as unwrapped real
numbers. Its derivative is the reconstruction plus the reduced dynamics::

    x_dot = v cos(theta) - v_lat sin(theta),  y_dot = v sin(theta) + v_lat cos(theta),
    (theta_dot, alpha_dot, phi_dot_rel) = rows of S nu,       nu_dot = f(q, nu, tau),

with v = S nu the Pinocchio velocity (v_lat = 0 on the constraint) and f
the engine's :class:`wip_pin.engine.dynamics.ReducedDynamics`. Pinocchio's q
is built from s with exact cos/sin at every evaluation: no angle is ever
written into a cos/sin slot and the configuration stays on its manifold, so
a classical RK4 on s keeps its fourth order.

States are lists of Python floats: the closed loop evaluates the field
40,000 times in a 10 s run at 1 kHz, on 9- to 12-vectors, where one numpy
call costs more than its arithmetic.
"""

from __future__ import annotations

import array
import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from wip_pin.engine.coordinates import V_FORWARD, V_LATERAL, V_PITCH, V_YAW, build_configurations
from wip_pin.engine.dynamics import ReducedDynamics
from wip_pin.engine.model import WipModel

#: Names of the Pinocchio system's state, in order.
STATE_NAMES = ("x", "y", "theta", "alpha", "phi_left", "phi_right", "alpha_dot", "forward_velocity", "yaw_rate")
S_X, S_Y, S_THETA, S_ALPHA, S_PHI_LEFT, S_PHI_RIGHT, S_ALPHA_DOT, S_V, S_YAW_RATE = range(9)


@dataclass(frozen=True)
class InitialState:
    """Where a run starts, in the paper's coordinates (wheel angles relative to the body).

    Attributes:
        x: Axle midpoint x [m].
        y: Axle midpoint y [m].
        theta: Heading [rad].
        alpha: Pitch [rad], > 0 tilts the COM forward.
        phi_left: Left wheel angle relative to the body [rad].
        phi_right: Right wheel angle relative to the body [rad].
        alpha_dot: Pitch rate [rad/s].
        forward_velocity: v [m/s].
        yaw_rate: theta_dot [rad/s].
    """

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    alpha: float = 0.0
    phi_left: float = 0.0
    phi_right: float = 0.0
    alpha_dot: float = 0.0
    forward_velocity: float = 0.0
    yaw_rate: float = 0.0

    def check(self, wip: WipModel) -> None:
        """Raise :class:`StateError` unless every value is finite and the body clears the ground."""
        wip.check_state(**dataclasses.asdict(self))

    def to_dict(self) -> dict[str, float]:
        """The fields as floats."""
        return {k: float(v) for k, v in dataclasses.asdict(self).items()}


class PinocchioMotion:
    r"""Pinocchio's q (nq,) and v = S nu (nv,) of one state: an out-parameter the caller owns.

    A system's :meth:`ReducedSystem.derivative` writes the configuration and
    velocity of the state it was given here; the closed loop reads them for
    the quadratures (motor power, momentum rates). :attr:`q` and :attr:`v`
    are numpy views of ``array.array`` buffers, so floats go in item by
    item without an array built per call.

    Args:
        wip: The robot (its coordinate layout and the basis S of D in the
            body basis, constant in Pinocchio's velocity coordinates).
    """

    def __init__(self, wip: WipModel):
        self.layout = wip.layout
        q_values = array.array("d", wip.configuration().tolist())
        #: Velocity S nu (nv,) of the last state written [m/s, rad/s], items as Python floats.
        self.v_values = array.array("d", bytes(8 * wip.model.nv))
        #: Configuration (nq,) of the last state written.
        self.q = np.frombuffer(q_values)
        #: :attr:`v_values` as a numpy array (the same memory).
        self.v = np.frombuffer(self.v_values)
        self.write = self._bind_write(wip, q_values)

    #: write(x, y, theta, alpha, phi_left, phi_right, alpha_dot, forward_velocity, yaw_rate) ->
    #: (cos theta, sin theta, v as a list of floats): writes q and v for these coordinates [m, rad]
    #: and body velocities [rad/s, m/s, rad/s].
    write: Callable[[float, float, float, float, float, float, float, float, float], tuple[float, float, list[float]]]

    def _bind_write(
        self, wip: WipModel, q_values: array.array
    ) -> Callable[[float, float, float, float, float, float, float, float, float], tuple[float, float, list[float]]]:
        """:attr:`write` as a closure over the buffers (local names: it runs at every field evaluation)."""
        (left, left_size), (right, right_size) = zip(wip.layout.wheel_q, wip.layout.wheel_nq, strict=True)
        left_angle, right_angle = left_size == 1, right_size == 1  # else (cos, sin)
        nu_values = array.array("d", bytes(8 * 3))
        nu = np.frombuffer(nu_values)
        S_dot, v, v_values = wip.reduced_dynamics.S.dot, self.v, self.v_values
        cos, sin = math.cos, math.sin

        def write(
            x: float,
            y: float,
            theta: float,
            alpha: float,
            phi_left: float,
            phi_right: float,
            alpha_dot: float,
            forward_velocity: float,
            yaw_rate: float,
        ) -> tuple[float, float, list[float]]:
            """Write q and v of this state; (cos theta, sin theta, v as a list of floats)."""
            q_values[0] = x
            q_values[1] = y
            q_values[2] = c = cos(theta)
            q_values[3] = s = sin(theta)
            q_values[4] = alpha
            if left_angle:
                q_values[left] = phi_left
            else:
                q_values[left] = cos(phi_left)
                q_values[left + 1] = sin(phi_left)
            if right_angle:
                q_values[right] = phi_right
            else:
                q_values[right] = cos(phi_right)
                q_values[right + 1] = sin(phi_right)
            nu_values[0] = alpha_dot
            nu_values[1] = forward_velocity
            nu_values[2] = yaw_rate
            S_dot(nu, out=v)  # the evaluator's v = S nu, to the last bit
            return c, s, v_values.tolist()

        return write


class ReducedSystem(Protocol):
    """A right-hand side the simulator can integrate (the plug-in boundary).

    The Pinocchio system (:class:`PinocchioReducedSystem`) and the paper's
    corrected Case II equations
    (:class:`wip_pin.simulation.second_model.CorrectedCase2System`) both
    provide these members; so can any other model of the same robot.
    States are sequences of floats whose first six entries are (x, y,
    theta, alpha, phi_left, phi_right) with wheel angles relative to the body.
    """

    name: str

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the state's entries, in order."""
        ...

    def initial_state(self, initial: InitialState) -> list[float]:
        """The integrated state at the start of the run."""
        ...

    def body_state(self, state: Sequence[float]) -> tuple[float, float, float, float]:
        """(alpha [rad], alpha_dot [rad/s], v [m/s], theta_dot [rad/s]): the controller's input."""
        ...

    def derivative(
        self, state: Sequence[float], tau_left: float, tau_right: float, motion: PinocchioMotion
    ) -> list[float]:
        """D state / dt at motor torques [N m]; writes the state's q and v into ``motion``."""
        ...


class PinocchioReducedSystem:
    """The engine's reduced dynamics with the reconstruction of x, y, theta and the wheel angles.

    State :data:`STATE_NAMES`. The evaluator is the robot's own
    (:attr:`WipModel.reduced_dynamics`, built once per robot).

    Args:
        wip: The loaded model.
    """

    name = "pinocchio"
    state_names = STATE_NAMES

    def __init__(self, wip: WipModel):
        self.wip = wip
        self.dynamics: ReducedDynamics = wip.reduced_dynamics
        self._accelerations = self.dynamics.velocity_accelerations
        self._wheel_v = tuple(int(i) for i in wip.layout.wheel_v)

    def initial_state(self, initial: InitialState) -> list[float]:
        """s0 from the initial state."""
        return [float(getattr(initial, name)) for name in STATE_NAMES]

    def body_state(self, state: Sequence[float]) -> tuple[float, float, float, float]:
        """(alpha, alpha_dot, v, theta_dot): entries of the state."""
        return (state[S_ALPHA], state[S_ALPHA_DOT], state[S_V], state[S_YAW_RATE])

    def derivative(
        self, state: Sequence[float], tau_left: float, tau_right: float, motion: PinocchioMotion
    ) -> list[float]:
        """(reconstruction, nu_dot): see the module docstring."""
        x, y, theta, alpha, phi_left, phi_right, alpha_dot, forward_velocity, yaw_rate = state
        c, s, v = motion.write(x, y, theta, alpha, phi_left, phi_right, alpha_dot, forward_velocity, yaw_rate)
        alpha_ddot, v_dot, theta_ddot = self._accelerations(motion.q, motion.v, tau_left, tau_right)
        forward = v[V_FORWARD]
        lateral = v[V_LATERAL]
        left, right = self._wheel_v
        return [
            c * forward - s * lateral,
            s * forward + c * lateral,
            v[V_YAW],
            v[V_PITCH],
            v[left],
            v[right],
            alpha_ddot,
            v_dot,
            theta_ddot,
        ]

    def configurations(self, states: np.ndarray) -> np.ndarray:
        """Pinocchio q of every state (N, 9) -> (N, nq)."""
        states = np.asarray(states, dtype=float).reshape(-1, len(STATE_NAMES))
        return build_configurations(self.wip.layout, states[:, :S_ALPHA_DOT])


__all__ = ["STATE_NAMES", "InitialState", "PinocchioMotion", "PinocchioReducedSystem", "ReducedSystem"]
