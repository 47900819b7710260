r"""Constrained dynamics of a rolling model: A, its bias b, a basis S of D, projection and KKT solves.

With M(q) the mass matrix, h(q, v) Coriolis, centrifugal and gravity
forces, tau the generalized force and A(q) v = 0 the kept rolling rows
(:class:`~wip_pin.engine.rolling.model.RollingModel`), motions satisfy
A v_dot + b(q, v) = 0 and

    M v_dot + h = tau + A^T lambda,

lambda the constraint forces of the kept rows. Two independent solves:

* :func:`forward_dynamics`: Pinocchio's Cholesky solve of the constraint
  forces (the Schur complement A M^-1 A^T), certified by the residual of
  A v_dot + b, else (A of lower rank at this q) the projection on D of
  :func:`wip_pin.engine.kkt.compute_projected_accelerations`, the engine's
  one projection: with A = U Sigma V^T (SVD) of numerical rank k, S = V[:, k:]
  is an orthonormal basis of D = ker A and v_p = -V_k Sigma_k^{-1} U_k^T b the
  least-norm solution of A v_p = -b; then v_dot = v_p + S nu_dot with
  S^T M S nu_dot = S^T (tau - h - M v_p).
  This is S^T M S nu_dot = S^T (tau - h) - S^T M (S_dot nu) written without
  differentiating S: S_dot nu solves A x = -b as v_p does, and their
  difference lies in D, where it is absorbed into nu_dot.
* :func:`kkt_forward_dynamics`, the second path: the KKT system
  [M -A^T; A 0] [v_dot; lambda] = [tau - h; -b] solved as one least-squares
  system (numpy), with the constraint forces lambda.

The rank of A is taken at each q with
:data:`wip_pin.engine.kkt.SINGULAR_RANK_TOLERANCE`: rows
kept for a model (independent at generic configurations) can become
dependent at special ones, as Upkie's two lateral rows do when its wheels
are coaxial; both solves then use the least-norm multipliers.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from wip_pin.engine.kkt import (
    KKT_BACKEND,
    SINGULAR_RANK_TOLERANCE,
    compute_constrained_accelerations,
    compute_projected_accelerations,
)
from wip_pin.engine.rolling.contacts import (
    compute_contact_frames,
    compute_contact_rows,
    rows_after_kinematics,
    rows_and_drift_after_kinematics,
)
from wip_pin.engine.rolling.model import RollingData, RollingModel
from wip_pin.exceptions import StateError

#: Rows whose norm is below this fraction of the largest carry no force in
#: :func:`contact_forces` (the rows a root satisfies identically) [-].
ZERO_ROW_TOLERANCE = 1e-12

#: Largest |A v_dot + b| / (1 + |b|) for the Cholesky solve to be accepted
#: [-]: it is rounding (~1e-15) when A has full rank (then A v_dot = -b, so
#: |b| is the scale of both terms), and of order one when the Cholesky
#: factor of a singular A M^-1 A^T fails.
CONSTRAINT_RESIDUAL_TOLERANCE = 1e-10


_FLOAT64 = np.dtype(np.float64)


def check_state(rm: RollingModel, **vectors: np.ndarray) -> None:
    """Raise :class:`StateError` unless each of q (nq), v and tau (nv) is finite and of its size."""
    model = rm.model
    for name, value in vectors.items():
        array = value if type(value) is np.ndarray else np.asarray(value, dtype=float)
        size = model.nq if name == "q" else model.nv
        if array.shape != (size,):
            raise StateError(name, f"shape {array.shape}", f"a vector of {size} numbers")
        if not np.isfinite(array).all():
            raise StateError(name, array.tolist(), "finite numbers (no NaN or inf)")


def _checked(
    rm: RollingModel, q: np.ndarray, v: np.ndarray, tau: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, v, tau) as float arrays, checked by :func:`check_state` unless they are plainly valid (the hot path).

    One sum of squares tests all three for NaN and inf; a sum that overflows
    (entries above ~1e154) only sends them to the full check, which passes.
    """
    if (
        type(q) is np.ndarray
        and type(v) is np.ndarray
        and type(tau) is np.ndarray
        and q.shape == rm.q_shape
        and v.shape == tau.shape == rm.v_shape
        and q.dtype is _FLOAT64  # numpy's builtin dtypes are singletons; another float dtype takes the full check
        and v.dtype is _FLOAT64
        and tau.dtype is _FLOAT64
    ):
        stacked = np.concatenate((q, v, tau))
        if math.isfinite(stacked.dot(stacked)):  # ndarray.dot: a third of the overhead of @ on vectors
            return q, v, tau
    check_state(rm, q=q, v=v, tau=tau)  # raises, naming the vector at fault, or they were only not float arrays
    return np.asarray(q, dtype=float), np.asarray(v, dtype=float), np.asarray(tau, dtype=float)


def constraint_matrix(rm: RollingModel, data: RollingData, q: np.ndarray) -> np.ndarray:
    """A(q) (m x nv): the kept rolling rows, A v = 0 (full row rank on the contact manifold)."""
    check_state(rm, q=q)
    q = np.asarray(q, dtype=float)
    pin.computeJointJacobians(rm.model, data.data, q)
    return rows_after_kinematics(rm.model, data.data, rm.layout)


def constraint_matrix_and_bias(
    rm: RollingModel, data: RollingData, q: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(A(q), b(q, v)) with A v_dot + b = d/dt (A v) along any motion."""
    check_state(rm, q=q, v=v)
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    pin.computeJointJacobians(rm.model, data.data, q)
    pin.forwardKinematics(rm.model, data.data, q, v, np.zeros(rm.model.nv))
    return rows_and_drift_after_kinematics(rm.model, data.data, rm.layout)


def constraint_bias(rm: RollingModel, data: RollingData, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """b(q, v) (m,) [m/s^2]: d/dt (A(q) v) = A v_dot + b, the contact point's motion over the wheel included."""
    return constraint_matrix_and_bias(rm, data, q, v)[1]


def distribution_basis(rm: RollingModel, data: RollingData, q: np.ndarray) -> np.ndarray:
    """S(q) (nv x (nv - k)): an orthonormal basis of D = ker A, k the rank of A at q (m but at special q)."""
    A = constraint_matrix(rm, data, q)
    _, singular, vt = np.linalg.svd(A)
    rank = int(np.sum(singular > SINGULAR_RANK_TOLERANCE * singular[0]))
    return vt[rank:].T.copy()


def _mass_and_bias_forces(
    rm: RollingModel, data: RollingData, q: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    model, pdata = rm.model, data.data
    M = pin.crba(model, pdata, q)  # both triangles filled (pin 4.1)
    h = pin.nonLinearEffects(model, pdata, q, v)
    return M, h


def _pinocchio_solve(
    rm: RollingModel, data: RollingData, q: np.ndarray, v: np.ndarray, tau: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """(v_dot, A, b, accepted): one ``computeAllTerms`` pass, the kept rows and their drift, the constraint solve.

    ``accepted`` is True when v_dot is Pinocchio's Cholesky solve, finite and
    with A v_dot + b = 0 to :data:`CONSTRAINT_RESIDUAL_TOLERANCE` (then
    ``data.data.lambda_c`` holds its multipliers, the unique lambda of a
    full-rank A); otherwise v_dot is the projection on D.
    """
    model, pdata = rm.model, data.data
    q, v, tau = _checked(rm, q, v, tau)
    pin.computeAllTerms(model, pdata, q, v)
    A, b = rows_and_drift_after_kinematics(model, pdata, rm.layout)
    v_dot = compute_constrained_accelerations(model, pdata, tau, A, b)  # M and h from computeAllTerms
    residual = A.dot(v_dot)
    residual += b
    if KKT_BACKEND == "pinocchio" and residual.dot(residual) <= CONSTRAINT_RESIDUAL_TOLERANCE**2 * (1.0 + b.dot(b)):
        return v_dot, A, b, True  # False for NaN and inf too
    return compute_projected_accelerations(model, pdata, tau, A, b), A, b, False


def forward_dynamics(rm: RollingModel, data: RollingData, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Joint acceleration v_dot (nv,) of the rolling model (see the module docstring).

    One ``computeAllTerms`` pass (world Jacobians, joint velocities and
    accelerations at zero v_dot, M and h), per wheel its placement, world
    twist and acceleration, then the constraint solve. The accelerations come from Pinocchio's Cholesky
    solve of the constraint forces, (A M^-1 A^T) lambda = -(b + A M^-1 (tau - h)),
    accepted when they are finite and satisfy A v_dot + b = 0 to
    :data:`CONSTRAINT_RESIDUAL_TOLERANCE` (then they are the unique
    constrained accelerations, whatever lambda); otherwise (A of lower rank
    at this q, as Upkie's at its symmetric stance) the projection on D of
    :func:`wip_pin.engine.kkt.compute_projected_accelerations`.

    Args:
        rm: The rolling model.
        data: Its work space.
        q: Configuration (nq,).
        v: Velocity (nv,); the bias b is exact for any v, and a motion keeps
            A v = 0 when it starts in D.
        tau: Generalized force (nv,) [N or N m].
    """
    return _pinocchio_solve(rm, data, q, v, tau)[0]


def kkt_forward_dynamics(
    rm: RollingModel, data: RollingData, q: np.ndarray, v: np.ndarray, tau: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(v_dot (nv,), lambda (m,)) from the KKT system M v_dot + h = tau + A^T lambda, A v_dot + b = 0.

    lambda are the constraint forces along the kept rows [N].
    """
    check_state(rm, tau=tau)
    A, b = constraint_matrix_and_bias(rm, data, q, v)
    M, h = _mass_and_bias_forces(rm, data, q, v)
    nv, m = M.shape[0], A.shape[0]
    kkt = np.block([[M, -A.T], [A, np.zeros((m, m))]])
    solution = np.linalg.lstsq(kkt, np.concatenate([tau - h, -b]), rcond=SINGULAR_RANK_TOLERANCE)[0]
    return solution[:nv], solution[nv:]


def contact_forces(rm: RollingModel, data: RollingData, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Ground force on each wheel (n x 3) [N]: (normal, longitudinal, lateral), in its contact frame (z, t, l).

    lambda, the kept rows' multipliers of M v_dot + h = tau + A^T lambda,
    come from the solve of :func:`forward_dynamics` (Pinocchio's Cholesky
    solve, unique when A has full rank), or, when that solve is not accepted
    (A of lower rank at this q), from the least-squares KKT system of
    :func:`kkt_forward_dynamics` (least-norm multipliers). They are spread
    over all contact rows by least norm: coaxial wheels share their common
    lateral force equally. A row the root satisfies identically (the WIP's
    height) carries no force here: that reaction is the root joint's. When
    every row is kept (a free-flyer root, as the bicycle's), the rows are A
    and the forces are lambda itself.
    """
    _, _, _, accepted = _pinocchio_solve(rm, data, q, v, tau)
    lam = np.array(data.data.lambda_c) if accepted else kkt_forward_dynamics(rm, data, q, v, tau)[1]
    if len(rm.rows.kept) == 3 * len(rm.wheels):
        return lam.reshape(len(rm.wheels), 3)  # rows.kept lists the rows in order: A is R
    R = compute_contact_rows(rm.model, data.data, rm.wheels, q)
    A = R[list(rm.rows.kept)]
    norms = np.linalg.norm(R, axis=1)
    active = np.flatnonzero(norms > ZERO_ROW_TOLERANCE * norms.max())
    forces = np.zeros(R.shape[0])
    forces[active] = np.linalg.lstsq(R[active].T, A.T @ lam, rcond=None)[0]
    return forces.reshape(len(rm.wheels), 3)


def compute_energy(rm: RollingModel, data: RollingData, q: np.ndarray, v: np.ndarray) -> float:
    """Kinetic plus gravitational potential energy [J]."""
    kinetic = pin.computeKineticEnergy(rm.model, data.data, q, v)
    potential = pin.computePotentialEnergy(rm.model, data.data, q)
    return float(kinetic + potential)


def contact_frames(rm: RollingModel, data: RollingData, q: np.ndarray) -> np.ndarray:
    """(n x 3 x 3) rows z, t, l of each wheel's contact frame (world)."""
    return compute_contact_frames(rm.model, data.data, rm.wheels, q)


__all__ = [
    "check_state",
    "compute_energy",
    "constraint_bias",
    "constraint_matrix",
    "constraint_matrix_and_bias",
    "contact_forces",
    "contact_frames",
    "distribution_basis",
    "forward_dynamics",
    "kkt_forward_dynamics",
]
