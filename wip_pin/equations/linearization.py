r"""The exact linearization of the constrained dynamics about upright at rest, from Pinocchio.

At upright rest (alpha = 0, v = 0, tau = 0; heading and positions anywhere:
they are cyclic) the reduced dynamics K(alpha) nu_dot = S^T (Q - h(q, S nu))
has h = g(q) + (terms quadratic in v). To first order, with K0 = S^T M(q0) S
and the tangent displacement dq::

    nu_dot = K0^{-1} S^T (Q(tau) - dg/dq(q0) dq),   dq_dot = S nu

with dg/dq from ``pinocchio.computeGeneralizedGravityDerivatives`` (exact,
no finite difference; the tests compare it with the engine's central
differences, :func:`wip_pin.simulation.control.linearise_upright`). The
momenta are p = G^T M(q0) S nu and p_dot = G^T M(q0) S nu_dot to first order.

:func:`upright_values` gives every symbol as ``i h`` times its first-order
value at random perturbations (see :mod:`wip_pin.equations.values`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from wip_pin.engine.constraints import compute_distribution_basis
from wip_pin.engine.coordinates import V_FORWARD, V_PITCH
from wip_pin.engine.model import WipModel
from wip_pin.equations.readings import EquationReading
from wip_pin.equations.values import UprightValues, parameter_values
from wip_pin.paper.readings import Reading
from wip_pin.paper.truth.rates import rates_matrices

#: Complex step [-]: second-order parts are real and third-order parts scale
#: with h^2 relative, so any small h gives the first-order part to rounding.
COMPLEX_STEP = 1e-20

#: Largest generalized gravity at upright relative to m g b for upright to be
#: an equilibrium [-] (rounding: ~1e-16).
EQUILIBRIUM_TOLERANCE = 1e-12

_DQ_DIMENSIONS = np.array([[0, 1, 0], [0, 1, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]])
_NU_DIMENSIONS = np.array([[0, 0, -1], [0, 1, -1], [0, 0, -1]])


@dataclass(frozen=True)
class LinearSample:
    """Random perturbations about upright rest, in SI units.

    Attributes:
        dq: Tangent displacement in Pinocchio's velocity order (N, 6) [m, m, rad...].
        nu: (alpha_dot [1/s], v [m/s], theta_dot [1/s]) (N, 3).
        tau: Motor torques (left, right) [N m] (N, 2).
    """

    dq: np.ndarray
    nu: np.ndarray
    tau: np.ndarray

    def __len__(self) -> int:
        return int(self.nu.shape[0])

    def rescaled(self, mass: float, length: float, time: float) -> LinearSample:
        """The same perturbations for a robot rescaled by these units."""
        scales = np.array([mass, length, time])
        return replace(
            self,
            dq=self.dq * np.prod(scales**_DQ_DIMENSIONS, axis=-1),
            nu=self.nu * np.prod(scales**_NU_DIMENSIONS, axis=-1),
            tau=self.tau * mass * length**2 / time**2,
        )

    def subset(self, index) -> LinearSample:
        """The perturbations at ``index``."""
        return LinearSample(self.dq[index], self.nu[index], self.tau[index])


def sample_perturbations(n: int, seed: int) -> LinearSample:
    """N random perturbations of order one."""
    rng = np.random.default_rng(seed + 7919)  # not the states of the nonlinear check
    return LinearSample(rng.uniform(-1, 1, (n, 6)), rng.uniform(-1, 1, (n, 3)), rng.uniform(-1, 1, (n, 2)))


class LinearTruth:
    """Pinocchio's first-order dynamics about upright for one robot and sample (see the module docstring)."""

    def __init__(self, wip: WipModel, sample: LinearSample):
        self.wip = wip
        self.sample = sample
        model, data = wip.model, wip.data
        q0 = wip.configuration()
        self.S = wip.reduced_dynamics.S
        self.M0 = pin.crba(model, data, q0).copy()
        self.M0 = np.triu(self.M0) + np.triu(self.M0, 1).T
        gravity = pin.computeGeneralizedGravity(model, data, q0)
        params = wip.params
        scale = params.body_mass * params.gravity * params.com_distance if params is not None else 1.0
        if np.abs(self.S.T @ gravity).max() > EQUILIBRIUM_TOLERANCE * scale:
            raise ValueError("upright at rest is not an equilibrium of this robot")
        self.dg = np.array(pin.computeGeneralizedGravityDerivatives(model, data, q0))
        self.K0 = self.S.T @ self.M0 @ self.S
        self.B = wip.actuation_matrix()
        self.generators = compute_distribution_basis(wip, q0, "case2", "absolute")[:, 1:3]

    def generalized_force(self, torque: str) -> np.ndarray:
        """Q (N, 6) of the sampled torques under a torque reading."""
        tau = self.sample.tau
        if torque == "zero":
            return np.zeros((len(tau), 6))
        Q = tau @ self.B.T
        if torque == "random-no-reaction":
            Q[:, V_PITCH] += tau.sum(axis=1)
        return Q

    def nu_dot(self, torque: str) -> np.ndarray:
        """First-order nu_dot (N, 3) under a torque reading."""
        rhs = (self.generalized_force(torque) - self.sample.dq @ self.dg.T) @ self.S
        return np.linalg.solve(self.K0, rhs.T).T


def upright_values(truth: LinearTruth, reading: EquationReading) -> UprightValues:
    """Every symbol at ``i h`` times its first-order value under ``reading`` (parameters real)."""
    wip, sample = truth.wip, truth.sample
    n = len(sample)
    params = wip.params
    track = wip.track_width
    ctx_like = _Parameters(params, wip.wheel_radius, track if reading.track == "full" else track / 2.0)
    values: dict = parameter_values(ctx_like)
    P0 = rates_matrices(np.zeros(1), reading.wheel_angles, wip.layout)[0][0]
    step = 1j * COMPLEX_STEP
    nu_dot = truth.nu_dot(reading.torque)
    coordinates = sample.dq @ P0.T
    rates = sample.nu @ (P0 @ truth.S).T
    accelerations = nu_dot @ (P0 @ truth.S).T
    for k, name in enumerate(("x", "y", "theta", "alpha", "phi1", "phi2")):
        values[name] = step * coordinates[:, k]
        values[name + "_dot"] = step * rates[:, k]
        values[name + "_ddot"] = step * accelerations[:, k]
    velocity = sample.nu @ truth.S.T
    values["v"] = step * velocity[:, V_FORWARD]
    values["v_dot"] = step * (nu_dot @ truth.S.T)[:, V_FORWARD]
    tau = np.zeros_like(sample.tau) if reading.torque == "zero" else sample.tau
    values["tau1"], values["tau2"] = step * tau[:, 0], step * tau[:, 1]
    momentum_map = truth.generators.T @ truth.M0 @ truth.S  # (2, 3)
    p = sample.nu @ momentum_map.T
    p_dot = nu_dot @ momentum_map.T
    values["p1"], values["p2"] = step * p[:, 0], step * p[:, 1]
    values["p1_dot"], values["p2_dot"] = step * p_dot[:, 0], step * p_dot[:, 1]
    assert all(np.shape(v) in ((), (n,)) for v in values.values())
    return UprightValues(values, reading)


class _Parameters:
    """The robot symbols of a parameter set, d as a track reading reads it."""

    def __init__(self, params, r: float, d: float):
        self.m_b, self.b, self.r, self.d, self.m_W = params.body_mass, params.com_distance, r, d, params.wheel_mass
        self.I_Bxx, self.I_Byy, self.I_Bzz = params.body_inertia
        self.I_Wyy, self.I_Wzz, self.g = params.wheel_inertia_axial, params.wheel_inertia_diametral, params.gravity


def paper_reading(reading: EquationReading) -> Reading:
    """The paper's reading of an equation reading (track, wheel angles, torque)."""
    return reading.paper
