r"""True geometry of the constraints: one-forms, bases of D, horizontal lifts, curvature, frame kinematics.

Everything from Pinocchio (frame kinematics) and the core's constraint
matrix, expressed in the paper's coordinates with P(q) (q_dot = P v).
"""

from __future__ import annotations

import numpy as np

from wip_pin.engine.coordinates import V_FORWARD, V_LATERAL, V_PITCH
from wip_pin.paper.truth.quantity import quantity

#: A Gram determinant below this fraction of the product of the squared column
#: norms counts as rank deficient [-] (rounding gives ~1e-16 for independent columns).
RANK_GRAM_TOLERANCE = 1e-12


def covector(ctx, pin_covector: np.ndarray) -> np.ndarray:
    """Map a covector (N, 6) from Pinocchio's to the paper's coordinates: P^{-T} c."""
    return np.matmul(np.swapaxes(ctx.P_inv, 1, 2), pin_covector[..., None])[..., 0]


@quantity()
def true_wheel_velocities(ctx) -> np.ndarray:
    """World velocity (N, 2, 3) of the left and right wheel centres (Pinocchio) [m/s]."""
    return ctx.truth.wheel_center_velocities


@quantity()
def true_contact_points(ctx) -> np.ndarray:
    """World position (N, 2, 3) of the left and right contact points [m]."""
    return ctx.truth.wheel_centers - np.array([0.0, 0.0, ctx.truth.wip.wheel_radius])


@quantity()
def true_axle_velocity(ctx) -> np.ndarray:
    """World velocity (N, 3) of the axle midpoint (Pinocchio's frame kinematics) [m/s]."""
    return ctx.truth.axle_velocity


@quantity()
def true_body_velocity(ctx) -> np.ndarray:
    """Pinocchio's velocity v (N, 6) of the sampled state in D: its planar joint's is the body velocity."""
    return ctx.truth.v


@quantity()
def true_constraint_matrix(ctx) -> np.ndarray:
    """A (3, 6): the rolling constraints A v = 0 in Pinocchio's velocity coordinates (constant)."""
    return ctx.truth.A_pin


@quantity("wheel_angles")
def true_constraint_forms(ctx) -> np.ndarray:
    """Rolling constraint one-forms (N, 3, 6) in paper coordinates: A_pin P^{-1}."""
    return np.matmul(ctx.truth.A_pin, ctx.P_inv)


@quantity("wheel_angles")
def basis_case1(ctx) -> tuple[np.ndarray, np.ndarray]:
    """(S, E) of the case1 basis of D (r_dot = (alpha_dot, phi1_dot, phi2_dot)) for this reading's wheel angles."""
    return ctx.truth.basis("case1", ctx.reading.wheel_angles)


@quantity("wheel_angles")
def basis_case2(ctx) -> tuple[np.ndarray, np.ndarray]:
    """(S, E) of the case2 basis of D (alpha_dot, phi_dot, theta_dot) for this reading's wheel angles."""
    return ctx.truth.basis("case2", ctx.reading.wheel_angles)


@quantity("wheel_angles")
def true_horizontal_lifts(ctx) -> np.ndarray:
    """X_beta = P S_case1 e_beta (N, 6, 3): the lifts of d/dalpha, d/dphi1, d/dphi2."""
    S1, _ = ctx.basis_case1
    return np.matmul(ctx.P, S1)


@quantity("wheel_angles")
def true_horizontal_lifts_theta_derivative(ctx) -> np.ndarray:
    """dX_beta/dtheta = dP/dtheta S_case1 e_beta (N, 6, 3): the lifts depend on q through theta only."""
    S1, _ = ctx.basis_case1
    return np.matmul(ctx.dP, S1)


@quantity("wheel_angles")
def true_ehresmann(ctx) -> np.ndarray:
    """A^a_beta (N, 3, 3): rows (x, y, theta), columns (alpha, phi1, phi2); s_dot = -A r_dot."""
    return -ctx.true_horizontal_lifts[:, 0:3, :]


@quantity("wheel_angles")
def true_curvature(ctx) -> np.ndarray:
    r"""B^b_{beta gamma} (N, 3, 3, 3) = omega^b([X_beta, X_gamma]).

    The curvature of the constraint one-forms omega^b = ds^b + A^b_beta
    dr^beta, from the Lie bracket of the horizontal lifts, in the sign
    convention of Bloch et al. (B = -d omega on horizontal vectors), the
    one the paper's eq:2:1-3 are written in. The lifts depend on q only
    through theta (P(theta), S constant), so
    [X_beta, X_gamma]^b = dX_gamma^b/dtheta X_beta^theta - dX_beta^b/dtheta X_gamma^theta.
    """
    X = ctx.true_horizontal_lifts
    # states last, so that the products run along the states
    dX = np.ascontiguousarray(np.moveaxis(ctx.true_horizontal_lifts_theta_derivative[:, 0:3, :], 0, -1))
    theta_part = np.ascontiguousarray(X[:, 2, :].T)  # (3, N): theta component of each lift
    # lie[a, b, g, n] = dX[a, g, n] X^theta[b, n] - dX[a, b, n] X^theta[g, n] (one product each)
    lie = dX[:, None, :, :] * theta_part[None, :, None, :] - dX[:, :, None, :] * theta_part[None, None, :, :]
    return np.moveaxis(lie, -1, 0)  # (N, 3, 3, 3), a view of the states-last array


@quantity("wheel_angles")
def true_curvature_formula(ctx) -> np.ndarray:
    r"""The coordinate formula of the curvature with Pinocchio's A (3, 3, 3, N), states last.

    formula[a, b, g] = A^theta_b dA^a_g/dtheta - A^theta_g dA^a_b/dtheta: A
    depends on q only through theta, and its theta derivative is minus that
    of the lifts' (s, theta) rows.
    """
    A = ctx.true_ehresmann  # (N, 3, 3): rows x, y, theta
    dA_dtheta = -ctx.true_horizontal_lifts_theta_derivative[:, 0:3, :]
    A_theta = np.ascontiguousarray(A[:, 2, :].T)  # (3, N): A^theta_beta
    dA = np.ascontiguousarray(np.moveaxis(dA_dtheta, 0, -1))  # (3, 3, N): dA^a_gamma/dtheta
    first = A_theta[None, :, None, :] * dA[:, None, :, :]
    return first - A_theta[None, None, :, :] * dA[:, :, None, :]


def _det3(m: np.ndarray) -> np.ndarray:
    """Determinants of a stack of 3 x 3 matrices by cofactors.

    Rounding error ~1e-16 of the product of the magnitudes, far below the rank test's tolerance.
    """
    a, b, c = m[:, 0, 0], m[:, 0, 1], m[:, 0, 2]
    d, e, f = m[:, 1, 0], m[:, 1, 1], m[:, 1, 2]
    g, h, i = m[:, 2, 0], m[:, 2, 1], m[:, 2, 2]
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)


def compute_ranks(matrices: np.ndarray) -> np.ndarray:
    """Ranks of a stack of (n x k) matrices, n >= k: a Gram-determinant test, SVD where it is not full."""
    gram = np.matmul(np.ascontiguousarray(np.swapaxes(matrices, 1, 2)), matrices)
    norms = np.prod(np.einsum("nii->ni", gram), axis=1)
    det = _det3(gram) if gram.shape[1:] == (3, 3) else np.linalg.det(gram)
    full = det > RANK_GRAM_TOLERANCE * norms
    ranks = np.full(len(matrices), matrices.shape[2])
    if not np.all(full):
        ranks[~full] = np.linalg.matrix_rank(matrices[~full])
    return ranks


def compute_intersection_dimension(lifts: np.ndarray, orbit_axes: tuple[int, ...]) -> np.ndarray:
    r"""dim(span(lifts) n span of coordinate axes) per state.

    With O the coordinate axes ``orbit_axes``, rank([X | O]) = |O| + rank(X
    without the rows of O), so the dimension is rank(X) - rank(X without those rows).
    """
    others = [k for k in range(lifts.shape[1]) if k not in orbit_axes]
    return compute_ranks(lifts) - compute_ranks(lifts[:, others, :])


@quantity("wheel_angles")
def true_orbit_intersection_case1(ctx) -> np.ndarray:
    """dim(D n span{d/dx, d/dy, d/dtheta}) (N,) from Pinocchio's D."""
    return compute_intersection_dimension(ctx.true_horizontal_lifts, (0, 1, 2)).astype(float)


@quantity("wheel_angles")
def case2_embedding(ctx) -> np.ndarray:
    r"""W (6, 5): Pinocchio v from (alpha_dot, xi1, xi2, xi3, xi4) on the 5-D Case II space.

    xi1, xi2 move the axle midpoint (wheel angles of this reading held), xi3
    turns about it with phi fixed (wheels counter-rotating as the holonomic
    yaw relation of D demands: the case2 basis column of theta_dot), xi4
    turns both wheels, alpha_dot pitches with this reading's wheel angles held.
    """
    S2, _ = ctx.truth.basis("case2", "absolute")
    left, right = ctx.truth.wip.layout.wheel_v
    W = np.zeros((6, 5))
    W[V_PITCH, 0] = 1.0
    if ctx.reading.wheel_angles == "absolute":
        W[left, 0] = W[right, 0] = -1.0
    W[V_FORWARD, 1] = 1.0
    W[V_LATERAL, 2] = 1.0
    W[:, 3] = S2[:, 2]
    W[left, 4] = W[right, 4] = 1.0
    return W


@quantity("wheel_angles")
def true_case2_constraint_forms(ctx) -> np.ndarray:
    """A W (3, 5): the rolling constraints on the 5-D Case II space (constant)."""
    return ctx.truth.A_pin @ ctx.case2_embedding


@quantity("wheel_angles")
def true_case2_orbit_intersection(ctx) -> float:
    """dim(D n T Orb) on the 5-D Case II space (the orbit: every direction but alpha), from Pinocchio's D."""
    AW = ctx.true_case2_constraint_forms
    null = np.linalg.svd(AW)[2][np.linalg.matrix_rank(AW) :].T  # (5, 3) basis of D in w coordinates
    orbit = np.eye(5)[:, 1:]
    return float(np.linalg.matrix_rank(null) + 4 - np.linalg.matrix_rank(np.hstack([null, orbit])))


@quantity("wheel_angles")
def true_generators_5d(ctx):
    """(xi_1)_Q, (xi_2)_Q from Pinocchio (case2 basis columns) as 5-D paper rates (x, y, theta, alpha, phi)."""
    G = ctx.truth.generators  # (6, 2) Pinocchio velocities
    rates = np.matmul(ctx.P, G)  # (N, 6, 2) paper rates
    return [
        (rates[:, 0, k], rates[:, 1, k], rates[:, 2, k], rates[:, 3, k], 0.5 * (rates[:, 4, k] + rates[:, 5, k]))
        for k in range(2)
    ]
