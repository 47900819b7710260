r"""Degrees of mobility and steerability of a wheeled base (Campion, Bastin & d'Andrea-Novel 1996).

Campion et al. classify a wheeled mobile robot by two numbers:

* the degree of mobility delta_m, the dimension of the base's planar
  motions xi = (v_x, v_y, yaw rate) that the wheels allow at fixed steering
  angles. Their base is a rigid planar body, so here the other joints are
  held (every joint but the root and the wheels' spin joints) and so are
  the root's roll and pitch rates (a leaning bicycle's roll, Upkie's pitch):
  delta_m is the rank of E_xi S_base, E_xi the root's planar twist (the world
  x, y velocity of the root's origin and its yaw rate, from the root
  joint's LOCAL_WORLD_ALIGNED Jacobian) and S_base a basis of D with those
  rates at zero;
* the degree of steerability delta_s, the number of independently steered
  wheels; here the rank of the map from the non-root joints that are not a
  wheel's spin joint to the wheels' heading rates z . omega_wheel.

A differential-drive base is (2, 0), a car (1, 1), a bicycle (1, 1), an
omnidirectional base (3, 0). A fixed root has no base motion: (0, 0).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from wip_pin.engine.rolling.dynamics import distribution_basis
from wip_pin.engine.rolling.model import RollingData, RollingModel

#: Singular values below this do not count in the ranks [-]: the matrices
#: are of order one (an orthonormal S, unit joint axes) and rounding is ~1e-16.
MOBILITY_RANK_TOLERANCE = 1e-9


def _rank(matrix: np.ndarray) -> int:
    if matrix.size == 0:
        return 0
    singular = np.linalg.svd(matrix, compute_uv=False)
    return int(np.sum(singular > MOBILITY_RANK_TOLERANCE * max(float(singular[0]), 1.0)))


def compute_mobility(rm: RollingModel, data: RollingData, q: np.ndarray) -> tuple[int, int]:
    """(delta_m, delta_s) of the base at configuration q (see the module docstring)."""
    model, pdata = rm.model, data.data
    root = model.joints[1] if model.njoints > 1 else None
    if root is None or root.shortname() not in ("JointModelFreeFlyer", "JointModelPlanar"):
        return 0, 0
    S = distribution_basis(rm, data, q)
    pin.computeJointJacobians(model, pdata, q)
    pin.updateFramePlacements(model, pdata)
    J_root = pin.getJointJacobian(model, pdata, 1, pin.LOCAL_WORLD_ALIGNED)
    spin = {model.joints[w.joint_id].idx_v for w in rm.wheels if w.joint is not None}
    others = [i for i in range(root.nv, model.nv) if i not in spin]
    held = np.vstack([J_root[3:5], np.eye(model.nv)[others]]) @ S  # roll, pitch and the other joints
    _, singular, vt = np.linalg.svd(held)
    rank = int(np.sum(singular > MOBILITY_RANK_TOLERANCE * max(float(singular[0]) if singular.size else 0.0, 1.0)))
    S_base = S @ vt[rank:].T
    mobility = _rank(J_root[[0, 1, 5]] @ S_base)
    headings = np.array(
        [pin.getFrameJacobian(model, pdata, w.frame_id, pin.LOCAL_WORLD_ALIGNED)[5, others] for w in rm.wheels]
    )
    return mobility, _rank(headings)


__all__ = ["MOBILITY_RANK_TOLERANCE", "compute_mobility"]
