r"""Constrained accelerations from M and h: the one place that calls Pinocchio's KKT solve.

Given the mass matrix M and the bias h already in ``data`` (``pin.crba`` and
``pin.nonLinearEffects`` at the same q, v), the joint acceleration a of

    M a + h = tau + J^T lambda,        J a = -gamma

(gamma = J_dot v, the constraint drift) is computed by
:func:`compute_constrained_accelerations`. It calls
``pin.forwardDynamics(model, data, tau, J, gamma, 0)``, the overload that
reads M and h from data (Cholesky of M, then of the Delassus matrix
J M^-1 J^T). pin 4.x declares that function ``PINOCCHIO_UNSUPPORTED``
(``include/pinocchio/algorithm/contact-dynamics.hpp`` in the wheel), so it
may disappear: then :func:`compute_projected_accelerations` runs instead,
automatically. That is the reference: with J = U Sigma V^T (SVD) of
numerical rank k (:data:`SINGULAR_RANK_TOLERANCE`), S = V[:, k:] an
orthonormal basis of ker J and a_p = -V_k Sigma_k^-1 U_k^T gamma the
least-norm solution of J a = -gamma, a = S nu_dot + a_p where

    S^T M S nu_dot = S^T (tau - h) - S^T M a_p

(the projection onto D = ker J, with S_dot nu = a_p). The tests hold both
equal. The projection accepts a J of lower row rank (rows that become
dependent at special configurations, as two coaxial wheels' lateral rows
do); Pinocchio's solve needs full row rank. The damping is 0: a damping
biases the accelerations (1e-10 gives about 1e-8).
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np
import pinocchio as pin

#: Singular values of J below this fraction of the largest are rounding at a
#: configuration where rows become dependent (they are ~1e-17 there, and
#: above 1e-3 of the largest at the robots' working configurations) [-].
SINGULAR_RANK_TOLERANCE = 1e-10


def _symmetric_mass_matrix(data: pin.Data) -> np.ndarray:
    """M from data, symmetric (crba fills its upper triangle)."""
    M = np.array(data.M)
    return np.triu(M) + np.triu(M, 1).T


def compute_projected_accelerations(
    model: pin.Model, data: pin.Data, tau: np.ndarray, J: np.ndarray, gamma: np.ndarray
) -> np.ndarray:
    r"""The joint acceleration a (nv,) by projection onto ker J, from M and h in ``data`` (see the module docstring).

    Args:
        model: The Pinocchio model.
        data: Its data, holding M (``pin.crba``) and h (``pin.nonLinearEffects``).
        tau: Generalized force (nv,).
        J: Constraint Jacobian (m, nv), of any row rank; dependent rows
            (singular values below :data:`SINGULAR_RANK_TOLERANCE`) get the
            least-norm treatment.
        gamma: Drift J_dot v (m,), so that J a = -gamma.
    """
    M = _symmetric_mass_matrix(data)
    h = np.asarray(data.nle)
    J = np.asarray(J, dtype=float)
    U, singular, vt = np.linalg.svd(J)
    k = int(np.sum(singular > SINGULAR_RANK_TOLERANCE * singular[0])) if singular.size else 0
    S = vt[k:].T  # orthonormal basis of ker J
    particular = -vt[:k].T @ ((U[:, :k].T @ np.asarray(gamma, dtype=float)) / singular[:k])
    nu_dot = np.linalg.solve(S.T @ M @ S, S.T @ (np.asarray(tau, dtype=float) - h) - S.T @ (M @ particular))
    return S @ nu_dot + particular


def _pinocchio_kkt() -> Callable[..., np.ndarray] | None:
    """Pinocchio's ``forwardDynamics(model, data, tau, J, gamma, damping)``, or None if this pin has none."""
    forward_dynamics = getattr(pin, "forwardDynamics", None)
    if forward_dynamics is None:
        return None
    model = pin.Model()
    model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "probe")
    model.appendBodyToJoint(1, pin.Inertia.FromSphere(1.0, 0.1), pin.SE3.Identity())
    data = model.createData()
    q, v = pin.neutral(model), np.zeros(1)
    pin.crba(model, data, q)
    pin.nonLinearEffects(model, data, q, v)
    try:
        forward_dynamics(model, data, np.zeros(1), np.zeros((0, 1)), np.zeros(0), 0.0)
    except Exception:  # the overload is gone or its signature changed: # noqa: BLE001
        return None
    return forward_dynamics


_KKT = _pinocchio_kkt()

#: Which solve :func:`compute_constrained_accelerations` runs: ``pinocchio``
#: (the KKT ``forwardDynamics``) or ``projection`` (this pin has no usable one).
KKT_BACKEND = "pinocchio" if _KKT is not None else "projection"


def compute_constrained_accelerations(
    model: pin.Model, data: pin.Data, tau: np.ndarray, J: np.ndarray, gamma: np.ndarray
) -> np.ndarray:
    """The joint acceleration a (nv,) of the constrained dynamics, from M and h already in ``data``.

    Pinocchio's KKT solve when this pin has it, else
    :func:`compute_projected_accelerations` (see the module docstring).

    Args:
        model: The Pinocchio model.
        data: Its data, holding M (``pin.crba``) and h (``pin.nonLinearEffects``).
        tau: Generalized force (nv,).
        J: Constraint Jacobian (m, nv), full row rank.
        gamma: Drift J_dot v (m,), so that J a = -gamma.
    """
    if _KKT is None:
        return compute_projected_accelerations(model, data, tau, J, gamma)
    return _KKT(model, data, tau, J, gamma, 0.0)


def bind_constrained_accelerations(model: pin.Model, data: pin.Data) -> Callable[..., np.ndarray]:
    """:func:`compute_constrained_accelerations` with ``model`` and ``data`` bound: ``solve(tau, J, gamma) -> a``.

    For loops that solve on one model and data many times: the bound call is
    Pinocchio's own (``functools.partial``, no Python frame between the caller
    and Pinocchio; its damping defaults to 0), or the projection when this pin
    has no usable KKT call. Which one is chosen when this is called.
    """
    if _KKT is None:
        return functools.partial(compute_projected_accelerations, model, data)
    return functools.partial(_KKT, model, data)


__all__ = [
    "KKT_BACKEND",
    "SINGULAR_RANK_TOLERANCE",
    "bind_constrained_accelerations",
    "compute_constrained_accelerations",
    "compute_projected_accelerations",
]
