"""``wip-pin rolling``: the rolling constraints of any wheeled URDF, checked two ways, and a run on the ground."""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np
import pinocchio as pin

from wip_pin.atomic import atomic_output
from wip_pin.cli.common import check_output_targets, write_text_output
from wip_pin.engine.rolling import (
    RollingModel,
    RollingRun,
    compute_contact_heights,
    constraint_matrix,
    distribution_basis,
    forward_dynamics,
    kkt_forward_dynamics,
    load_rolling_model,
    project_to_manifold,
    simulate,
)
from wip_pin.engine.rolling.manifold import grounded_wheels
from wip_pin.engine.rolling.mobility import compute_mobility
from wip_pin.engine.rolling.model import ROOTS, starting_configuration
from wip_pin.exceptions import ConstraintError, StateError
from wip_pin.progress import ProgressBar
from wip_pin.robot.urdf_xml import read_urdf_text

#: Largest relative difference of the projection and KKT accelerations for the check to pass [-]:
#: two direct solves of the same well-conditioned system agree to ~1e-13.
KKT_AGREEMENT = 1e-10

#: Size of the random joint displacements of the checked states [rad or m].
STATE_SPREAD = 0.3

#: Damping ratio of the hold's PD (critical: no overshoot of the held joints) [-].
HOLD_DAMPING_RATIO = 1.0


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
            "projected and the KKT accelerations at random states on the contact manifold. With --simulate, "
            "then run the robot on the ground from its starting posture (every wheel on the ground, the root "
            "turned so that the first axle is horizontal) for --duration seconds: adaptive DOP853 with the "
            "configuration and velocity projected back onto the contact manifold every --dt; a wheel whose "
            "normal force turns negative (lift-off) ends the run with an error naming the wheel and the time. "
            "--out writes the run for 'wip-pin replay'. Exit status 0 when the two paths agree (and the run "
            "completed), 1 when they do not, 2 for bad input or a run that ended early."
        ),
        epilog=(
            "examples: wip-pin rolling --urdf disc.urdf --simulate --root-velocity 0,0,0,0,0,10 "
            "--duration 5 --out run.npz && wip-pin replay run.npz --html run.html | "
            "wip-pin rolling --urdf robot.urdf --root planar --simulate --torque hold --velocity "
            "wheel_left_joint=3 --velocity wheel_right_joint=3 --out run.npz"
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
    run_group = parser.add_argument_group("simulation (--simulate)")
    run_group.add_argument("--simulate", action="store_true", help="run the robot on the ground after the report")
    run_group.add_argument("--duration", type=float, default=5.0, metavar="T", help="length of the run [s] (default 5)")
    run_group.add_argument(
        "--dt", type=float, default=0.01, metavar="DT", help="output and projection interval [s] (default 0.01)"
    )
    run_group.add_argument(
        "--velocity",
        action="append",
        metavar="JOINT=RATE",
        help="initial rate of a one-DoF joint [rad/s or m/s] (repeatable). The initial velocity is the motion "
        "of D (rolling without slipping) closest to the rates given (least squares on them); the other "
        "joints follow with the smallest rates D allows: two wheel rates fix a differential drive's motion",
    )
    run_group.add_argument(
        "--root-velocity",
        metavar="V,...",
        help="initial velocity of the root joint in its own frame: 6 numbers for a free-flyer (vx, vy, vz [m/s], "
        "wx, wy, wz [rad/s]), 3 for a planar root (forward, lateral [m/s], yaw rate [rad/s])",
    )
    run_group.add_argument(
        "--torque",
        choices=("none", "hold"),
        default="none",
        help="none (default): no joint torque; hold: a PD holds every joint but the root and the wheels at its "
        "starting position, with the static torques of that posture as feed-forward; the wheels roll freely",
    )
    run_group.add_argument(
        "--hold-frequency",
        type=float,
        default=5.0,
        metavar="HZ",
        help="natural frequency of the hold's critically damped PD, per joint from its mass-matrix entry "
        "(default 5 Hz)",
    )
    run_group.add_argument(
        "--out",
        metavar="FILE",
        help="write the run as .npz (t, q, v, energy, normal_forces, urdf, root): 'wip-pin replay FILE' plays it",
    )
    shown = run_group.add_mutually_exclusive_group()
    shown.add_argument("--progress", dest="progress", action="store_true", default=None, help="always show progress")
    shown.add_argument("--no-progress", dest="progress", action="store_false", help="never show progress")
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


def _check_simulation_options(args: argparse.Namespace) -> None:
    """Refuse simulation options without --simulate, and bad times, before any work."""
    if not args.simulate:
        given = {
            "--out": args.out,
            "--velocity": args.velocity,
            "--root-velocity": args.root_velocity,
            "--torque": args.torque if args.torque != "none" else None,
        }
        for option, value in given.items():
            if value is not None:
                raise StateError(option, value, "nothing without --simulate (add --simulate to run the robot)")
        return
    for option, value in (("--duration", args.duration), ("--dt", args.dt), ("--hold-frequency", args.hold_frequency)):
        if not (math.isfinite(value) and value > 0.0):
            raise StateError(option, value, "a positive finite number")
    if args.dt > args.duration:
        raise StateError("--dt", args.dt, f"at most the duration ({args.duration:g} s)")


def _root_joint(rm: RollingModel) -> int | None:
    """The root joint added to the URDF (joint 1), or None with a fixed root."""
    return 1 if rm.root in ("free-flyer", "planar") else None


def initial_velocity(
    rm: RollingModel, q: np.ndarray, rates: list[str] | None, root_velocity: str | None
) -> tuple[np.ndarray, float]:
    """v0 in D at q (nv,) from ``--velocity JOINT=RATE`` items and ``--root-velocity``, and the fit's residual.

    The given components are matched as closely as D allows (least squares
    on them, v0 = S nu), the others follow with the least-norm nu: wheel
    rates alone fix a differential drive's motion. Nothing given: v0 = 0.

    Returns:
        (v0, largest |v0 - given| over the given components).

    Raises:
        StateError: An unknown or multi-DoF joint, a rate that is not a finite number, a root velocity of
            the wrong size.
    """
    model = rm.model
    v = np.zeros(model.nv)
    given = np.zeros(model.nv, dtype=bool)
    single = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nv == 1]
    for item in rates or []:
        name, _, text = item.partition("=")
        name = name.strip()
        if name not in single:
            if not single:
                raise StateError("--velocity", item, "nothing: the model has no one-DoF joint (see --root-velocity)")
            shown = ", ".join(single[:12]) + (", ..." if len(single) > 12 else "")
            raise StateError("--velocity", item, f"JOINT=RATE with JOINT a one-DoF joint of the model ({shown})")
        try:
            rate = float(text)
        except ValueError:
            rate = math.nan
        if not math.isfinite(rate):
            raise StateError("--velocity", item, "JOINT=RATE with RATE a finite number [rad/s or m/s]")
        v[model.joints[model.getJointId(name)].idx_v] = rate
        given[model.joints[model.getJointId(name)].idx_v] = True
    if root_velocity is not None:
        root = _root_joint(rm)
        if root is None:
            raise StateError("--root-velocity", root_velocity, "nothing: the root is fixed")
        size = model.joints[root].nv
        try:
            values = [float(x) for x in root_velocity.split(",")]
        except ValueError:
            values = []
        if len(values) != size or not all(math.isfinite(x) for x in values):
            expected = f"{size} comma-separated finite numbers ({rm.root} root)"
            raise StateError("--root-velocity", root_velocity, expected)
        start = model.joints[root].idx_v
        v[start : start + size] = values
        given[start : start + size] = True
    if not given.any():
        return v, 0.0
    S = distribution_basis(rm, rm.create_data(), q)
    v0 = S @ np.linalg.lstsq(S[given], v[given], rcond=None)[0]
    return v0, float(np.max(np.abs(v0[given] - v[given])))


def holding_torque(rm: RollingModel, q0: np.ndarray, frequency: float):
    """tau(t, q, v): a critically damped PD on every joint but the root and the wheels, about q0, plus feed-forward.

    The feed-forward is the static torque of those joints at q0: with the
    constraint forces A^T lambda, the least-squares solution of
    tau_held + A^T lambda = g(q0). Each joint's gains come from its
    mass-matrix diagonal entry m_ii at q0: kp = m_ii w^2, kd = 2 zeta m_ii w,
    w = 2 pi ``frequency``.
    """
    model = rm.model
    data = rm.create_data()
    root = _root_joint(rm)
    wheel_joints = {model.frames[w.frame_id].parentJoint for w in rm.wheels}
    held = [
        i
        for j in range(1, model.njoints)
        if j != root and j not in wheel_joints
        for i in range(model.joints[j].idx_v, model.joints[j].idx_v + model.joints[j].nv)
    ]
    if not held:
        raise StateError("--torque", "hold", "a robot with joints other than its root and wheels")
    A = constraint_matrix(rm, data, q0)
    gravity = pin.computeGeneralizedGravity(model, data.data, q0)
    actuation = np.zeros((model.nv, len(held)))
    actuation[held, range(len(held))] = 1.0
    solution = np.linalg.lstsq(np.hstack([actuation, A.T]), gravity, rcond=None)[0]
    feed_forward = actuation @ solution[: len(held)]
    M = pin.crba(model, data.data, q0)
    omega = 2.0 * math.pi * frequency
    inertia = np.diag(M)[held]
    kp, kd = inertia * omega**2, 2.0 * HOLD_DAMPING_RATIO * inertia * omega

    def torque(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        tau = feed_forward.copy()
        tau[held] -= kp * pin.difference(model, q0, q)[held] + kd * v[held]
        return tau

    return torque


def write_rolling_run(path: str, rm: RollingModel, run: RollingRun, urdf: str) -> None:
    """Write a run as the ``.npz`` that ``wip-pin replay`` reads (t, q, urdf, root), with v, energy and forces."""
    with atomic_output(path) as stream:
        np.savez(
            stream,
            kind=np.array("rolling"),
            urdf=np.array(urdf),
            root=np.array(rm.root),
            wheels=np.array([w.link for w in rm.wheels]),
            t=run.t,
            q=run.q,
            v=run.v,
            energy=run.energy,
            normal_forces=run.normal_forces,
        )


def _normal_force_line(rm: RollingModel, normal_forces: np.ndarray) -> str:
    """The smallest normal force of the wheels whose height row is kept (the others' weight is the root's)."""
    grounded = grounded_wheels(rm)
    if not grounded:
        return "normal forces: none (no contact-height row is kept: the root joint carries the weight)"
    return f"smallest normal force {float(np.min(normal_forces[:, grounded])):.6g} N"


def _simulate(
    args: argparse.Namespace, rm: RollingModel, q0: np.ndarray, v0: np.ndarray, misfit: float, torque
) -> None:
    print(
        f"simulating {args.duration:g} s (torque {args.torque}; adaptive DOP853, projected on the contact "
        f"manifold every {args.dt:g} s)...",
        file=sys.stderr,
    )
    with ProgressBar("simulate", total=args.duration, unit="s", enabled=args.progress) as bar:
        run = simulate(rm, q0, v0, args.duration, args.dt, torque=torque, progress=bar.update)
    data = rm.create_data()
    heights = max(float(np.max(np.abs(compute_contact_heights(rm.model, data.data, rm.wheels, q)))) for q in run.q)
    speeds = max(float(np.max(np.abs(constraint_matrix(rm, data, q) @ v))) for q, v in zip(run.q, run.v, strict=True))
    drift = float(np.max(np.abs(run.energy - run.energy[0])))
    scale = max(abs(float(run.energy[0])), 1e-300)
    lines = [
        f"initial velocity in D: the given rates matched to {misfit:.3g} (the others follow from D)",
        f"simulated {run.t[-1]:g} s: energy drift {drift:.3e} J ({drift / scale:.3e} relative), "
        f"contact heights <= {heights:.3e} m, rolling-row speeds <= {speeds:.3e} m/s",
        _normal_force_line(rm, run.normal_forces),
    ]
    print("\n".join(lines), file=sys.stderr if args.json == "-" else sys.stdout)
    if args.out:
        write_rolling_run(args.out, rm, run, read_urdf_text(args.urdf))
        print(f"wrote {args.out}", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    _check_simulation_options(args)
    if args.samples < 1:
        raise StateError("--samples", args.samples, "a positive number of states")
    if not math.isfinite(args.ground_height):
        raise StateError("--ground-height", args.ground_height, "a finite height [m]")
    check_output_targets(args, {"--json": args.json, "--out": args.out}, binary=("--out",))
    rm = load_rolling_model(
        args.urdf, wheels=parse_wheels(args.wheels), root=args.root, ground_height=args.ground_height
    )
    data = rm.create_data()
    q = project_to_manifold(rm, data, starting_configuration(rm.model, rm.wheels))
    if args.simulate:  # the run's inputs are refused before any report is printed
        v0, misfit = initial_velocity(rm, q, args.velocity, args.root_velocity)
        torque = holding_torque(rm, q, args.hold_frequency) if args.torque == "hold" else None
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
    if args.simulate:
        _simulate(args, rm, q, v0, misfit, torque)
    return 0 if ok else 1


__all__ = [
    "KKT_AGREEMENT",
    "add_parser",
    "compare_paths",
    "holding_torque",
    "initial_velocity",
    "parse_wheels",
    "run",
    "write_rolling_run",
]
