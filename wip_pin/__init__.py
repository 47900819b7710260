"""wip_pin: the wheeled inverted pendulum in Pinocchio, checked against the paper.

Public API (see the README for conventions)::

    params = WipParameters.default()
    wip = load_wip(params)                 # 6-DoF Pinocchio model
    wip.reduced_accelerations(alpha, alpha_dot, v, yaw_rate, tau_l, tau_r)
"""

from wip_pin.engine.constraints import (
    BASES,
    compute_constraint_drift,
    compute_constraint_matrix,
    compute_contact_kinematics,
    compute_contact_velocities,
    compute_distribution_basis,
)
from wip_pin.engine.coordinates import (
    WHEEL_ANGLE_CONVENTIONS,
    absolute_wheel_angle,
    build_configuration,
    paper_configuration,
    rates_from_velocity,
    relative_wheel_angle,
    velocity_from_rates,
)
from wip_pin.engine.dynamics import (
    ConstrainedDynamics,
    compute_constrained_dynamics,
    compute_energy,
    compute_kinetic_energy,
    compute_kkt_dynamics,
    compute_motor_power,
    compute_nonholonomic_momenta,
    compute_potential_energy,
    compute_reduced_mass_matrix,
)
from wip_pin.engine.model import WipModel, load_wip
from wip_pin.exceptions import (
    ChoiceError,
    ConstraintError,
    NotExpressibleError,
    OutputError,
    ParameterError,
    ParameterFileError,
    StateError,
    TrajectoryFileError,
    UrdfError,
    WipError,
)
from wip_pin.robot.parameters import WipParameters, load_parameters, save_parameters
from wip_pin.robot.urdf_reader import WipStructure, inspect_urdf, read_parameters
from wip_pin.robot.urdf_writer import build_urdf
from wip_pin.simulation.control import (
    LqrController,
    LqrWeights,
    SpeedProfile,
    ZeroTorque,
    compute_torque_limit,
    design_lqr,
    linearise_upright,
)
from wip_pin.simulation.invariants import RunInvariants, compute_run_invariants
from wip_pin.simulation.scenarios import (
    SCENARIOS,
    Scenario,
    ScenarioResult,
    evaluate_scenario,
    get_scenario,
    run_scenario,
)
from wip_pin.simulation.second_model import CorrectedCase2System, compare_with_case2
from wip_pin.simulation.simulate import InitialState, SimulationError, SimulationOptions, simulate
from wip_pin.simulation.trajectory import Trajectory, load_trajectory, save_trajectory

__version__ = "0.1.0"

__all__ = [
    "BASES",
    "SCENARIOS",
    "CorrectedCase2System",
    "InitialState",
    "LqrController",
    "LqrWeights",
    "RunInvariants",
    "Scenario",
    "ScenarioResult",
    "SimulationError",
    "SimulationOptions",
    "SpeedProfile",
    "Trajectory",
    "ZeroTorque",
    "compare_with_case2",
    "compute_run_invariants",
    "compute_torque_limit",
    "design_lqr",
    "evaluate_scenario",
    "get_scenario",
    "linearise_upright",
    "load_trajectory",
    "run_scenario",
    "save_trajectory",
    "simulate",
    "WHEEL_ANGLE_CONVENTIONS",
    "ChoiceError",
    "ConstrainedDynamics",
    "ConstraintError",
    "NotExpressibleError",
    "OutputError",
    "ParameterError",
    "ParameterFileError",
    "StateError",
    "TrajectoryFileError",
    "UrdfError",
    "WipError",
    "WipModel",
    "WipParameters",
    "WipStructure",
    "__version__",
    "absolute_wheel_angle",
    "build_configuration",
    "build_urdf",
    "compute_constrained_dynamics",
    "compute_constraint_drift",
    "compute_constraint_matrix",
    "compute_contact_kinematics",
    "compute_contact_velocities",
    "compute_distribution_basis",
    "compute_energy",
    "compute_kinetic_energy",
    "compute_kkt_dynamics",
    "compute_motor_power",
    "compute_nonholonomic_momenta",
    "compute_potential_energy",
    "compute_reduced_mass_matrix",
    "inspect_urdf",
    "load_parameters",
    "load_wip",
    "paper_configuration",
    "rates_from_velocity",
    "read_parameters",
    "relative_wheel_angle",
    "save_parameters",
    "velocity_from_rates",
]
