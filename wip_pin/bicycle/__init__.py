"""The Whipple bicycle from a URDF, through the general rolling engine (Meijaard et al. 2007 benchmark).

States are in Moore's coordinates (q1..q8: rear contact x, y, yaw, roll,
pitch, rear wheel angle, steer, front wheel angle; u = q_dot)::

    bike = load_whipple(WhippleParameters.benchmark())
    q, u, u_dot = bike.moore_state(yaw=0.0, roll=0.01, steer=0.0, roll_rate=0.0,
                                   rear_wheel_rate=-5.0 / 0.3, steer_rate=0.0)
    matrices = compute_canonical_matrices(bike)    # M, C1, K0, K2
    critical_speeds(matrices).weave                # 4.2923825363...
"""

from wip_pin.bicycle.benchmark import (
    CanonicalMatrices,
    CriticalSpeeds,
    compute_canonical_matrices,
    compute_critical_speeds,
    critical_speeds,
    eigenvalues,
)
from wip_pin.bicycle.model import WhippleModel, load_whipple
from wip_pin.bicycle.parameters import (
    UNITS,
    WhippleParameters,
    load_whipple_parameters,
    save_whipple_parameters,
)
from wip_pin.bicycle.simulate import BicycleRun, simulate_from_moore, simulate_whipple
from wip_pin.bicycle.urdf import build_whipple_urdf, read_whipple_parameters

__all__ = [
    "UNITS",
    "BicycleRun",
    "CanonicalMatrices",
    "CriticalSpeeds",
    "WhippleModel",
    "WhippleParameters",
    "build_whipple_urdf",
    "compute_canonical_matrices",
    "compute_critical_speeds",
    "critical_speeds",
    "eigenvalues",
    "load_whipple",
    "load_whipple_parameters",
    "read_whipple_parameters",
    "save_whipple_parameters",
    "simulate_from_moore",
    "simulate_whipple",
]
