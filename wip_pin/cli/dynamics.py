"""``wip-pin dynamics``: reduced accelerations and momenta at one state."""

from __future__ import annotations

import argparse
import json

import numpy as np

from wip_pin.cli.common import add_robot_options, load_robot, robot_label
from wip_pin.engine.dynamics import (
    body_state,
    compute_constrained_dynamics,
    compute_energy,
    compute_nonholonomic_momenta,
)
from wip_pin.exceptions import StateError


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "dynamics",
        help="reduced accelerations and nonholonomic momenta at one state",
        description=(
            "Evaluate the Pinocchio reduced dynamics of the rolling WIP at one state: the accelerations "
            "(alpha_ddot, v_dot, theta_ddot), the nonholonomic momenta p1, p2 of the paper's Case II, "
            "the energy and the contact forces. Conventions: alpha > 0 tilts the COM forward, v is the "
            "axle midpoint's speed along the heading, the yaw rate is counter-clockwise seen from above, "
            "a positive motor torque drives its wheel forward (the body takes the reaction)."
        ),
    )
    add_robot_options(parser)
    parser.add_argument("--alpha", type=float, default=0.0, help="pitch alpha [rad] (default 0)")
    parser.add_argument("--alpha-dot", type=float, default=0.0, help="pitch rate [rad/s] (default 0)")
    parser.add_argument("--forward-velocity", type=float, default=0.0, help="forward speed v [m/s] (default 0)")
    parser.add_argument("--yaw-rate", type=float, default=0.0, help="yaw rate theta_dot [rad/s] (default 0)")
    parser.add_argument("--tau-left", type=float, default=0.0, help="left motor torque [N m] (default 0)")
    parser.add_argument("--tau-right", type=float, default=0.0, help="right motor torque [N m] (default 0)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    wip = load_robot(args)
    state = {
        "alpha": args.alpha,
        "alpha_dot": args.alpha_dot,
        "forward_velocity": args.forward_velocity,
        "yaw_rate": args.yaw_rate,
        "tau_left": args.tau_left,
        "tau_right": args.tau_right,
    }
    with np.errstate(all="ignore"):  # overflow is reported below as one error, not as warnings
        accelerations = wip.reduced_accelerations(**state)
        q, v = body_state(wip, args.alpha, args.alpha_dot, args.forward_velocity, args.yaw_rate)
        tau = np.array([args.tau_left, args.tau_right])
        forces = compute_constrained_dynamics(wip, q, v, tau).multipliers
        p1, p2 = compute_nonholonomic_momenta(wip, q, v)
        energy = compute_energy(wip, q, v)
    if not np.all(np.isfinite([*accelerations, *forces, p1, p2, energy])):
        name = max(state, key=lambda key: abs(state[key]))
        raise StateError(
            name, state[name], "a magnitude for which the dynamics stay finite (they overflow double precision here)"
        )
    forces_json = {
        "left_longitudinal": float(forces[0]),
        "right_longitudinal": float(forces[1]),
        "lateral": float(forces[2]),
    }
    result = {
        "robot": robot_label(args, wip),
        "state": state,
        "alpha_ddot": accelerations[0],
        "forward_acceleration": accelerations[1],
        "yaw_acceleration": accelerations[2],
        "p1": float(p1),
        "p2": float(p2),
        "energy": energy,
        "contact_forces": forces_json,
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    # the table's names are the JSON keys (contact forces as contact_forces.<key>)
    rows = [
        ("alpha_ddot", result["alpha_ddot"], "rad/s^2", "pitch acceleration"),
        ("forward_acceleration", result["forward_acceleration"], "m/s^2", "forward acceleration v_dot"),
        ("yaw_acceleration", result["yaw_acceleration"], "rad/s^2", "yaw acceleration theta_ddot"),
        ("p1", result["p1"], "kg m^2/s", "forward nonholonomic momentum (Case II)"),
        ("p2", result["p2"], "kg m^2/s", "yaw nonholonomic momentum (Case II)"),
        ("energy", result["energy"], "J", "mechanical energy (potential zero at the ground)"),
        *(
            (f"contact_forces.{key}", forces_json[key], "N", meaning)
            for key, meaning in (
                ("left_longitudinal", "longitudinal contact force, left wheel"),
                ("right_longitudinal", "longitudinal contact force, right wheel"),
                ("lateral", "lateral contact force, both wheels"),
            )
        ),
    ]
    width = max(len(row[0]) for row in rows)
    print(f"robot: {result['robot']}")
    print("state: " + ", ".join(f"{k} = {v:g}" for k, v in state.items()))
    for name, value, unit, meaning in rows:
        print(f"  {name:<{width}} {value: .9e}  {unit:<9} {meaning}")
    return 0
