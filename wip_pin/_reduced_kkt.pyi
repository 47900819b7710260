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

def truth_batch(
    model: pin.Model,
    data: pin.Data,
    q: np.ndarray,
    v: np.ndarray,
    shifted: np.ndarray,
    left: int,
    right: int,
    axle: int,
    M: np.ndarray,
    h: np.ndarray,
    g: np.ndarray,
    potential: np.ndarray,
    centers: np.ndarray,
    center_velocities: np.ndarray,
    axle_velocity: np.ndarray,
    stencil: np.ndarray,
) -> None:
    """The Pinocchio loop of wip_pin.paper.truth.Truth, into preallocated arrays.

    Per state i of q (n, nq), v (n, nv), shifted (4, n, nq): crba, nonLinearEffects,
    computeGeneralizedGravity, forwardKinematics, computePotentialEnergy, the frames' placements
    and LOCAL_WORLD_ALIGNED velocities, crba at each shifted[k, i], into M (n, nv, nv), h, g (n, nv),
    potential (n,), centers, center_velocities (n, 2, 3), axle_velocity (n, 3), stencil
    (4, n, nv, nv): float64 C-contiguous arrays (outputs writable), ValueError otherwise.
    """

def energies_batch(
    model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray, kinetic: np.ndarray, potential: np.ndarray
) -> None:
    """Per state: forwardKinematics(q[i], v[i]), then kinetic[i] and potential[i] (float64 (n,))."""
