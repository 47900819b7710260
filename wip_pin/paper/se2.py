r"""SE(2) group operations, vectorised over states.

Used on the truth side for the paper's group-theoretic statements. They are
the planar restriction of Pinocchio's SE3 product and action, and the tests
compare them with ``pin.SE3`` element by element (tests/test_paper_truth.py).
An element g = (x, y, theta) is the planar pose; a twist (vx, vy, omega) in
the spatial representation of the paper's action (rotation about the world
origin) has body representation Ad_{g^-1}: (R^T (v + omega z x p), omega).
"""

from __future__ import annotations

import numpy as np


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
