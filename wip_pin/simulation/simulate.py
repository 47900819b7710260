r"""Simulation of the rolling WIP: :func:`simulate` one run into a :class:`Trajectory`.

The pipeline of a run: the system (:mod:`wip_pin.simulation.system`: the
Pinocchio reduced dynamics with the reconstruction of the configuration, or
any other :class:`ReducedSystem`), under its controller
(:mod:`wip_pin.simulation.control`), with the invariants' quadratures, is one
field (:class:`wip_pin.simulation.closed_loop.ClosedLoop`); an integrator
(:mod:`wip_pin.simulation.integrators`: ``rk4`` with a fixed step, or
``adaptive``, DOP853 sampled every dt) runs it until the duration or the
ground; the samples are turned into the trajectory's arrays
(:mod:`wip_pin.simulation.sampling`) and the run's invariants
(:mod:`wip_pin.simulation.invariants`). A non-finite state raises
:class:`SimulationError` instead of reaching a trajectory.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from wip_pin.engine.model import WipModel
from wip_pin.exceptions import ChoiceError, SimulationError, StateError
from wip_pin.simulation.closed_loop import QUADRATURE_STATES, ClosedLoop
from wip_pin.simulation.control import Controller, ZeroTorque
from wip_pin.simulation.integrators import ADAPTIVE_METHOD, Ground, build_time_grid, integrate_adaptive, integrate_rk4
from wip_pin.simulation.invariants import RunQuadratures, compute_run_invariants
from wip_pin.simulation.sampling import compute_samples
from wip_pin.simulation.system import InitialState, PinocchioReducedSystem, ReducedSystem
from wip_pin.simulation.trajectory import Trajectory

#: Integrators understood by :class:`SimulationOptions`.
INTEGRATORS = ("rk4", "adaptive")
#: Default step of RK4, and sample interval of the adaptive integrator [s].
DEFAULT_DT = 2e-3
#: Default relative and absolute tolerances of the adaptive integrator [-].
DEFAULT_RTOL = 1e-9
DEFAULT_ATOL = 1e-10

#: Largest number of samples of one run: 1e6 samples of 9 states is 72 MB
#: and a few minutes of post-processing; beyond that the run is refused.
MAX_SAMPLES = 1_000_000

#: Index of alpha in every system's state (the first six entries are the
#: paper's coordinates; see :class:`ReducedSystem`).
PITCH_INDEX = 3

#: Margin kept from the ends of :meth:`WipModel.clear_tilt_range` by the
#: integrators' quick ground test [rad]: closer to an end, the exact
#: :meth:`WipModel.ground_clearance` decides (the range's ends and the
#: clearance's zeros agree to rounding, ~1e-15 rad).
CLEAR_TILT_MARGIN = 1e-9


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
    if system is None:
        system = PinocchioReducedSystem(wip)
    size = len(system.state_names)
    closed_loop = ClosedLoop(wip, system, controller)
    lo, hi = wip.clear_tilt_range()

    def clearance(y: Sequence[float]) -> float:
        return wip.ground_clearance(float(y[PITCH_INDEX]))

    ground = Ground(clearance, PITCH_INDEX, (lo + CLEAR_TILT_MARGIN, hi - CLEAR_TILT_MARGIN))
    y0 = [*system.initial_state(initial), *([0.0] * QUADRATURE_STATES)]
    grid = build_time_grid(options.duration, options.dt)
    started = time.perf_counter()
    if options.integrator == "rk4":
        times, ys, contact = integrate_rk4(closed_loop.field, ground, y0, grid, size, progress)
    else:
        times, ys, contact = integrate_adaptive(
            closed_loop.field, ground, y0, grid, size, options.rtol, options.atol, progress
        )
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
    "DEFAULT_ATOL",
    "DEFAULT_DT",
    "DEFAULT_RTOL",
    "INTEGRATORS",
    "InitialState",
    "SimulationError",
    "SimulationOptions",
    "simulate",
]
