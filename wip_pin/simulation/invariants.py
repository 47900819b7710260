r"""Invariants of a run, computed from its trajectory alone (plus the robot).

Reported with every simulation and stored in ``metadata["invariants"]``:

* energy balance: with motor power P = tau_left phi_dot_left_rel +
  tau_right phi_dot_right_rel (:func:`compute_motor_power`), the rolling
  constraint forces do no work, so E(t) - E(0) = W(t) = int_0^t P dt. The
  residual max |E - E0 - W| is the integrator's energy error (with zero
  torque, W = 0 and it is the energy drift);
* the contact-point velocity residual: the largest speed of a wheel's
  material contact point, v_centre + omega x (-r z) from Pinocchio's wheel
  frame velocities, independently of the basis S used to integrate;
* momentum equations: p(t) from :func:`compute_nonholonomic_momenta`
  against p(0) + int_0^t p_dot dt with p_dot from
  :func:`compute_momentum_rates` (Pinocchio's Coriolis matrix and
  gravity), a second derivation of the same quantity.

The time integrals W and int p_dot are integrated by the simulator as
extra ODE states, with the same integrator and tolerance as the motion
(:class:`RunQuadratures`), so the residuals measure the integration error.
For a trajectory read back from a file they are rebuilt from the samples
with the cumulative Simpson rule (``scipy.integrate.cumulative_simpson``),
whose own error (O(dt^4) on smooth stretches, O(dt^2) at a torque
saturation kink, large when dt does not resolve the fastest closed-loop
mode) then adds to the integrator's; ``quadrature`` says which was used.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from wip_pin.engine.dynamics import compute_group_generators, compute_motor_power
from wip_pin.engine.model import WipModel
from wip_pin.exceptions import StateError
from wip_pin.simulation.trajectory import Trajectory

#: Smallest scale a relative residual is divided by (a run with no momentum
#: at all reports its absolute residual) [-].
SCALE_FLOOR = 1e-300

#: Largest |G^T g| relative to max |g| for the gravity's pairing with the
#: symmetry generators to count as zero [-]: it is zero exactly in exact
#: arithmetic for a symmetric potential, ~1e-16 in Pinocchio's rounding; an
#: off-axis wheel centre of mass of 1 um on the default robot gives ~1e-6.
GRAVITY_PAIRING_TOLERANCE = 1e-12


class MomentumEvaluator:
    r"""Lean p and p_dot of the paper's Case II for loops, from Pinocchio's M, C and g.

    The generators G = ((xi_1)_Q, (xi_2)_Q) (nv x 2,
    :func:`compute_group_generators`) are constant in Pinocchio's velocity
    coordinates (the rolling constraints are, which
    :class:`wip_pin.engine.dynamics.ReducedDynamics` checks), so they are computed
    once; then p = G^T M v and p_dot = G^T (C^T v - g + B tau), the
    formulas of :func:`compute_nonholonomic_momenta` and
    :func:`compute_momentum_rates` without rebuilding the constraints at
    every call. The gravity term is left out when its pairing G^T g
    vanishes at sample configurations (:attr:`gravity_pairing_vanishes`).
    It owns its Pinocchio data.

    Args:
        wip: The loaded model.
    """

    def __init__(self, wip: WipModel, samples: int = 6, seed: int = 0):
        _ = wip.reduced_dynamics  # refuses a model whose constraints depend on q
        self.model = wip.model
        self.data = wip.model.createData()
        #: The generators ((xi_1)_Q, (xi_2)_Q) (nv, 2).
        self.G = compute_group_generators(wip, wip.configuration())
        self.G_T = np.ascontiguousarray(self.G.T)
        self._G_T_B = tuple(tuple(float(c) for c in row) for row in self.G_T @ wip.actuation_matrix())
        #: True when G^T g vanishes (checked at sample configurations): the
        #: potential is invariant under the symmetry group, as it is when the
        #: wheels' centres of mass lie on their axes, and the rates omit it.
        self.gravity_pairing_vanishes = self._gravity_pairing_vanishes(wip, samples, seed)
        self.float_rates = self._bind_float_rates()

    def _gravity_pairing_vanishes(self, wip: WipModel, samples: int, seed: int) -> bool:
        rng = np.random.default_rng(seed)
        for _ in range(samples):
            q = wip.configuration(
                *rng.uniform(-3.0, 3.0, 2), *rng.uniform(-math.pi, math.pi, 2), *rng.uniform(-3.0, 3.0, 2)
            )
            g = pin.computeGeneralizedGravity(self.model, self.data, q)
            if np.max(np.abs(self.G_T @ g)) > GRAVITY_PAIRING_TOLERANCE * max(float(np.max(np.abs(g))), SCALE_FLOOR):
                return False
        return True

    def momenta(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """(p1, p2) [kg m^2/s]."""
        return self.G_T @ (pin.crba(self.model, self.data, q) @ v)

    #: float_rates(q, v, tau_left, tau_right) -> (p1_dot, p2_dot) [kg m^2/s^2] along the
    #: constrained motion through (q, v) at torques [N m]: p_dot = G^T (C^T v - g + B tau) with
    #: Pinocchio's Coriolis matrix C (see :func:`wip_pin.engine.dynamics.compute_momentum_rates`).
    float_rates: Callable[[np.ndarray, np.ndarray, float, float], tuple[float, float]]

    def _bind_float_rates(self) -> Callable[[np.ndarray, np.ndarray, float, float], tuple[float, float]]:
        """:attr:`float_rates` as a closure over the evaluator's constants (local names, array methods)."""
        model, data, pair = self.model, self.data, self.G_T.dot
        coriolis, gravity = pin.computeCoriolisMatrix, pin.computeGeneralizedGravity
        (b11, b12), (b21, b22) = self._G_T_B
        with_gravity = not self.gravity_pairing_vanishes

        def float_rates(q: np.ndarray, v: np.ndarray, tau_left: float, tau_right: float) -> tuple[float, float]:
            """(p1_dot, p2_dot) [kg m^2/s^2] at (q, v) and torques [N m]."""
            force = v.dot(coriolis(model, data, q, v))  # C^T v
            if with_gravity:
                force -= gravity(model, data, q)
            p1_dot, p2_dot = pair(force).tolist()
            return (p1_dot + (b11 * tau_left + b12 * tau_right), p2_dot + (b21 * tau_left + b22 * tau_right))

        return float_rates

    def rates(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """:meth:`float_rates` with tau (2,) [N m], as an array (2,)."""
        return np.array(self.float_rates(q, np.asarray(v, dtype=float), float(tau[0]), float(tau[1])))

    def bound(self, q: np.ndarray, v: np.ndarray) -> float:
        """max_i ||xi_i||_M ||v||_M [kg m^2/s]: Cauchy-Schwarz bound of |p_i|, the natural momentum scale."""
        M = pin.crba(self.model, self.data, q)
        generator_norms = np.sqrt(np.einsum("ji,jk,ki->i", self.G, M, self.G))
        return float(np.max(generator_norms) * math.sqrt(max(float(v @ M @ v), 0.0)))

    def bounds(self, qs: np.ndarray, vs: np.ndarray, mass_matrices: np.ndarray | None = None) -> np.ndarray:
        """:meth:`bound` at every row of qs (N, nq), vs (N, nv), vectorised.

        ``mass_matrices`` (N, nv, nv) are M at qs when the caller has them;
        otherwise one ``crba`` per row.
        """
        model, data, crba = self.model, self.data, pin.crba
        if mass_matrices is not None:
            M = mass_matrices
        else:
            M = np.empty((qs.shape[0], model.nv, model.nv))
            for k, q in enumerate(qs):
                M[k] = crba(model, data, q)
        generator_norms = np.sqrt(np.einsum("ji,njk,ki->ni", self.G, M, self.G))
        speed = np.sqrt(np.maximum(np.einsum("ni,nij,nj->n", vs, M, vs), 0.0))
        return np.max(generator_norms, axis=1) * speed


@dataclass(frozen=True)
class RunQuadratures:
    """Time integrals carried along a run as extra ODE states, at every sample.

    Attributes:
        motor_work: W(t) = int_0^t P dt (N,) [J].
        momentum_change: int_0^t p_dot dt (N, 2) [kg m^2/s].
    """

    motor_work: np.ndarray
    momentum_change: np.ndarray


@dataclass(frozen=True)
class RunInvariants:
    """What a run must conserve or balance, and how far it is from doing so.

    Attributes:
        energy_initial: E(0) [J] (potential zero at the ground).
        energy_change: max |E - E0| [J].
        motor_work: W(T), the motors' work over the run [J].
        energy_balance_residual: max |E - E0 - W| [J].
        energy_balance_relative: energy_balance_residual / |E0| [-].
        constraint_residual: Largest contact-point speed [m/s].
        momentum_residual: max |p_i - p_i(0) - int p_i_dot| for p1, p2 [kg m^2/s].
        momentum_scale: Largest Cauchy-Schwarz bound ||xi_i||_M ||v||_M of
            |p_i| along the run (:meth:`MomentumEvaluator.bound`) [kg m^2/s].
        momentum_relative: max of momentum_residual / momentum_scale [-].
        zero_torque: True when both torques are zero at every sample.
        quadrature: ``ode`` (integrated with the run) or ``simpson`` (rebuilt
            from the samples).
    """

    energy_initial: float
    energy_change: float
    motor_work: float
    energy_balance_residual: float
    energy_balance_relative: float
    constraint_residual: float
    momentum_residual: tuple[float, float]
    momentum_scale: float
    momentum_relative: float
    zero_torque: bool
    quadrature: str

    def to_dict(self) -> dict[str, Any]:
        """The fields as plain JSON-serialisable values."""
        out = asdict(self)
        out["momentum_residual"] = list(self.momentum_residual)
        return out

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> RunInvariants:
        """Inverse of :meth:`to_dict` (e.g. from a trajectory's metadata)."""
        values = dict(values)
        values["momentum_residual"] = tuple(values["momentum_residual"])
        return cls(**values)

    def rows(self) -> list[tuple[str, float, str, str]]:
        """(name, value, unit, meaning) rows for a summary table."""
        drift = "energy drift (zero torque)" if self.zero_torque else "energy balance E - E0 - int P dt"
        return [
            ("energy_balance", self.energy_balance_relative, "-", f"{drift}, relative to |E0|"),
            ("energy_balance_abs", self.energy_balance_residual, "J", f"{drift}, absolute"),
            ("motor_work", self.motor_work, "J", "work done by the motors"),
            ("contact_speed", self.constraint_residual, "m/s", "largest contact-point speed (no-slip residual)"),
            ("p1_residual", self.momentum_residual[0], "kg m^2/s", "p1 - p1(0) - int p1_dot dt"),
            ("p2_residual", self.momentum_residual[1], "kg m^2/s", "p2 - p2(0) - int p2_dot dt"),
            ("momentum_rel", self.momentum_relative, "-", "momentum residual relative to the momentum scale"),
        ]


def integrate_samples(time: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Cumulative integral of sampled values from the first sample (Simpson; trapezoid below 3 samples).

    Args:
        time: (N,) increasing times [s].
        values: (N,) or (N, k) samples.

    Returns:
        Same shape as ``values``, zero at the first sample.
    """
    import scipy.integrate  # only for a trajectory read back from a file

    values = np.asarray(values, dtype=float)
    if time.shape[0] < 2:
        return np.zeros_like(values)
    if time.shape[0] < 3:
        return scipy.integrate.cumulative_trapezoid(values, x=time, axis=0, initial=0.0)
    return scipy.integrate.cumulative_simpson(values, x=time, axis=0, initial=0.0)


def compute_sample_quadratures(wip: WipModel, trajectory: Trajectory) -> RunQuadratures:
    """W(t) and int p_dot dt rebuilt from the samples alone (Simpson), for a trajectory read from a file."""
    S = wip.reduced_dynamics.S
    evaluator = MomentumEvaluator(wip)
    power = np.empty(len(trajectory))
    rates = np.empty((len(trajectory), 2))
    for k, (q, nu, tau) in enumerate(zip(trajectory.q, trajectory.nu, trajectory.tau, strict=True)):
        v = S @ nu
        power[k] = compute_motor_power(wip, v, tau)
        rates[k] = evaluator.rates(q, v, tau)
    return RunQuadratures(integrate_samples(trajectory.time, power), integrate_samples(trajectory.time, rates))


def compute_run_invariants(
    wip: WipModel,
    trajectory: Trajectory,
    quadratures: RunQuadratures | None = None,
    mass_matrices: np.ndarray | None = None,
) -> RunInvariants:
    """The invariants of a run (see the module docstring).

    Args:
        wip: The robot the trajectory was simulated on.
        trajectory: The run.
        quadratures: W and int p_dot integrated with the run (the simulator
            passes them); None rebuilds them from the samples.
        mass_matrices: M at every sample (N, nv, nv) when the caller has
            them (the simulator does); None computes them.

    Raises:
        StateError: If any invariant comes out non-finite (it never reaches
            a report as NaN or inf).
    """
    method = "ode" if quadratures is not None else "simpson"
    quadratures = quadratures if quadratures is not None else compute_sample_quadratures(wip, trajectory)
    energy = trajectory.energy
    e0 = float(energy[0])
    work = quadratures.motor_work
    balance = np.max(np.abs(energy - e0 - work))
    residual = np.max(np.abs(trajectory.momenta - trajectory.momenta[0] - quadratures.momentum_change), axis=0)
    S = wip.reduced_dynamics.S
    evaluator = MomentumEvaluator(wip)
    scale = float(np.max(evaluator.bounds(trajectory.q, trajectory.nu @ S.T, mass_matrices)))
    result = RunInvariants(
        energy_initial=e0,
        energy_change=float(np.max(np.abs(energy - e0))),
        motor_work=float(work[-1]),
        energy_balance_residual=float(balance),
        energy_balance_relative=float(balance / max(abs(e0), SCALE_FLOOR)),
        constraint_residual=float(np.max(trajectory.constraint_residual)),
        momentum_residual=(float(residual[0]), float(residual[1])),
        momentum_scale=float(scale),
        momentum_relative=float(np.max(residual) / max(scale, SCALE_FLOOR)),
        zero_torque=bool(np.all(trajectory.tau == 0.0)),
        quadrature=method,
    )
    for name, value in result.to_dict().items():
        if isinstance(value, str):
            continue
        values = value if isinstance(value, list) else [value]
        if not all(math.isfinite(float(x)) for x in values):
            raise StateError(f"invariants.{name}", value, "a finite number (the run produced NaN or inf)")
    return result


__all__ = [
    "MomentumEvaluator",
    "RunInvariants",
    "RunQuadratures",
    "compute_run_invariants",
    "compute_sample_quadratures",
    "integrate_samples",
]
