r"""SE(2) group operations and its Lie algebra, vectorised over states.

Used on the truth side for the paper's group-theoretic statements. The
group operations are the planar restriction of Pinocchio's SE3 product and
action (the tests compare them with ``pin.SE3`` element by element); the
bracket comes from Pinocchio's motion cross product.

An element g = (x, y, theta) is the planar pose; a twist (vx, vy, omega) in
the spatial representation of the paper's action (rotation about the world
origin) has body representation Ad_{g^-1}: (R^T (v + omega z x p), omega).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def compose(g: np.ndarray, h: np.ndarray) -> np.ndarray:
    """G h for elements (N, 3) = (x, y, theta): (R_g t_h + t_g, theta_g + theta_h), angle wrapped."""
    c, s = np.cos(g[:, 2]), np.sin(g[:, 2])
    x = c * h[:, 0] - s * h[:, 1] + g[:, 0]
    y = s * h[:, 0] + c * h[:, 1] + g[:, 1]
    theta = np.angle(np.exp(1j * (g[:, 2] + h[:, 2])))
    return np.column_stack([x, y, theta])


def spatial_to_body(g: np.ndarray, twist: np.ndarray) -> np.ndarray:
    """Ad_{g^-1} of spatial twists (N, 3) = (vx, vy, omega) at poses g (N, 3)."""
    c, s = np.cos(g[:, 2]), np.sin(g[:, 2])
    vx = twist[:, 0] - twist[:, 2] * g[:, 1]
    vy = twist[:, 1] + twist[:, 2] * g[:, 0]
    return np.column_stack([c * vx + s * vy, -s * vx + c * vy, twist[:, 2]])


def structure_constants() -> np.ndarray:
    r"""C[i, j, k] with [e_i, e_j] = C[i, j, k] e_k on se(2) (basis: forward, lateral, yaw).

    From Pinocchio's spatial algebra: se(2) sits in se(3) as Motion(linear=(v1, v2, 0),
    angular=(0, 0, w)) and the bracket is the motion cross product.
    """
    basis = [
        pin.Motion(np.array([1.0, 0.0, 0.0]), np.zeros(3)),
        pin.Motion(np.array([0.0, 1.0, 0.0]), np.zeros(3)),
        pin.Motion(np.zeros(3), np.array([0.0, 0.0, 1.0])),
    ]
    C = np.zeros((3, 3, 3))
    for i, a in enumerate(basis):
        for j, b in enumerate(basis):
            bracket = a.cross(b)
            C[i, j] = [bracket.linear[0], bracket.linear[1], bracket.angular[2]]
    return C


_C = structure_constants()
#: Nonzero structure constants (i, j, k, C[i, j, k]): the bracket is a sum over these few.
_C_TERMS = tuple((i, j, k, float(_C[i, j, k])) for i, j, k in zip(*np.nonzero(_C), strict=True))


def bracket(xi: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """[xi, eta] on se(2) (N, 3) from Pinocchio's structure constants."""
    out = np.zeros((xi.shape[0], 3))
    for i, j, k, value in _C_TERMS:
        out[:, k] += value * xi[:, i] * eta[:, j]
    return out


def coadjoint(xi: np.ndarray, mu: np.ndarray) -> np.ndarray:
    r"""ad*_xi mu = -(ad_xi)^T mu on se(2) x R (N, 4), ad from Pinocchio's structure constants.

    With the sign convention under which the paper's first two components
    read (-mu_2 xi_3, mu_1 xi_3); the R factor is abelian (component 0).
    """
    out = np.zeros_like(mu)
    for i, j, k, value in _C_TERMS:  # (ad_xi)_{kj} = sum_i xi_i C[i, j, k]
        out[:, j] -= value * xi[:, i] * mu[:, k]
    return out
