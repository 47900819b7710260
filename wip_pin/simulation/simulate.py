r"""Simulation of the rolling WIP: reduced dynamics plus reconstruction of the configuration.

The integrated state is a plain vector in R^9 (:data:`STATE_NAMES`)::

    s = (x, y, theta, alpha, phi_left, phi_right, alpha_dot, v, theta_dot)

with theta and the wheel angles (relative to the body) as unwrapped real
numbers. Its derivative is the reconstruction plus the reduced dynamics::

    x_dot = v cos(theta) - v_lat sin(theta),  y_dot = v sin(theta) + v_lat cos(theta),
    (theta_dot, alpha_dot, phi_dot_rel) = rows of S nu,       nu_dot = f(q, nu, tau),

with v = S nu the Pinocchio velocity (v_lat = 0 on the constraint) and f
the Pinocchio projected dynamics ``wip.reduced_dynamics.accelerations``.
Pinocchio's q is built from s with exact cos/sin at every evaluation: no
angle is ever written into a cos/sin slot and the configuration stays on
its manifold, so a classical RK4 on s keeps its fourth order.

Integrators: ``rk4`` (fixed step dt, a sample at every step) and
``adaptive`` (``scipy.integrate.solve_ivp`` with DOP853 and rtol/atol,
sampled every dt by its dense output). The ground ends a run: the event
``ground_clearance(alpha) = 0`` (a solve_ivp terminal event; for RK4 a sign
change over a step is bracketed and bisected) stops it with the trajectory
up to the contact kept and ``metadata["events"]`` saying what happened. A
non-finite state raises :class:`SimulationError` instead of reaching a
trajectory.

The right-hand side is a plug-in (:class:`ReducedSystem`): the Pinocchio
system here, and later the paper's corrected Case II system (state alpha,
alpha_dot, p1, p2 plus reconstruction) for an independent integration.
"""

from __future__ import annotations

import array
import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pinocchio as pin
import scipy.integrate

from wip_pin.engine.coordinates import (
    Q_ALPHA,
    Q_COS_THETA,
    Q_SIN_THETA,
    Q_X,
    Q_Y,
    V_FORWARD,
    V_LATERAL,
    V_PITCH,
    V_YAW,
    CoordinateLayout,
)
from wip_pin.engine.dynamics import CLEAR_TILT_MARGIN
from wip_pin.engine.model import WipModel
from wip_pin.exceptions import ChoiceError, SimulationError, StateError
from wip_pin.simulation.control import Controller, ZeroTorque, sample_torques
from wip_pin.simulation.float_loop import FloatClosedLoop, FloatField, rk4_step_floats
from wip_pin.simulation.invariants import MomentumEvaluator, RunQuadratures, compute_run_invariants
from wip_pin.simulation.trajectory import Trajectory

#: Integrators understood by :class:`SimulationOptions`.
INTEGRATORS = ("rk4", "adaptive")
#: The solve_ivp method of the adaptive integrator: an explicit 8th-order
#: Runge-Kutta with a 7th-order dense output, good down to rtol ~ 1e-13.
ADAPTIVE_METHOD = "DOP853"

#: Default step of RK4, and sample interval of the adaptive integrator [s].
DEFAULT_DT = 2e-3
#: Default relative and absolute tolerances of the adaptive integrator [-].
DEFAULT_RTOL = 1e-9
DEFAULT_ATOL = 1e-10

#: Largest number of samples of one run: 1e6 samples of 9 states is 72 MB
#: and a few minutes of post-processing; beyond that the run is refused.
MAX_SAMPLES = 1_000_000

#: Width of the final bracket of the RK4 ground-contact bisection [s]: the
#: contact time is found to far below any step, so the last sample's
#: clearance is ~ |alpha_dot| * 1e-12 m.
EVENT_TIME_TOLERANCE = 1e-12

#: Fraction of dt below which the last grid interval is merged into the
#: previous one instead of making a tiny last step [-].
GRID_MERGE_FRACTION = 1e-9

#: RHS evaluations between two progress updates of the adaptive integrator.
PROGRESS_EVERY = 256

#: Names of the integrated state, in order.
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


def _check_positive(name: str, value: Any, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise StateError(name, value, f"a number > 0 [{unit}]")
    if not (math.isfinite(float(value)) and float(value) > 0.0):
        raise StateError(name, value, f"a finite number > 0 [{unit}]")
    return float(value)


@dataclass(frozen=True)
class SimulationOptions:
    """How to integrate a run.

    Attributes:
        duration: Simulated time T [s], > 0.
        dt: RK4 step, or sample interval of the adaptive integrator [s], 0 < dt <= T.
        integrator: ``rk4`` or ``adaptive``.
        rtol: Relative tolerance of the adaptive integrator [-], > 0.
        atol: Absolute tolerance of the adaptive integrator, > 0.
    """

    duration: float
    dt: float = DEFAULT_DT
    integrator: str = "rk4"
    rtol: float = DEFAULT_RTOL
    atol: float = DEFAULT_ATOL

    def __post_init__(self) -> None:
        duration = _check_positive("duration", self.duration, "s")
        dt = _check_positive("dt", self.dt, "s")
        if dt > duration:
            raise StateError("dt", dt, f"a step <= duration = {duration:g} s")
        if duration / dt > MAX_SAMPLES:
            raise StateError("dt", dt, f"a step >= duration / {MAX_SAMPLES} = {duration / MAX_SAMPLES:g} s")
        if self.integrator not in INTEGRATORS:
            raise ChoiceError("integrator", self.integrator, INTEGRATORS)
        _check_positive("rtol", self.rtol, "-")
        _check_positive("atol", self.atol, "state units")

    def to_dict(self) -> dict[str, Any]:
        """The options, plus the adaptive method's name."""
        out = dataclasses.asdict(self)
        if self.integrator == "adaptive":
            out["method"] = ADAPTIVE_METHOD
        return out


class ReducedSystem(Protocol):
    """A right-hand side the simulator can integrate (the plug-in boundary).

    A second implementation (the paper's corrected Case II equations, state
    (alpha, alpha_dot, p1, p2) plus reconstruction) only has to provide
    these five members to be integrated, sampled and checked like the
    Pinocchio one.
    """

    name: str

    def initial_state(self, initial: InitialState) -> np.ndarray:
        """The integrated state at the start of the run."""
        ...

    def derivative(self, state: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """D state / dt at torques tau (tau_left, tau_right) [N m]."""
        ...

    def pitch(self, state: np.ndarray) -> float:
        """Alpha [rad]."""
        ...

    def reduced_velocity(self, state: np.ndarray) -> np.ndarray:
        """Nu = (alpha_dot [rad/s], v [m/s], theta_dot [rad/s]), a fresh array."""
        ...

    def configuration(self, state: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Pinocchio q (nq,), written into ``out`` when given, else a fresh array."""
        ...


class PinocchioReducedSystem:
    """The Pinocchio reduced dynamics with the reconstruction of x, y, theta and the wheel angles.

    State :data:`STATE_NAMES`. One configuration buffer is reused by every
    evaluation; the model's ``reduced_dynamics`` evaluator (its Pinocchio
    data, S) is built once. The reconstruction reads the velocity S nu that
    the evaluator computed for the dynamics.

    Args:
        wip: The loaded model.
    """

    name = "pinocchio"

    def __init__(self, wip: WipModel):
        self.wip = wip
        self.dynamics = wip.reduced_dynamics
        self._wheel_slots = tuple(zip(wip.layout.wheel_q, wip.layout.wheel_nq, strict=True))
        self._wheel_v = tuple(int(i) for i in wip.layout.wheel_v)
        # q is a numpy view of an array.array: :meth:`fill_values` writes its
        # floats straight into Pinocchio's input, without a list-to-array copy
        self._values = array.array("d", wip.configuration().tolist())
        #: Configuration of the last state passed to :meth:`derivative` (a reused buffer).
        self.q = np.frombuffer(self._values)

    def initial_state(self, initial: InitialState) -> np.ndarray:
        """s0 from the initial state."""
        return np.array([getattr(initial, name) for name in STATE_NAMES], dtype=float)

    def fill_configuration(self, q: np.ndarray, state: np.ndarray) -> np.ndarray:
        """Write Pinocchio's q for ``state`` into ``q`` (exact cos/sin) and return it."""
        self.fill_values(q, *state[:S_ALPHA_DOT].tolist())
        return q

    def fill_values(
        self, q: np.ndarray, x: float, y: float, theta: float, alpha: float, phi_left: float, phi_right: float
    ) -> tuple[float, float]:
        """Write Pinocchio's q for these coordinates [m, rad] into ``q``; return (cos theta, sin theta).

        Written into :attr:`q` in any case (and copied to ``q`` if it is another array).
        """
        values = self._values
        values[0] = x
        values[1] = y
        values[2] = c = math.cos(theta)
        values[3] = s = math.sin(theta)
        values[4] = alpha
        (left, left_size), (right, right_size) = self._wheel_slots
        if left_size == 2:
            values[left] = math.cos(phi_left)
            values[left + 1] = math.sin(phi_left)
        else:
            values[left] = phi_left
        if right_size == 2:
            values[right] = math.cos(phi_right)
            values[right + 1] = math.sin(phi_right)
        else:
            values[right] = phi_right
        if q is not self.q:
            q[:] = self.q
        return c, s

    def derivative(self, state: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """(reconstruction, nu_dot): see the module docstring.

        Leaves the configuration of ``state`` in :attr:`q` and its velocity
        S nu in ``self.dynamics.velocity`` (reused buffers).
        """
        c, s = self.fill_values(self.q, *state[:S_ALPHA_DOT].tolist())
        dynamics = self.dynamics
        nu_dot = dynamics.accelerations(self.q, state[S_ALPHA_DOT:], tau)
        v = dynamics.velocity.tolist()
        forward, lateral, yaw, pitch = v[V_FORWARD], v[V_LATERAL], v[V_YAW], v[V_PITCH]
        left, right = self._wheel_v
        out = np.empty(9)
        out[:S_ALPHA_DOT] = (c * forward - s * lateral, s * forward + c * lateral, yaw, pitch, v[left], v[right])
        out[S_ALPHA_DOT:] = nu_dot
        return out

    def configurations(self, states: np.ndarray) -> np.ndarray:
        """Pinocchio q of every state (N, 9) -> (N, nq), vectorised (:meth:`fill_values` row by row)."""
        states = np.asarray(states, dtype=float)
        q = np.empty((states.shape[0], self.wip.model.nq))
        q[:, Q_X], q[:, Q_Y] = states[:, S_X], states[:, S_Y]
        q[:, Q_COS_THETA], q[:, Q_SIN_THETA] = np.cos(states[:, S_THETA]), np.sin(states[:, S_THETA])
        q[:, Q_ALPHA] = states[:, S_ALPHA]
        for (index, size), column in zip(self._wheel_slots, (S_PHI_LEFT, S_PHI_RIGHT), strict=True):
            if size == 2:
                q[:, index], q[:, index + 1] = np.cos(states[:, column]), np.sin(states[:, column])
            else:
                q[:, index] = states[:, column]
        return q

    def pitch(self, state: np.ndarray) -> float:
        """Alpha [rad]."""
        return float(state[S_ALPHA])

    def reduced_velocity(self, state: np.ndarray) -> np.ndarray:
        """Nu (3,), a copy."""
        return np.array(state[S_ALPHA_DOT:], dtype=float)

    def configuration(self, state: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Pinocchio q (nq,), written into ``out`` when given, else a fresh array."""
        return self.fill_configuration(np.zeros(self.wip.model.nq) if out is None else out, state)


@dataclass(frozen=True)
class GroundContact:
    """The body reached the ground: where the run stopped."""

    time: float
    alpha: float

    def to_dict(self) -> dict[str, Any]:
        """The event as metadata, with a sentence for people."""
        return {
            "kind": "ground_contact",
            "time": self.time,
            "alpha": self.alpha,
            "message": (
                f"the body reached the ground at t = {self.time:.4g} s (alpha = {self.alpha:.4g} rad); "
                "the run stops there"
            ),
        }


def build_time_grid(duration: float, dt: float) -> np.ndarray:
    """0, dt, 2 dt, ..., ending exactly at duration (a shorter last step if dt does not divide it)."""
    steps = int(math.floor(duration / dt))
    times = dt * np.arange(steps + 1, dtype=float)
    if duration - times[-1] > GRID_MERGE_FRACTION * dt:
        times = np.append(times, duration)
    else:
        times[-1] = duration
    return times


RightHandSide = Callable[[float, np.ndarray], np.ndarray]


#: Number of quadrature states appended to the system's state: W, int p1_dot, int p2_dot.
QUADRATURE_STATES = 3


class ClosedLoop:
    r"""The integrated field: the system under its controller, plus the invariants' quadratures.

    For y = (s, W, I1, I2), with tau = controller.torque(t, alpha, nu):
    s_dot = system.derivative(s, tau), W_dot = P (motor power), I_dot =
    p_dot (:meth:`MomentumEvaluator.rates`). A non-finite derivative
    raises :class:`SimulationError`. For the Pinocchio system of the same
    robot the field is evaluated by :attr:`float_field`, the same
    quantities on Python floats (tests compare it with the general path,
    which setting ``float_field = None`` selects).

    Args:
        wip: The robot.
        system: The right-hand side.
        controller: The torque law.
        size: Length of the system's state.
    """

    def __init__(self, wip: WipModel, system: ReducedSystem, controller: Controller, size: int):
        self.system = system
        self.controller = controller
        self.size = size
        self._evaluations = 0
        self.S = wip.reduced_dynamics.S
        self.momentum = MomentumEvaluator(wip)
        self.wip = wip
        self._q = wip.configuration()
        self._wheel_v = tuple(int(i) for i in wip.layout.wheel_v)
        #: The field on Python floats for the Pinocchio system of this robot
        #: (:mod:`wip_pin.simulation.float_loop`): RK4's hot loop, and what this call
        #: evaluates; None for other systems.
        self.float_field = (
            FloatClosedLoop(wip, system, controller, self.momentum)
            if isinstance(system, PinocchioReducedSystem) and system.wip is wip
            else None
        )

    @property
    def evaluations(self) -> int:
        """Evaluations of the field so far, through either interface."""
        return self._evaluations + (self.float_field.evaluations if self.float_field is not None else 0)

    def __call__(self, t: float, y: np.ndarray) -> np.ndarray:
        """dy/dt at (t, y)."""
        if self.float_field is not None:
            return np.array(self.float_field(t, y[: self.size].tolist()))
        self._evaluations += 1
        system = self.system
        n = self.size
        state = y[:n]
        nu = system.reduced_velocity(state)
        tau = self.controller.torque(t, system.pitch(state), nu)
        out = np.empty(n + QUADRATURE_STATES)
        out[:n] = system.derivative(state, tau)
        q, v = system.configuration(state, self._q), self.S @ nu
        left, right = self._wheel_v
        out[n] = float(tau[0] * v[left] + tau[1] * v[right])  # compute_motor_power
        out[n + 1 :] = self.momentum.rates(q, v, tau)
        if not math.isfinite(float(np.add.reduce(out))):
            raise SimulationError(
                f"the dynamics became non-finite at t = {t:.6g} s (the integration blew up; "
                "try a smaller dt or tighter tolerances)"
            )
        return out


def _rk4_step(f: RightHandSide, t: float, s: np.ndarray, h: float) -> np.ndarray:
    k1 = f(t, s)
    k2 = f(t + 0.5 * h, s + (0.5 * h) * k1)
    k3 = f(t + 0.5 * h, s + (0.5 * h) * k2)
    k4 = f(t + h, s + h * k3)
    return s + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def integrate_rk4(
    f: RightHandSide,
    clearance: Callable[[np.ndarray], float],
    s0: np.ndarray,
    times: np.ndarray,
    progress: Callable[[float], None] | None = None,
    clear_pitch: tuple[float, float] | None = None,
) -> tuple[np.ndarray, np.ndarray, GroundContact | None]:
    """Classical RK4 on the grid ``times``, stopping at the first ground contact.

    When ``f`` has a ``float_field`` (:class:`ClosedLoop` of the Pinocchio
    system) and ``clear_pitch`` is given, the steps run on Python floats
    (:mod:`wip_pin.simulation.float_loop`); ``clear_pitch`` = (lo, hi) is a pitch
    interval inside which the body is known to clear the ground, outside it
    ``clearance`` decides.

    Returns:
        (times (M,), states (M, n), the contact or None).
    """
    times = np.array(times, dtype=float)
    n = times.shape[0]
    report_every = max(1, (n - 1) // 200)
    float_field = getattr(f, "float_field", None)
    if float_field is not None and clear_pitch is not None:
        return _integrate_rk4_floats(f, float_field, clearance, clear_pitch, s0, times, progress, report_every)
    states = np.empty((n, s0.shape[0]))
    states[0] = s0
    for k in range(n - 1):
        t = float(times[k])
        h = float(times[k + 1]) - t
        s_next = _rk4_step(f, t, states[k], h)
        if not math.isfinite(float(s_next.sum())):
            raise SimulationError(f"the state became non-finite at t = {t + h:.6g} s (RK4 blew up: try a smaller dt)")
        if clearance(s_next) < 0.0:
            h_hit, s_hit = _bisect_contact(f, clearance, t, states[k], h)
            times[k + 1] = t + h_hit
            states[k + 1] = s_hit
            contact = GroundContact(float(times[k + 1]), float(s_hit[S_ALPHA]))
            return times[: k + 2], states[: k + 2], contact
        states[k + 1] = s_next
        if progress is not None and k % report_every == 0:
            progress(t + h)
    return times, states, None


def _integrate_rk4_floats(
    f: RightHandSide,
    float_field: FloatField,
    clearance: Callable[[np.ndarray], float],
    clear_pitch: tuple[float, float],
    s0: np.ndarray,
    times: np.ndarray,
    progress: Callable[[float], None] | None,
    report_every: int,
) -> tuple[np.ndarray, np.ndarray, GroundContact | None]:
    """:func:`integrate_rk4` on lists of floats; a ground contact is bisected with the array field ``f``."""
    grid = times.tolist()
    n = len(grid)
    lo, hi = clear_pitch
    s = s0.tolist()
    rows = [s]
    for k in range(n - 1):
        t = grid[k]
        h = grid[k + 1] - t
        s_next = rk4_step_floats(float_field, t, s, h)
        if not math.isfinite(sum(s_next)):
            raise SimulationError(f"the state became non-finite at t = {t + h:.6g} s (RK4 blew up: try a smaller dt)")
        alpha = s_next[S_ALPHA]
        if not lo < alpha < hi and clearance(np.array(s_next)) < 0.0:
            h_hit, s_hit = _bisect_contact(f, clearance, t, np.array(s), h)
            times = times[: k + 2].copy()
            times[k + 1] = t + h_hit
            states = np.array(rows + [s_hit.tolist()])
            return times, states, GroundContact(float(times[k + 1]), float(s_hit[S_ALPHA]))
        rows.append(s_next)
        s = s_next
        if progress is not None and k % report_every == 0:
            progress(t + h)
    return times, np.array(rows), None


def _bisect_contact(
    f: RightHandSide, clearance: Callable[[np.ndarray], float], t: float, s: np.ndarray, h: float
) -> tuple[float, np.ndarray]:
    """Sub-step in (0, h] at which one RK4 step from (t, s) reaches clearance 0 (from below)."""
    lo, hi = 0.0, h
    s_hi = _rk4_step(f, t, s, hi)
    while hi - lo > EVENT_TIME_TOLERANCE:
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        s_mid = _rk4_step(f, t, s, mid)
        if clearance(s_mid) < 0.0:
            hi, s_hi = mid, s_mid
        else:
            lo = mid
    return hi, s_hi


def integrate_adaptive(
    f: RightHandSide,
    clearance: Callable[[np.ndarray], float],
    s0: np.ndarray,
    times: np.ndarray,
    rtol: float,
    atol: float,
    progress: Callable[[float], None] | None = None,
) -> tuple[np.ndarray, np.ndarray, GroundContact | None]:
    """solve_ivp (DOP853) sampled at ``times``, with the ground as a terminal event.

    Raises:
        SimulationError: When solve_ivp fails (step size underflow...).
    """
    counter = [0]

    def rhs(t: float, s: np.ndarray) -> np.ndarray:
        if progress is not None:
            counter[0] += 1
            if counter[0] % PROGRESS_EVERY == 0:
                progress(t)
        return f(t, s)

    def ground(t: float, s: np.ndarray) -> float:
        return clearance(s)

    ground.terminal = True  # type: ignore[attr-defined]
    ground.direction = -1.0  # type: ignore[attr-defined]
    solution = scipy.integrate.solve_ivp(
        rhs,
        (float(times[0]), float(times[-1])),
        s0,
        method=ADAPTIVE_METHOD,
        t_eval=times,
        rtol=rtol,
        atol=atol,
        events=ground,
    )
    if solution.status == -1:
        raise SimulationError(f"the adaptive integrator failed: {solution.message}")
    out_times = np.array(solution.t, dtype=float)
    states = np.array(solution.y.T, dtype=float)
    contact = None
    if solution.status == 1 and len(solution.t_events[0]):
        t_hit = float(solution.t_events[0][0])
        s_hit = np.array(solution.y_events[0][0], dtype=float)
        if out_times.size and t_hit - out_times[-1] <= GRID_MERGE_FRACTION * max(abs(t_hit), 1.0):
            out_times, states = out_times[:-1], states[:-1]
        out_times = np.append(out_times, t_hit)
        states = np.vstack([states, s_hit])
        contact = GroundContact(t_hit, float(s_hit[S_ALPHA]))
    if not np.all(np.isfinite(states)):
        raise SimulationError("the adaptive integrator returned non-finite states")
    return out_times, states, contact


def paper_configurations(layout: CoordinateLayout, q: np.ndarray) -> np.ndarray:
    """:func:`wip_pin.engine.coordinates.paper_configuration` (relative wheel angles) of every row of q (N, nq).

    The same ``math`` functions on the same floats, mapped over the columns
    (numpy's vectorised arctan2 differs from ``math.atan2`` in the last bit
    for some inputs), so every value equals ``paper_configuration``'s to the
    last bit.
    """
    atan2, sin, cos = math.atan2, math.sin, math.cos
    q = np.asarray(q, dtype=float).reshape(-1, layout.nq)
    columns = q.T.tolist()
    out = np.empty((q.shape[0], 6))
    out[:, 0], out[:, 1], out[:, 3] = q[:, Q_X], q[:, Q_Y], q[:, Q_ALPHA]
    out[:, 2] = list(map(atan2, columns[Q_SIN_THETA], columns[Q_COS_THETA]))
    for k, (index, size) in enumerate(zip(layout.wheel_q, layout.wheel_nq, strict=True)):
        relative = list(map(atan2, columns[index + 1], columns[index])) if size == 2 else columns[index]
        out[:, 4 + k] = list(map(atan2, map(sin, relative), map(cos, relative)))
    return out


def compute_samples(
    wip: WipModel,
    system: ReducedSystem,
    controller: Controller,
    times: np.ndarray,
    states: np.ndarray,
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The trajectory arrays at every sample: q, q_paper, nu, tau, energy, momenta, contact residual.

    Per sample, Pinocchio gives M (``crba``: the kinetic energy v^T M v / 2
    and the momenta G^T M v) and one forward kinematics pass (q, v) for the
    potential energy and the wheel frames' velocities; the contact-point
    velocity v_centre + omega x (-r z) of each wheel follows from those,
    independently of the basis S the run was integrated in. Everything else
    is vectorised over samples.

    Returns:
        (the arrays by trajectory field name, the mass matrices M (N, nv, nv)).
    """
    n = times.shape[0]
    model, data = wip.model, wip.data
    S = wip.reduced_dynamics.S
    momentum = MomentumEvaluator(wip)
    if isinstance(system, PinocchioReducedSystem):
        q = system.configurations(states)
        nu = np.array(states[:, S_ALPHA_DOT : S_YAW_RATE + 1], dtype=float)
    else:
        q = np.empty((n, model.nq))
        nu = np.empty((n, 3))
        for k in range(n):
            system.configuration(states[k], q[k])
            nu[k] = system.reduced_velocity(states[k])
    tau = sample_torques(controller, times, np.array([system.pitch(state) for state in states]), nu)
    v = nu @ S.T
    M = np.empty((n, model.nv, model.nv))
    potential = np.empty(n)
    wheels = np.empty((n, 2, 6))  # each wheel frame's velocity (linear, angular), world-aligned
    left, right = wip.wheel_frames.left, wip.wheel_frames.right
    world = pin.LOCAL_WORLD_ALIGNED
    crba, forward_kinematics = pin.crba, pin.forwardKinematics
    potential_energy, frame_velocity = pin.computePotentialEnergy, pin.getFrameVelocity
    for k, (q_k, v_k) in enumerate(zip(q, v, strict=True)):
        M[k] = crba(model, data, q_k)
        forward_kinematics(model, data, q_k, v_k)
        potential[k] = potential_energy(model, data)
        wheels[k, 0] = frame_velocity(model, data, left, world).vector
        wheels[k, 1] = frame_velocity(model, data, right, world).vector
    offset = np.array([0.0, 0.0, -wip.wheel_radius])  # centre to contact point
    contact_velocities = wheels[:, :, :3] + np.cross(wheels[:, :, 3:], offset)
    Mv = np.einsum("nij,nj->ni", M, v)
    out = {
        "q": q,
        "q_paper": paper_configurations(wip.layout, q),
        "nu": nu,
        "tau": tau,
        "energy": 0.5 * np.einsum("ni,ni->n", v, Mv) + potential,
        "momenta": Mv @ momentum.G,
        "constraint_residual": np.max(np.linalg.norm(contact_velocities, axis=2), axis=1),
    }
    for name, values in out.items():
        if not np.all(np.isfinite(values)):
            raise SimulationError(f"non-finite '{name}' along the run")
    return out, M


def simulate(
    wip: WipModel,
    initial: InitialState,
    options: SimulationOptions,
    controller: Controller | None = None,
    system: ReducedSystem | None = None,
    progress: Callable[[float], None] | None = None,
    metadata: dict[str, Any] | None = None,
) -> Trajectory:
    """Integrate one run of the WIP and return it as a :class:`Trajectory` with its invariants.

    Args:
        wip: The robot (the true plant).
        initial: The initial state.
        options: Duration, step, integrator and tolerances.
        controller: Torque law; default zero torque.
        system: Right-hand side; default :class:`PinocchioReducedSystem`.
        progress: Called now and then with the simulated time reached [s].
        metadata: Extra facts to store (scenario name...).

    Returns:
        The trajectory, with ``metadata`` holding ``integrator``,
        ``controller``, ``initial_state``, ``events``, ``outcome``
        (``completed`` or ``ground_contact``) and ``invariants`` (see
        :func:`wip_pin.simulation.invariants.compute_run_invariants`).

    Raises:
        StateError: On an invalid initial state.
        SimulationError: When the integration blows up.
    """
    initial.check(wip)
    controller = controller if controller is not None else ZeroTorque()
    system = system if system is not None else PinocchioReducedSystem(wip)
    s0 = system.initial_state(initial)
    size = s0.shape[0]
    closed_loop = ClosedLoop(wip, system, controller, size)

    def clearance(y: np.ndarray) -> float:
        return wip.ground_clearance(system.pitch(y[:size]))

    y0 = np.concatenate([s0, np.zeros(QUADRATURE_STATES)])
    grid = build_time_grid(options.duration, options.dt)
    started = time.perf_counter()
    if options.integrator == "rk4":
        lo, hi = wip.clear_tilt_range()
        clear_pitch = (lo + CLEAR_TILT_MARGIN, hi - CLEAR_TILT_MARGIN)
        times, ys, contact = integrate_rk4(closed_loop, clearance, y0, grid, progress, clear_pitch)
    else:
        times, ys, contact = integrate_adaptive(closed_loop, clearance, y0, grid, options.rtol, options.atol, progress)
    states = ys[:, :size]
    quadratures = RunQuadratures(ys[:, size].copy(), ys[:, size + 1 :].copy())
    integration_time = time.perf_counter() - started
    if progress is not None:
        progress(float(times[-1]))
    samples, mass_matrices = compute_samples(wip, system, controller, times, states)
    events = [contact.to_dict()] if contact is not None else []
    info: dict[str, Any] = {
        "integrator": options.to_dict(),
        "system": system.name,
        "controller": controller.describe(),
        "initial_state": initial.to_dict(),
        "events": events,
        "outcome": "ground_contact" if contact is not None else "completed",
        "rhs_evaluations": closed_loop.evaluations,
        "integration_wall_time": integration_time,
    }
    info.update(metadata or {})
    trajectory = Trajectory(
        time=times,
        **samples,
        urdf=wip.urdf,
        params=wip.params,
        gravity=wip.gravity,
        metadata=info,
    )
    invariants = compute_run_invariants(wip, trajectory, quadratures, mass_matrices)
    return dataclasses.replace(trajectory, metadata={**info, "invariants": invariants.to_dict()})


__all__ = [
    "ADAPTIVE_METHOD",
    "DEFAULT_ATOL",
    "DEFAULT_DT",
    "DEFAULT_RTOL",
    "INTEGRATORS",
    "STATE_NAMES",
    "ClosedLoop",
    "GroundContact",
    "InitialState",
    "PinocchioReducedSystem",
    "ReducedSystem",
    "SimulationError",
    "SimulationOptions",
    "build_time_grid",
    "compute_samples",
    "integrate_adaptive",
    "integrate_rk4",
    "paper_configurations",
    "simulate",
]
