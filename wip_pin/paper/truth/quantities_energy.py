r"""True Lagrangians, their derivatives, and the metric restricted to D.

From Pinocchio's M, dM/dalpha, energies and generalized gravity, mapped to
the paper's coordinates (covectors with P^{-T}).
"""

from __future__ import annotations

import numpy as np

from wip_pin.paper.truth.quantities_geometry import covector
from wip_pin.paper.truth.quantity import quantity


@quantity()
def true_lagrangian_free(ctx) -> np.ndarray:
    """L(q, q_dot_f) - L(q_upright, 0) from Pinocchio's T and V [J]."""
    return ctx.truth.kinetic_free - ctx.truth.V


@quantity()
def true_lagrangian(ctx) -> np.ndarray:
    """L at the sampled state in D, minus its upright rest value [J]."""
    return ctx.truth.kinetic - ctx.truth.V


@quantity("wheel_angles")
def true_dV_dq(ctx) -> np.ndarray:
    """dV/dq (N, 6) in paper coordinates, from Pinocchio's generalized gravity."""
    return covector(ctx, ctx.truth.gravity_torque)


@quantity("wheel_angles")
def true_dL_dqdot(ctx) -> np.ndarray:
    """dL/dq_dot at the state in D (N, 6), paper coordinates: P^{-T} M v."""
    return covector(ctx, np.einsum("nij,nj->ni", ctx.truth.M, ctx.truth.v))


@quantity("wheel_angles")
def true_dL_dqdot_free(ctx) -> np.ndarray:
    """dL/dq_dot at the free velocity (N, 6), paper coordinates."""
    return covector(ctx, np.einsum("nij,nj->ni", ctx.truth.M, ctx.truth.sample.v_free))


@quantity("wheel_angles", "torque")
def true_generalized_force(ctx) -> np.ndarray:
    """The motor torques' generalized force (N, 6), paper coordinates."""
    return covector(ctx, ctx.truth.generalized_force(ctx.reading.torque))


def _restricted_metric(truth, basis) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    S, E = basis
    return np.matmul(np.matmul(S.T, truth.M), S), np.matmul(np.matmul(S.T, truth.dM), S), truth.v @ E.T


@quantity("wheel_angles")
def true_case1_metric(ctx) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(K, dK/dalpha, nu) of the metric restricted to D in the case1 basis: K = S^T M S (N, 3, 3), nu = E v."""
    return _restricted_metric(ctx.truth, ctx.basis_case1)


@quantity("wheel_angles")
def true_case2_metric(ctx) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(K, dK/dalpha, nu) of the metric restricted to D in the case2 basis (alpha_dot, phi_dot, theta_dot)."""
    return _restricted_metric(ctx.truth, ctx.basis_case2)


@quantity("wheel_angles", "torque")
def true_case1_nu_dot(ctx) -> np.ndarray:
    """nu_dot = E a (N, 3) in the case1 basis along the true motion (E constant)."""
    _, E = ctx.basis_case1
    return ctx.true_accelerations @ E.T


@quantity("wheel_angles", "torque")
def true_case1_generalized_force(ctx) -> np.ndarray:
    """Q_r = S_case1^T Q (N, 3): the motors' generalized force on r = (alpha, phi1, phi2)."""
    S1, _ = ctx.basis_case1
    return ctx.truth.generalized_force(ctx.reading.torque) @ S1


@quantity("wheel_angles")
def true_yaw_inertia(ctx) -> np.ndarray:
    """d^2 T / d theta_dot^2 (N,) in the paper's coordinates: column theta of P^{-1}, through M."""
    column = ctx.P_inv[:, :, 2]
    return np.einsum("ni,nij,nj->n", column, ctx.truth.M, column)


@quantity("wheel_angles")
def case2_metric(ctx) -> np.ndarray:
    """W^T M W (N, 5, 5): kinetic energy on the Case II space."""
    W = ctx.case2_embedding
    return np.matmul(np.matmul(W.T, ctx.truth.M), W)


@quantity("wheel_angles")
def true_dl_dxi(ctx) -> np.ndarray:
    """dl/dxi (N, 4) at the state in D: derivative of the reduced Lagrangian."""
    w = np.column_stack([ctx.alphadot, ctx.xi1, ctx.xi2, ctx.xi3, ctx.xi4])
    return np.einsum("nab,nb->na", ctx.case2_metric, w)[:, 1:5]


@quantity("wheel_angles")
def true_dl_dw_free(ctx) -> np.ndarray:
    """W^T M W w (N, 5) at the sample's Case II velocity w_free: dL/d(alpha_dot, xi1, xi2, xi3, xi4) there."""
    return np.einsum("nab,nb->na", ctx.case2_metric, ctx.truth.sample.w_free)


@quantity("wheel_angles")
def true_lagrangian_free_five(ctx) -> np.ndarray:
    """Pinocchio's L at the sample's Case II velocity w_free, minus its rest value [J]."""
    w = ctx.truth.sample.w_free
    kinetic = 0.5 * np.einsum("na,nab,nb->n", w, ctx.case2_metric, w)
    return kinetic - ctx.truth.V


@quantity("wheel_angles")
def true_dL_dqdot_free_five(ctx) -> tuple[np.ndarray, ...]:
    """Pinocchio's dL/dq_dot on the 5-D space at w_free, in (x_dot, y_dot, theta_dot, alpha_dot, phi_dot)."""
    dl_dw = ctx.true_dl_dw_free  # d/d(alpha_dot, xi1, xi2, xi3, xi4)
    ct, st = np.cos(ctx.theta), np.sin(ctx.theta)
    return (
        ct * dl_dw[:, 1] - st * dl_dw[:, 2],
        st * dl_dw[:, 1] + ct * dl_dw[:, 2],
        dl_dw[:, 3],
        dl_dw[:, 0],
        dl_dw[:, 4],
    )


@quantity("wheel_angles")
def true_reduced_el_motion_pieces(ctx):
    """(dK/dalpha nu alpha_dot, dL_c/dr, curvature term), each (N, 3): the pieces of eq:2:1-3 free of torques."""
    K, dK, nu = ctx.true_case1_metric
    metric_rate = np.matmul(dK, nu[..., None])[..., 0] * ctx.alphadot[:, None]
    dL_dr = np.zeros_like(nu)  # M and V do not depend on the wheel angles
    dL_dr[:, 0] = 0.5 * np.einsum("ni,nij,nj->n", nu, dK, nu) - ctx.true_dV_dq[:, 3]
    B = np.ascontiguousarray(ctx.true_curvature)  # states first in memory, as einsum sums it
    curvature = np.einsum("nb,nbkg,ng->nk", ctx.true_dL_dqdot[:, 0:3], B, nu)
    return metric_rate, dL_dr, curvature


@quantity("wheel_angles", "torque")
def true_reduced_el_pieces(ctx):
    """(d/dt dL_c/dr_dot (N, 3), dL_c/dr (N, 3), curvature term (N, 3)) from Pinocchio, shared by eq:2:1-3."""
    K, _, _ = ctx.true_case1_metric
    nu_dot = ctx.true_case1_nu_dot
    metric_rate, dL_dr, curvature = ctx.true_reduced_el_motion_pieces
    momentum_rate = metric_rate + np.matmul(K, nu_dot[..., None])[..., 0]
    return momentum_rate, dL_dr, curvature


@quantity("wheel_angles")
def true_lagrangian_five(ctx):
    """Pinocchio's L on the 5-D Case II space as a function of w (N, 5) = (alpha_dot, xi1..xi4), minus its rest value.

    For velocities the printed side builds (theorem1.l_Omega); [J].
    """
    metric, potential = ctx.case2_metric, ctx.truth.V

    def lagrangian(w: np.ndarray) -> np.ndarray:
        kinetic = 0.5 * np.einsum("na,nab,nb->n", w, metric, w)
        return kinetic - potential

    return lagrangian
