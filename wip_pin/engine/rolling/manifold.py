r"""The contact manifold: position-level projection, velocity projection and simulation on it.

The height rows are holonomic: phi_i(q) = c_z - r sqrt(1 - a_z^2) - ground
height = 0. :func:`project_to_manifold` restores them by minimum-norm
Newton steps on the configuration (and re-normalises quaternions);
:func:`project_velocity` puts v back in D with the least kinetic-energy
change (v - M^{-1} A^T (A M^{-1} A^T)^{-1} A v).

:func:`simulate` integrates (q, v) with scipy's adaptive DOP853, q_dot =
T(q) v (Pinocchio's tangent map, so quaternions and cos/sin pairs are
integrated as such), and projects both after every output interval: the
integrator's error never accumulates off the manifold. A negative normal
force ends the run as a lift-off event (:class:`SimulationError` naming the
wheel and the time): the smallest normal force of the wheels whose height
row is kept is an event of the integrator, watched at every step and
located in time by its root finding, so a lift-off between two output times
is caught where it happens.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from wip_pin.engine.rolling.dynamics import (
    check_state,
    compute_energy,
    constraint_matrix,
    contact_forces,
    forward_dynamics,
)
from wip_pin.engine.rolling.model import RollingData, RollingModel, project_configuration
from wip_pin.exceptions import SimulationError, StateError

#: Default relative and absolute tolerances of DOP853 [-]: near double
#: precision, so that the energy of a 10 s run drifts by less than 1e-9.
DEFAULT_RTOL = 1e-12
DEFAULT_ATOL = 1e-12

#: Brent's tolerances locating a lift-off in a step [s, -]: 4 eps, as scipy's solve_ivp locates its events.
_EVENT_XTOL = 4 * float(np.finfo(float).eps)


def project_to_manifold(rm: RollingModel, data: RollingData, q: np.ndarray) -> np.ndarray:
    """The nearest configuration with every kept contact-height row at zero (quaternions normalised)."""
    check_state(rm, q=q)
    q = pin.normalize(rm.model, np.asarray(q, dtype=float))
    height_rows = tuple(i for i in rm.rows.kept if i % 3 == 0)
    return project_configuration(rm.model, data.data, rm.wheels, q, rm.ground_height, height_rows)


def project_velocity(rm: RollingModel, data: RollingData, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The velocity v moved into D = ker A(q) with the least kinetic-energy change."""
    A = constraint_matrix(rm, data, q)
    M = pin.crba(rm.model, data.data, q)  # both triangles filled (pin 4.1)
    MinvAt = np.linalg.solve(M, A.T)
    return v - MinvAt @ np.linalg.solve(A @ MinvAt, A @ v)


@dataclass(frozen=True)
class RollingRun:
    """A simulated motion on the contact manifold.

    Attributes:
        t: Times (k,) [s].
        q: Configurations (k x nq).
        v: Velocities (k x nv).
        energy: Kinetic plus potential energy (k,) [J].
        normal_forces: Normal force on each wheel (k x n) [N].
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    energy: np.ndarray
    normal_forces: np.ndarray


def grounded_wheels(rm: RollingModel) -> list[int]:
    """Indices of the wheels whose contact-height row is kept: those whose normal force is a multiplier.

    A wheel whose height row the root satisfies identically (a planar root) has its weight carried by
    the root joint: no normal force of its own, and no lift-off to watch.
    """
    return sorted({i // 3 for i in rm.rows.kept if i % 3 == 0})


def _event_along(t: float, event: Callable[[float, np.ndarray], float], dense: Callable[[float], np.ndarray]) -> float:
    """The event's value on the dense output of a step at time t."""
    return event(t, dense(t))


def _integrate_interval(
    derivative: Callable[[float, np.ndarray], np.ndarray],
    span: tuple[float, float],
    y0: np.ndarray,
    rtol: float,
    atol: float,
    first_step: float | None,
    event: Callable[[float, np.ndarray], float] | None,
    event_at_start: float,
) -> tuple[np.ndarray, float, float | None]:
    """One output interval of DOP853 from y0: (y at its end or at the event, the next first step [s], event time).

    The event (a lift-off: ``event`` crossing zero downwards) is evaluated
    after every step, as scipy's ``solve_ivp`` does, and located in the step
    by Brent's method on the dense output to 4 eps; its value at the interval
    start is the caller's (the normal forces at the output time, already
    computed). The first step (``first_step``, at most the interval; None:
    scipy's initial-step search, one more evaluation) is the largest step
    the previous interval took, or the whole interval when that one took a
    single step, so that the restart after each projection goes on with the
    step size the motion allowed a moment before; a step too large for the
    tolerances is rejected and shrunk by the integrator as any other.

    Raises:
        SimulationError: The integrator failed or left the finite numbers.
    """
    from scipy.integrate import DOP853  # scipy only when simulating: the CLI's --help loads this module
    from scipy.optimize import brentq

    t0, t1 = span
    if first_step is not None:
        first_step = min(first_step, t1 - t0)
    solver = DOP853(derivative, t0, y0, t1, rtol=rtol, atol=atol, first_step=first_step)
    g_old = event_at_start
    largest_step, steps = 0.0, 0
    while solver.status == "running":
        t_old = solver.t
        message = solver.step()
        if solver.status == "failed" or not np.all(np.isfinite(solver.y)):
            raise SimulationError(f"the integrator failed at t = {t0:.6g} s: {message or 'a non-finite state'}")
        largest_step, steps = max(largest_step, solver.t - t_old), steps + 1
        if event is not None:
            g_new = event(solver.t, solver.y)
            if g_old >= 0.0 >= g_new:  # downwards through zero (solve_ivp's direction -1)
                dense = solver.dense_output()
                along = (event, dense)
                t_event = float(brentq(_event_along, t_old, solver.t, args=along, xtol=_EVENT_XTOL, rtol=_EVENT_XTOL))
                return dense(t_event), largest_step, t_event
            g_old = g_new
    # One step over the whole interval: the next is tried whole (t1 - t0 itself: the difference of two output
    # times is exact, so the step ends on t1; the previous interval's length may be an ulp shorter, which would
    # leave a sliver of a step before t1).
    return solver.y, math.inf if steps == 1 else largest_step, None


def simulate(
    rm: RollingModel,
    q0: np.ndarray,
    v0: np.ndarray,
    duration: float,
    dt: float = 0.01,
    torque: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | None = None,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    check_lift_off: bool = True,
    progress: Callable[[float], None] | None = None,
) -> RollingRun:
    """Integrate the rolling model from (q0, v0) for ``duration`` seconds.

    Args:
        rm: The rolling model.
        q0: Initial configuration (nq,), projected onto the manifold first.
        v0: Initial velocity (nv,), projected onto D first.
        duration: Length of the run [s].
        dt: Output (and projection) interval [s].
        torque: tau(t, q, v) (nv,) [N or N m]; default none.
        rtol: DOP853 relative tolerance.
        atol: DOP853 absolute tolerance.
        check_lift_off: Raise when a wheel's normal force (of a kept height row)
            turns negative, at any integrator step (located in time) or
            output time: the run stops there.
        progress: Called with the simulated time [s] after each output interval.

    Raises:
        StateError: Non-finite or wrongly sized inputs, non-positive times.
        SimulationError: The integrator failed, or a wheel lifts off.
    """
    for name, value in (("duration", duration), ("dt", dt)):
        if not (np.isfinite(value) and value > 0.0):
            raise StateError(name, value, "a positive finite time [s]")
    check_state(rm, q=q0, v=v0)
    model, nq, nv = rm.model, rm.model.nq, rm.model.nv
    data = rm.create_data()
    zero = np.zeros(nv)
    tau_of = torque if torque is not None else (lambda t, q, v: zero)

    def derivative(t: float, y: np.ndarray) -> np.ndarray:
        q, v = y[:nq], y[nq:]
        v_dot = forward_dynamics(rm, data, q, v, tau_of(t, q, v))
        return np.concatenate([pin.tangentMap(model, q) @ v, v_dot])

    grounded = grounded_wheels(rm)

    def normal_forces(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        forces = contact_forces(rm, data, q, v, tau_of(t, q, v))[:, 0]
        lifted = [w for w in grounded if forces[w] < 0.0]
        if check_lift_off and lifted:
            raise SimulationError(
                f"wheel '{rm.wheels[lifted[0]].link}' lifts off at t = {t:.6g} s "
                f"(normal force {forces[lifted[0]]:.6g} N): the rolling model ends there"
            )
        return forces

    def smallest_normal_force(t: float, y: np.ndarray) -> float:
        q, v = y[:nq], y[nq:]
        return float(np.min(contact_forces(rm, data, q, v, tau_of(t, q, v))[grounded, 0]))

    watch = check_lift_off and bool(grounded)
    q = project_to_manifold(rm, data, q0)
    v = project_velocity(rm, data, q, np.asarray(v0, dtype=float))
    steps = max(1, int(round(duration / dt)))
    times = np.linspace(0.0, duration, steps + 1)
    qs, vs, normal = [q], [v], [normal_forces(0.0, q, v)]
    step: float | None = None  # the integrator's own first step, then the largest of the previous interval
    for k in range(steps):
        span = (float(times[k]), float(times[k + 1]))
        y0 = np.concatenate([q, v])
        smallest = float(np.min(normal[-1][grounded])) if watch else 0.0  # the event's value at the interval start
        y, step, t_lift = _integrate_interval(
            derivative, span, y0, rtol, atol, step, smallest_normal_force if watch else None, smallest
        )
        if t_lift is not None:  # the smallest normal force crossed zero inside this interval
            q_lift, v_lift = y[:nq], y[nq:]
            forces = contact_forces(rm, data, q_lift, v_lift, tau_of(t_lift, q_lift, v_lift))[:, 0]
            wheel = min(grounded, key=lambda w: forces[w])
            raise SimulationError(
                f"wheel '{rm.wheels[wheel].link}' lifts off at t = {t_lift:.6g} s (its normal force "
                f"crosses zero between the output times {span[0]:.6g} s and {span[1]:.6g} s): "
                "the rolling model ends there"
            )
        q = project_to_manifold(rm, data, y[:nq])
        v = project_velocity(rm, data, q, y[nq:])
        normal.append(normal_forces(float(times[k + 1]), q, v))  # a lift-off stops the run here
        qs.append(q)
        vs.append(v)
        if progress is not None:
            progress(float(times[k + 1]))
    Q, V = np.array(qs), np.array(vs)
    energy = np.array([compute_energy(rm, data, q, v) for q, v in zip(Q, V, strict=True)])
    return RollingRun(times, Q, V, energy, np.array(normal))


__all__ = [
    "DEFAULT_ATOL",
    "DEFAULT_RTOL",
    "RollingRun",
    "grounded_wheels",
    "project_to_manifold",
    "project_velocity",
    "simulate",
]
