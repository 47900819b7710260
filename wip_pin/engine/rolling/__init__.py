"""The general rolling engine: wheels from any URDF, exact rolling rows and drift, reduced dynamics.

See docs/rolling.md. This package imports only numpy, scipy, pinocchio and
:mod:`wip_pin.exceptions`.
"""

from wip_pin.engine.rolling.contacts import (
    compute_contact_heights,
    compute_contact_points,
    compute_contact_rows,
    compute_contact_rows_and_drift,
)
from wip_pin.engine.rolling.dynamics import (
    check_state,
    compute_energy,
    constraint_bias,
    constraint_matrix,
    constraint_matrix_and_bias,
    contact_forces,
    distribution_basis,
    forward_dynamics,
    kkt_forward_dynamics,
)
from wip_pin.engine.rolling.linearize import LinearSystem, linearize
from wip_pin.engine.rolling.manifold import RollingRun, project_to_manifold, project_velocity, simulate
from wip_pin.engine.rolling.model import RollingData, RollingModel, RowSelection, load_rolling_model
from wip_pin.engine.rolling.wheels import Wheel, WheelReport

__all__ = [
    "LinearSystem",
    "RollingData",
    "RollingModel",
    "RollingRun",
    "RowSelection",
    "Wheel",
    "WheelReport",
    "check_state",
    "compute_contact_heights",
    "compute_contact_points",
    "compute_contact_rows",
    "compute_contact_rows_and_drift",
    "compute_energy",
    "constraint_bias",
    "constraint_matrix",
    "constraint_matrix_and_bias",
    "contact_forces",
    "distribution_basis",
    "forward_dynamics",
    "kkt_forward_dynamics",
    "linearize",
    "load_rolling_model",
    "project_to_manifold",
    "project_velocity",
    "simulate",
]
