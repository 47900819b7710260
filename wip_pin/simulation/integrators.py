r"""Integrators of the closed-loop field, with the ground as the end of a run.

``rk4``: the classical fourth-order Runge-Kutta method with a fixed step,
a sample at every step. ``adaptive``: ``scipy.integrate.solve_ivp`` with
DOP853 and rtol/atol, sampled by its dense output. The ground ends a run:
for RK4 a sign change of the clearance over a step is bracketed and bisected
(:func:`integrate_rk4`), for the adaptive integrator it is a terminal event.
Both return the samples up to the contact and the :class:`GroundContact`.

The field is f(t, s) -> dy/dt on lists of Python floats
(:class:`wip_pin.simulation.closed_loop.ClosedLoop`): the integrated vector
is y = (s, quadratures), and the field is given only the system's ``size``
states s (the quadratures do not feed back).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from wip_pin.exceptions import SimulationError

#: The solve_ivp method of the adaptive integrator: an explicit 8th-order
#: Runge-Kutta with a 7th-order dense output, good down to rtol ~ 1e-13.
ADAPTIVE_METHOD = "DOP853"

#: Width of the final bracket of the RK4 ground-contact bisection [s]: the
#: contact time is found to far below any step, so the last sample's
#: clearance is ~ |alpha_dot| * 1e-12 m.
EVENT_TIME_TOLERANCE = 1e-12

#: Fraction of dt below which the last grid interval is merged into the
#: previous one instead of making a tiny last step [-].
GRID_MERGE_FRACTION = 1e-9

#: RHS evaluations between two progress updates of the adaptive integrator.
PROGRESS_EVERY = 256

#: Progress updates of one RK4 run (at most).
RK4_PROGRESS_UPDATES = 200

#: dy/dt = f(t, s) on lists of floats, s the first ``size`` entries of y.
Field = Callable[[float, Sequence[float]], list[float]]


@dataclass(frozen=True)
class GroundContact:
    """The body reached the ground: where the run stopped.

    Attributes:
        time: Contact time [s].
        alpha: Pitch at contact [rad].
    """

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


@dataclass(frozen=True)
class Ground:
    """Where the run must stop: the body's clearance as a function of the state.

    Attributes:
        clearance: y -> height of the body's lowest point [m] (< 0: through the ground).
        pitch_index: Index of alpha in y.
        clear_pitch: (lo, hi): inside this pitch interval the body is known to
            clear the ground and ``clearance`` need not be asked.
    """

    clearance: Callable[[Sequence[float]], float]
    pitch_index: int
    clear_pitch: tuple[float, float] = (0.0, 0.0)


def build_time_grid(duration: float, dt: float) -> np.ndarray:
    """0, dt, 2 dt, ..., ending exactly at duration (a shorter last step if dt does not divide it)."""
    steps = int(math.floor(duration / dt))
    times = dt * np.arange(steps + 1, dtype=float)
    if duration - times[-1] > GRID_MERGE_FRACTION * dt:
        times = np.append(times, duration)
    else:
        times[-1] = duration
    return times


def rk4_step(f: Field, t: float, y: list[float], h: float, size: int) -> list[float]:
    """One classical RK4 step of y from t to t + h.

    The stages are evaluated at the system's ``size`` states (``f`` reads
    only those); every entry of y, quadratures included, gets the weighted
    sum of its rates.
    """
    half = 0.5 * h
    system = y[:size]
    # zip without strict=: the keyword is measurable in a step this small (docs/performance.md),
    # and the lengths are the field's (size + 3 rates for y's size + 3 entries)
    k1 = f(t, system)
    k2 = f(t + half, [a + half * b for a, b in zip(system, k1)])  # noqa: B905
    k3 = f(t + half, [a + half * b for a, b in zip(system, k2)])  # noqa: B905
    k4 = f(t + h, [a + h * b for a, b in zip(system, k3)])  # noqa: B905
    sixth = h / 6.0
    return [a + sixth * (b1 + 2.0 * b2 + 2.0 * b3 + b4) for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4)]  # noqa: B905


def integrate_rk4(
    f: Field,
    ground: Ground,
    y0: Sequence[float],
    times: np.ndarray,
    size: int,
    progress: Callable[[float], None] | None = None,
) -> tuple[np.ndarray, np.ndarray, GroundContact | None]:
    """Classical RK4 on the grid ``times``, stopping at the first ground contact.

    Args:
        f: The field.
        ground: The clearance that ends the run.
        y0: Initial y.
        times: The grid (M,) [s].
        size: Number of system states at the front of y (the stages' input).
        progress: Called now and then with the simulated time reached [s].

    Returns:
        (times (M',), y at each (M', len(y0)), the contact or None).

    Raises:
        SimulationError: When the state becomes non-finite.
    """
    grid = np.array(times, dtype=float).tolist()
    n = len(grid)
    report_every = max(1, (n - 1) // RK4_PROGRESS_UPDATES)
    lo, hi = ground.clear_pitch
    pitch = ground.pitch_index
    y = [float(value) for value in y0]
    rows = [y]
    for k in range(n - 1):
        t = grid[k]
        h = grid[k + 1] - t
        y_next = rk4_step(f, t, y, h, size)
        if not math.isfinite(sum(y_next)):
            raise SimulationError(f"the state became non-finite at t = {t + h:.6g} s (RK4 blew up: try a smaller dt)")
        if not lo < y_next[pitch] < hi and ground.clearance(y_next) < 0.0:
            h_hit, y_hit = _bisect_contact(f, ground, t, y, h, size)
            out_times = np.array(grid[: k + 2])
            out_times[k + 1] = t + h_hit
            return out_times, np.array([*rows, y_hit]), GroundContact(float(out_times[k + 1]), float(y_hit[pitch]))
        rows.append(y_next)
        y = y_next
        if progress is not None and k % report_every == 0:
            progress(t + h)
    return np.array(grid), np.array(rows), None


def _bisect_contact(
    f: Field, ground: Ground, t: float, y: list[float], h: float, size: int
) -> tuple[float, list[float]]:
    """Sub-step in (0, h] at which one RK4 step from (t, y) reaches clearance 0 (from below)."""
    lo, hi = 0.0, h
    y_hi = rk4_step(f, t, y, hi, size)
    while hi - lo > EVENT_TIME_TOLERANCE:
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        y_mid = rk4_step(f, t, y, mid, size)
        if ground.clearance(y_mid) < 0.0:
            hi, y_hi = mid, y_mid
        else:
            lo = mid
    return hi, y_hi


def integrate_adaptive(
    f: Field,
    ground: Ground,
    y0: Sequence[float],
    times: np.ndarray,
    size: int,
    rtol: float,
    atol: float,
    progress: Callable[[float], None] | None = None,
) -> tuple[np.ndarray, np.ndarray, GroundContact | None]:
    """solve_ivp (DOP853) sampled at ``times``, with the ground as a terminal event.

    Raises:
        SimulationError: When solve_ivp fails (step size underflow...) or
            returns non-finite states.
    """
    import scipy.integrate  # only for the adaptive integrator

    counter = [0]

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        if progress is not None:
            counter[0] += 1
            if counter[0] % PROGRESS_EVERY == 0:
                progress(t)
        return np.array(f(t, y[:size].tolist()))

    def event(t: float, y: np.ndarray) -> float:
        return ground.clearance(y.tolist())

    event.terminal = True  # type: ignore[attr-defined]
    event.direction = -1.0  # type: ignore[attr-defined]
    solution = scipy.integrate.solve_ivp(
        rhs,
        (float(times[0]), float(times[-1])),
        np.asarray(y0, dtype=float),
        method=ADAPTIVE_METHOD,
        t_eval=times,
        rtol=rtol,
        atol=atol,
        events=event,
    )
    if solution.status == -1:
        raise SimulationError(f"the adaptive integrator failed: {solution.message}")
    out_times = np.array(solution.t, dtype=float)
    states = np.array(solution.y.T, dtype=float)
    contact = None
    if solution.status == 1 and len(solution.t_events[0]):
        t_hit = float(solution.t_events[0][0])
        y_hit = np.array(solution.y_events[0][0], dtype=float)
        if out_times.size and t_hit - out_times[-1] <= GRID_MERGE_FRACTION * max(abs(t_hit), 1.0):
            out_times, states = out_times[:-1], states[:-1]
        out_times = np.append(out_times, t_hit)
        states = np.vstack([states, y_hit])
        contact = GroundContact(t_hit, float(y_hit[ground.pitch_index]))
    if not np.all(np.isfinite(states)):
        raise SimulationError("the adaptive integrator returned non-finite states")
    return out_times, states, contact


__all__ = [
    "ADAPTIVE_METHOD",
    "Field",
    "Ground",
    "GroundContact",
    "build_time_grid",
    "integrate_adaptive",
    "integrate_rk4",
    "rk4_step",
]
