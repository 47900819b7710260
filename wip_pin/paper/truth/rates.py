"""Maps between Pinocchio's velocity coordinates and the paper's coordinate rates, vectorised over states.

The paper's coordinates are (x, y, theta, alpha, phi1, phi2); Pinocchio's
velocity is (forward, lateral, yaw rate, pitch rate, wheel rates relative to
the body). The wheel angles are read in either convention (``absolute``:
measured from the heading frame; ``relative``: from the body).
"""

from __future__ import annotations

import numpy as np

from wip_pin.engine.coordinates import Q_ALPHA, V_FORWARD, V_LATERAL, V_PITCH, V_YAW


def rates_matrices(theta: np.ndarray, wheel_angles: str, layout) -> tuple[np.ndarray, np.ndarray]:
    """P(q) (N, 6, 6) with paper rates q_dot = P v, and dP/dtheta (N, 6, 6).

    Same map as :func:`wip_pin.engine.coordinates.rates_matrix`, vectorised.
    """
    n = theta.shape[0]
    c, s = np.cos(theta), np.sin(theta)
    P = np.zeros((n, 6, 6))
    dP = np.zeros((n, 6, 6))
    P[:, 0, V_FORWARD], P[:, 0, V_LATERAL] = c, -s
    P[:, 1, V_FORWARD], P[:, 1, V_LATERAL] = s, c
    dP[:, 0, V_FORWARD], dP[:, 0, V_LATERAL] = -s, -c
    dP[:, 1, V_FORWARD], dP[:, 1, V_LATERAL] = c, -s
    P[:, 2, V_YAW] = 1.0
    P[:, 3, V_PITCH] = 1.0
    for k, index in enumerate(layout.wheel_v):
        P[:, 4 + k, index] = 1.0
        if wheel_angles == "absolute":
            P[:, 4 + k, V_PITCH] = 1.0
    return P, dP


def rates_inverse(theta: np.ndarray, wheel_angles: str, layout) -> np.ndarray:
    """P(q)^{-1} (N, 6, 6): Pinocchio's v from the paper rates, v = P^{-1} q_dot.

    The inverse of :func:`rates_matrices`' P written out (the heading block is
    a rotation, whose inverse is its transpose), which LAPACK's batched
    inverse or solve would compute to rounding at a much higher cost.
    """
    n = theta.shape[0]
    c, s = np.cos(theta), np.sin(theta)
    inverse = np.zeros((n, 6, 6))
    inverse[:, V_FORWARD, 0], inverse[:, V_FORWARD, 1] = c, s
    inverse[:, V_LATERAL, 0], inverse[:, V_LATERAL, 1] = -s, c
    inverse[:, V_YAW, 2] = 1.0
    inverse[:, V_PITCH, 3] = 1.0
    for k, index in enumerate(layout.wheel_v):
        inverse[:, index, 4 + k] = 1.0
        if wheel_angles == "absolute":
            inverse[:, index, 3] = -1.0
    return inverse


def configurations_from_paper(layout, x, y, theta, alpha, phi1, phi2, wheel_angles: str) -> np.ndarray:
    """Pinocchio configurations (N, nq) from paper coordinates (vectorised build_configuration)."""
    n = np.shape(alpha)[0]
    q = np.zeros((n, layout.nq))
    q[:, 0], q[:, 1] = x, y
    q[:, 2], q[:, 3] = np.cos(theta), np.sin(theta)
    q[:, Q_ALPHA] = alpha
    for angle, index, size in zip((phi1, phi2), layout.wheel_q, layout.wheel_nq, strict=True):
        relative = angle - alpha if wheel_angles == "absolute" else angle
        if size == 2:
            q[:, index], q[:, index + 1] = np.cos(relative), np.sin(relative)
        else:
            q[:, index] = relative
    return q
