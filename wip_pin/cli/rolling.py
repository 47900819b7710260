"""``wip-pin rolling``: the rolling constraints of any wheeled URDF, checked two ways."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pinocchio as pin

from wip_pin.cli.common import check_output_targets, write_text_output
from wip_pin.engine.rolling import (
    RollingModel,
    distribution_basis,
    forward_dynamics,
    kkt_forward_dynamics,
    load_rolling_model,
    project_to_manifold,
)
from wip_pin.engine.rolling.mobility import compute_mobility
from wip_pin.engine.rolling.model import ROOTS, starting_configuration
from wip_pin.exceptions import ConstraintError, StateError

#: Largest relative difference of the projection and KKT accelerations for the check to pass [-]:
#: two direct solves of the same well-conditioned system agree to ~1e-13.
KKT_AGREEMENT = 1e-10

#: Size of the random joint displacements of the checked states [rad or m].
STATE_SPREAD = 0.3


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "rolling",
        help="rolling constraints, reduced dynamics and mobility of any wheeled URDF",
        description=(
            "Load a wheeled robot's URDF, find its wheels (links whose collision, else visual, geometry is a "
            "cylinder turning about its axis on a revolute or continuous joint, or a free-flying disc), build "
            "the rolling rows of each wheel (contact height, longitudinal and lateral no-slip at the contact "
            "point), keep the independent ones, and print the wheels found and rejected, the rows kept and why "
            "the others were dropped, the dimension of D = ker A, the base's degrees of mobility and "
            "steerability (Campion, Bastin & d'Andrea-Novel 1996), and the largest difference between the "
            "projected and the KKT accelerations at random states on the contact manifold. Exit status 0 when "
            "they agree, 1 when they do not, 2 for bad input."
        ),
    )
    parser.add_argument("--urdf", metavar="FILE", required=True, help="the robot's URDF")
    parser.add_argument(
        "--wheels",
        default="auto",
        metavar="auto|NAME[:RADIUS],...",
        help="'auto' (default: detect from cylinders), or comma-separated joint or link names, each with an "
        "optional radius in metres (NAME:RADIUS) for a wheel with no cylinder",
    )
    parser.add_argument("--root", default="free-flyer", choices=sorted(ROOTS), help="root joint (default free-flyer)")
    parser.add_argument("--ground-height", type=float, default=0.0, metavar="H", help="ground plane z = H [m]")
    parser.add_argument("--samples", type=int, default=100, metavar="N", help="random states checked (default 100)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random states (default 0)")
    parser.add_argument("--json", metavar="FILE", help="also write the results as JSON ('-' for standard output)")
    parser.set_defaults(func=run)


def parse_wheels(text: str) -> str | list[str | tuple[str, float]]:
    """``auto`` or the list of wheel names (with optional radii) of ``--wheels``."""
    if text.strip() == "auto":
        return "auto"
    wheels: list[str | tuple[str, float]] = []
    for item in text.split(","):
        name, _, radius = item.strip().partition(":")
        if not name:
            raise StateError("--wheels", text, "'auto' or comma-separated NAME[:RADIUS] items")
        if radius:
            try:
                value = float(radius)
            except ValueError:
                value = math.nan
            if not (math.isfinite(value) and value > 0.0):
                raise StateError("--wheels", item, "a radius that is a positive number of metres (NAME:0.1)")
            wheels.append((name, value))
        else:
            wheels.append(name)
    return wheels


def compare_paths(rm: RollingModel, samples: int, seed: int) -> float:
    """Largest |projection - KKT| / max|KKT| over random states on the contact manifold."""
    data = rm.create_data()
    rng = np.random.default_rng(seed)
    start = project_to_manifold(rm, data, starting_configuration(rm.model, rm.wheels))
    worst = 0.0
    for _ in range(samples):
        q = project_to_manifold(rm, data, pin.integrate(rm.model, start, STATE_SPREAD * rng.normal(size=rm.model.nv)))
        S = distribution_basis(rm, data, q)
        v = S @ rng.normal(size=S.shape[1])
        tau = rng.normal(size=rm.model.nv)
        projected = forward_dynamics(rm, data, q, v, tau)
        kkt, _ = kkt_forward_dynamics(rm, data, q, v, tau)
        if not (np.all(np.isfinite(projected)) and np.all(np.isfinite(kkt))):
            raise ConstraintError("the accelerations are not finite at a random state on the contact manifold")
        worst = max(worst, float(np.max(np.abs(projected - kkt)) / max(float(np.max(np.abs(kkt))), 1e-300)))
    return worst


def run(args: argparse.Namespace) -> int:
    if args.samples < 1:
        raise StateError("--samples", args.samples, "a positive number of states")
    if not math.isfinite(args.ground_height):
        raise StateError("--ground-height", args.ground_height, "a finite height [m]")
    check_output_targets(args, {"--json": args.json})
    rm = load_rolling_model(
        args.urdf, wheels=parse_wheels(args.wheels), root=args.root, ground_height=args.ground_height
    )
    data = rm.create_data()
    q = project_to_manifold(rm, data, starting_configuration(rm.model, rm.wheels))
    mobility, steerability = compute_mobility(rm, data, q)
    error = compare_paths(rm, args.samples, args.seed)
    ok = error <= KKT_AGREEMENT
    lines = [f"{args.urdf}: root {rm.root}, nq {rm.model.nq}, nv {rm.model.nv}"]
    lines += rm.report.lines()
    lines += [f"row kept: {label}" for label in rm.rows.kept_labels()]
    lines += [f"row dropped: {label}: {reason}" for label, reason in rm.rows.dropped]
    lines += [
        f"rank of A: {rm.rank}; dimension of D: {rm.dimension_of_D}",
        f"degree of mobility {mobility}, degree of steerability {steerability} (Campion et al. 1996)",
        f"projection vs KKT at {args.samples} random states: max relative difference {error:.3g} "
        f"({'agree' if ok else 'DISAGREE'}, tolerance {KKT_AGREEMENT:g})",
    ]
    if args.json != "-":
        print("\n".join(lines))
    if args.json:
        report = {
            "urdf": str(args.urdf),
            "root": rm.root,
            "nv": rm.model.nv,
            "wheels": [{"link": w.link, "joint": w.joint, "radius": w.radius} for w in rm.wheels],
            "rejected": [{"link": link, "reason": reason} for link, reason in rm.report.rejected],
            "rows_kept": rm.rows.kept_labels(),
            "rows_dropped": [{"row": label, "reason": reason} for label, reason in rm.rows.dropped],
            "rank": rm.rank,
            "dimension_of_D": rm.dimension_of_D,
            "degree_of_mobility": mobility,
            "degree_of_steerability": steerability,
            "samples": args.samples,
            "kkt_vs_projection_max_rel_error": error,
        }
        write_text_output(args, args.json, json.dumps(report, indent=2) + "\n")
    return 0 if ok else 1


__all__ = ["KKT_AGREEMENT", "add_parser", "compare_paths", "parse_wheels", "run"]
