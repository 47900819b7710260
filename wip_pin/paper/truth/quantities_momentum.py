r"""True nonholonomic momenta, their rates, the nonholonomic connection and the reduced shape equation.

Case II: the momenta p = G^T M v with G the generators (xi_1)_Q, (xi_2)_Q
(Pinocchio's case2 basis columns), their rates along the true motion, the
connection and Gamma from the metric restricted to D (xi + Acal alpha_dot =
Gamma p), and the se(2) algebra from Pinocchio's motion cross product.
"""

from __future__ import annotations

import numpy as np

from wip_pin.engine.coordinates import V_FORWARD, V_LATERAL, V_YAW
from wip_pin.paper.truth.quantity import quantity
from wip_pin.paper.truth.se2 import bracket, coadjoint, compose, spatial_to_body


@quantity()
def true_p(ctx) -> np.ndarray:
    """(p1, p2) (N, 2) = <dL/dq_dot, (xi_i)_Q>, Pinocchio."""
    return ctx.truth.p


@quantity("torque")
def true_pdot(ctx) -> np.ndarray:
    """(p1_dot, p2_dot) (N, 2) along the true motion under this torque reading."""
    return ctx.truth.momentum_rates(ctx.true_accelerations)


@quantity("torque")
def true_generator_forces(ctx) -> tuple[np.ndarray, np.ndarray]:
    """<Q, (xi_1)_Q>, <Q, (xi_2)_Q> (N,) each: the motors' generalized force paired with the generators."""
    force = ctx.truth.generalized_force(ctx.reading.torque)
    return force @ ctx.truth.generators[:, 0], force @ ctx.truth.generators[:, 1]


@quantity("wheel_angles")
def true_connection(ctx) -> tuple[np.ndarray, np.ndarray]:
    r"""(Acal (N, 4), Gamma (N, 4, 2)) with xi + Acal alpha_dot = Gamma p on D.

    From the metric restricted to D in the case2 basis nu = (alpha_dot,
    phi_dot, theta_dot): p = K[1:3] nu, so (phi_dot, theta_dot) =
    K_gg^{-1} (p - K_ga alpha_dot), and xi = Xi nu.
    """
    K, _, _ = ctx.true_case2_metric
    S2, _ = ctx.basis_case2
    Xi = np.zeros((4, 3))
    Xi[0:3, :] = S2[[V_FORWARD, V_LATERAL, V_YAW], :]
    Xi[3, 1] = 1.0
    K_gg = K[:, 1:3, 1:3]
    K_ga = K[:, 1:3, 0]
    K_gg_inv = np.linalg.inv(K_gg)
    Gamma = np.matmul(Xi[:, 1:3], K_gg_inv)  # (4, 2) x (N, 2, 2)
    Acal = np.einsum("nig,ng->ni", Gamma, K_ga) - Xi[None, :, 0]
    return Acal, Gamma


@quantity("wheel_angles")
def true_omega(ctx) -> np.ndarray:
    """Omega = Gamma p (N, 4) with Pinocchio's Gamma and p."""
    _, Gamma = ctx.true_connection
    return np.einsum("nij,nj->ni", Gamma, ctx.true_p)


@quantity("wheel_angles")
def true_xi(ctx) -> np.ndarray:
    """Xi = (xi1, xi2, xi3, xi4) (N, 4): the state's body velocity and phi_dot."""
    return np.column_stack([ctx.xi1, ctx.xi2, ctx.xi3, ctx.xi4])


@quantity("wheel_angles")
def true_coadjoint_dl_dxi(ctx) -> np.ndarray:
    """ad*_xi dl/dxi (N, 4) at the state, dl/dxi from Pinocchio and ad* = -ad^T from its motion cross product."""
    return coadjoint(ctx.true_xi, ctx.true_dl_dxi)


@quantity("wheel_angles")
def true_shape_terms(ctx):
    """Pieces of the shape equation from Pinocchio's l_c(alpha, alpha_dot, p).

    Returns:
        (reduced pitch inertia, its alpha derivative, d/dalpha (1/2 p^T K_gg^-1 p),
        <ad*_xi dl/dxi, Acal>, <dl/dxi, d(Gamma p)/dalpha>, K_gg^-1).
    """
    K, dK, _ = ctx.true_case2_metric
    K_gg, K_ga, K_aa = K[:, 1:3, 1:3], K[:, 1:3, 0], K[:, 0, 0]
    dK_gg, dK_ga, dK_aa = dK[:, 1:3, 1:3], dK[:, 1:3, 0], dK[:, 0, 0]
    inv = np.linalg.inv(K_gg)
    x = np.einsum("nij,nj->ni", inv, K_ga)
    inertia = K_aa - np.einsum("ni,ni->n", K_ga, x)
    d_inertia = dK_aa - 2.0 * np.einsum("ni,ni->n", dK_ga, x) + np.einsum("ni,nij,nj->n", x, dK_gg, x)
    p = ctx.true_p
    y = np.einsum("nij,nj->ni", inv, p)
    d_kinetic_p = -0.5 * np.einsum("ni,nij,nj->n", y, dK_gg, y)  # d/dalpha (1/2 p^T K_gg^-1 p)
    Acal, Gamma = ctx.true_connection
    mu = ctx.true_dl_dxi
    coadjoint_term = np.einsum("ni,ni->n", coadjoint(ctx.true_xi, mu), Acal)
    # d(Gamma p)/dalpha = d(Xi K_gg^-1)/dalpha p = -Gamma dK_gg K_gg^-1 p
    d_gamma_p = -np.matmul(Gamma, np.matmul(dK_gg, y[..., None]))[..., 0]
    gamma_term = np.einsum("ni,ni->n", mu, d_gamma_p)
    return inertia, d_inertia, d_kinetic_p, coadjoint_term, gamma_term, inv


@quantity("wheel_angles", "torque")
def true_case2_reduced_force(ctx) -> np.ndarray:
    r"""\tilde Q_alpha = Q_alpha - K_ag K_gg^{-1} Q_g (N,): the motors' force on the shape at fixed p."""
    S2, _ = ctx.basis_case2
    force = ctx.truth.generalized_force(ctx.reading.torque) @ S2  # (alpha, phi, theta)
    K, _, _ = ctx.true_case2_metric
    inv = ctx.true_shape_terms[5]
    return force[:, 0] - np.einsum("ni,nij,nj->n", K[:, 1:3, 0], inv, force[:, 1:3])


@quantity()
def true_body_basis(ctx) -> np.ndarray:
    r"""e_i(r) = Ad_{g^-1} xi_i^q (N, 2, 4): body representation of the sections of S_q.

    xi_1^q = (r cos(theta), r sin(theta), 0, 1) (rolling) and xi_2^q = (y, -x, 1, 0)
    (turning about the axle midpoint), the sections' spatial twists under the
    action's parametrisation (rotation about the world origin).
    """
    x, y, theta = ctx.x, ctx.y, ctx.theta
    r = ctx.r
    g = np.column_stack([x, y, theta])
    one, zero = np.ones_like(x), np.zeros_like(x)
    first = spatial_to_body(g, np.column_stack([r * np.cos(theta), r * np.sin(theta), zero]))
    second = spatial_to_body(g, np.column_stack([y, -x, one]))
    return np.stack([np.column_stack([first, one]), np.column_stack([second, zero])], axis=1)


@quantity("wheel_angles")
def true_moment_pairings(ctx) -> np.ndarray:
    """<dl/dxi, [xi, e_k(r)]> (N, 2) from Pinocchio."""
    basis = ctx.true_body_basis
    mu = ctx.true_dl_dxi
    xi = ctx.true_xi
    pairings = np.empty((len(xi), 2))
    for k in range(2):
        product = bracket(xi[:, 0:3], basis[:, k, 0:3])
        pairings[:, k] = np.einsum("ni,ni->n", mu[:, 0:3], product)
    return pairings


@quantity()
def group_pair(ctx) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(g, h, gh) (N, 3) each: the sampled element g, a second element h, and their SE(2) product."""
    group = ctx.group
    g = group[:, 0:3]
    h = np.column_stack([group[:, 1], -group[:, 0], 0.5 * group[:, 2]])
    return g, h, compose(g, h)
