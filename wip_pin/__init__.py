"""wip_pin: the wheeled inverted pendulum in Pinocchio, checked against the paper.

Public API (see the README for conventions)::

    params = WipParameters.default()
    wip = load_wip(params)                 # 6-DoF Pinocchio model
    wip.reduced_accelerations(alpha, alpha_dot, v, yaw_rate, tau_l, tau_r)

The names below are loaded on first use (PEP 562): ``import wip_pin`` costs
nothing, and ``import wip_pin.engine.model`` does not load the simulator.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from wip_pin.lazy_exports import lazy_exports
from wip_pin.version import __version__

#: Where each public name lives.
_EXPORTS = {
    "BASES": "wip_pin.engine.constraints",
    "compute_constraint_drift": "wip_pin.engine.constraints",
    "compute_constraint_matrix": "wip_pin.engine.constraints",
    "compute_contact_kinematics": "wip_pin.engine.constraints",
    "compute_contact_velocities": "wip_pin.engine.constraints",
    "compute_distribution_basis": "wip_pin.engine.constraints",
    "WHEEL_ANGLE_CONVENTIONS": "wip_pin.engine.coordinates",
    "absolute_wheel_angle": "wip_pin.engine.coordinates",
    "build_configuration": "wip_pin.engine.coordinates",
    "paper_configuration": "wip_pin.engine.coordinates",
    "rates_from_velocity": "wip_pin.engine.coordinates",
    "relative_wheel_angle": "wip_pin.engine.coordinates",
    "velocity_from_rates": "wip_pin.engine.coordinates",
    "ConstrainedDynamics": "wip_pin.engine.dynamics",
    "compute_constrained_dynamics": "wip_pin.engine.dynamics",
    "compute_energy": "wip_pin.engine.dynamics",
    "compute_kinetic_energy": "wip_pin.engine.dynamics",
    "compute_kkt_dynamics": "wip_pin.engine.dynamics",
    "compute_motor_power": "wip_pin.engine.dynamics",
    "compute_nonholonomic_momenta": "wip_pin.engine.dynamics",
    "compute_potential_energy": "wip_pin.engine.dynamics",
    "compute_reduced_mass_matrix": "wip_pin.engine.dynamics",
    "WipModel": "wip_pin.engine.model",
    "load_wip": "wip_pin.engine.model",
    "ChoiceError": "wip_pin.exceptions",
    "ConstraintError": "wip_pin.exceptions",
    "NotExpressibleError": "wip_pin.exceptions",
    "OutputError": "wip_pin.exceptions",
    "ParameterError": "wip_pin.exceptions",
    "ParameterFileError": "wip_pin.exceptions",
    "StateError": "wip_pin.exceptions",
    "TrajectoryFileError": "wip_pin.exceptions",
    "UrdfError": "wip_pin.exceptions",
    "WipError": "wip_pin.exceptions",
    "WipParameters": "wip_pin.robot.parameters",
    "load_parameters": "wip_pin.robot.parameters",
    "save_parameters": "wip_pin.robot.parameters",
    "WipStructure": "wip_pin.robot.urdf_reader",
    "inspect_urdf": "wip_pin.robot.urdf_reader",
    "read_parameters": "wip_pin.robot.urdf_reader",
    "build_urdf": "wip_pin.robot.urdf_writer",
    "LqrController": "wip_pin.simulation.control",
    "LqrWeights": "wip_pin.simulation.control",
    "SpeedProfile": "wip_pin.simulation.control",
    "ZeroTorque": "wip_pin.simulation.control",
    "compute_torque_limit": "wip_pin.simulation.control",
    "design_lqr": "wip_pin.simulation.control",
    "linearise_upright": "wip_pin.simulation.control",
    "RunInvariants": "wip_pin.simulation.invariants",
    "compute_run_invariants": "wip_pin.simulation.invariants",
    "SCENARIOS": "wip_pin.simulation.scenarios",
    "Scenario": "wip_pin.simulation.scenarios",
    "ScenarioResult": "wip_pin.simulation.scenarios",
    "evaluate_scenario": "wip_pin.simulation.scenarios",
    "get_scenario": "wip_pin.simulation.scenarios",
    "run_scenario": "wip_pin.simulation.scenarios",
    "CorrectedCase2System": "wip_pin.simulation.second_model",
    "compare_with_case2": "wip_pin.simulation.second_model",
    "InitialState": "wip_pin.simulation.simulate",
    "SimulationError": "wip_pin.simulation.simulate",
    "SimulationOptions": "wip_pin.simulation.simulate",
    "simulate": "wip_pin.simulation.simulate",
    "Trajectory": "wip_pin.simulation.trajectory",
    "load_trajectory": "wip_pin.simulation.trajectory",
    "save_trajectory": "wip_pin.simulation.trajectory",
}

if TYPE_CHECKING:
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
    from wip_pin.engine.model import (
        WipModel,
        load_wip,
    )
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
    from wip_pin.robot.parameters import (
        WipParameters,
        load_parameters,
        save_parameters,
    )
    from wip_pin.robot.urdf_reader import (
        WipStructure,
        inspect_urdf,
        read_parameters,
    )
    from wip_pin.robot.urdf_writer import (
        build_urdf,
    )
    from wip_pin.simulation.control import (
        LqrController,
        LqrWeights,
        SpeedProfile,
        ZeroTorque,
        compute_torque_limit,
        design_lqr,
        linearise_upright,
    )
    from wip_pin.simulation.invariants import (
        RunInvariants,
        compute_run_invariants,
    )
    from wip_pin.simulation.scenarios import (
        SCENARIOS,
        Scenario,
        ScenarioResult,
        evaluate_scenario,
        get_scenario,
        run_scenario,
    )
    from wip_pin.simulation.second_model import (
        CorrectedCase2System,
        compare_with_case2,
    )
    from wip_pin.simulation.simulate import (
        InitialState,
        SimulationError,
        SimulationOptions,
        simulate,
    )
    from wip_pin.simulation.trajectory import (
        Trajectory,
        load_trajectory,
        save_trajectory,
    )


__getattr__, __dir__ = lazy_exports("wip_pin", _EXPORTS, globals())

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
