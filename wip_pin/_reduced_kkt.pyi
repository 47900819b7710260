"""Interface of the compiled evaluator built from _reduced_kkt.cpp (see wip_pin/compiled.py)."""

from collections.abc import Callable

import numpy as np
import pinocchio as pin

#: The pinocchio version the module was compiled against.
PINOCCHIO_VERSION: str
#: The Eigen version it was compiled with.
EIGEN_VERSION: str

def bind(
    model: pin.Model,
    data: pin.Data,
    S: np.ndarray,
    A: np.ndarray,
    wheel_slots: tuple[int, ...],
    nu_index: tuple[int, ...],
    velocity: np.ndarray,
) -> Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
    """accelerations(q, nu, tau) -> nu_dot (3,) on these objects; writes S nu into velocity."""
