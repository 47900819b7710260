"""``wip-pin simulate``: closed-loop or free runs on the full Pinocchio dynamics, with a summary."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from wip_pin.atomic import atomic_outputs
from wip_pin.cli.common import add_robot_options, check_output_path, check_output_targets, load_robot, robot_label
from wip_pin.cli.controllers import build_custom_controller, is_custom, parse_weights
from wip_pin.exceptions import StateError
from wip_pin.progress import ProgressBar
from wip_pin.simulation.control import check_torque_limit, compute_torque_limit
from wip_pin.simulation.invariants import RunInvariants
from wip_pin.simulation.scenarios import SCENARIOS, Scenario, ScenarioResult, free_scenario, get_scenario, run_scenario
from wip_pin.simulation.simulate import (
    DEFAULT_ATOL,
    DEFAULT_DT,
    DEFAULT_RTOL,
    INTEGRATORS,
    MAX_SAMPLES,
    SimulationOptions,
)
from wip_pin.simulation.trajectory import Trajectory, trajectory_format, write_trajectory

#: Defaults of a free run (no --scenario).
DEFAULT_ALPHA0 = 0.1  # [rad]
DEFAULT_DURATION = 5.0  # [s]

#: Options that describe a free run and so cannot be combined with --scenario.
_FREE_RUN_OPTIONS = ("alpha0", "duration", "controller", "v_ref", "yaw_rate_ref")


def add_parser(subparsers) -> None:
    scenario_lines = "\n".join(f"  {name:<13} {s.description}" for name, s in SCENARIOS.items())
    parser = subparsers.add_parser(
        "simulate",
        help="simulate the WIP (LQR scenarios or free runs) and report invariants and tracking figures",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=(
            "Integrate the rolling WIP on its Pinocchio reduced dynamics (with x, y, heading and wheel\n"
            "angles reconstructed), under an LQR that keeps alpha = 0 while tracking a forward speed and a\n"
            "yaw rate, or with no control. Every run reports its invariants (energy balance, contact-point\n"
            "speed, momentum equations); a scenario also reports settling time, steady-state tracking\n"
            "error and peak torque and checks them against its stated figures (exit 1 if one is missed).\n"
            "A run that tips the body onto the ground stops there, and the trajectory up to then is kept.\n\n"
            "Scenarios:\n" + scenario_lines
        ),
        epilog=(
            "examples:\n"
            "  wip-pin simulate --scenario recover --plot recover.png\n"
            "  wip-pin simulate --alpha0 0.3 --controller none --duration 60 --out fall.npz\n"
            "  wip-pin simulate --scenario figure_eight --integrator adaptive --rtol 1e-8 --out eight.npz"
        ),
    )
    add_robot_options(parser)
    what = parser.add_argument_group("what to run (a scenario, or a free run)")
    what.add_argument("--scenario", metavar="NAME", help=f"a built-in scenario: {', '.join(SCENARIOS)}")
    what.add_argument(
        "--alpha0", type=float, metavar="RAD", help=f"free run: initial tilt [rad] (default {DEFAULT_ALPHA0})"
    )
    what.add_argument(
        "--duration", type=float, metavar="SECONDS", help=f"free run: simulated time [s] (default {DEFAULT_DURATION})"
    )
    what.add_argument(
        "--controller",
        metavar="lqr|none|MODULE:CLASS",
        help="free run: controller (default lqr); MODULE:CLASS is a class of your own, built as "
        "CLASS(wip=..., torque_limit=..., reference=...), with name, torque(t, alpha, nu) and describe() "
        "(the Controller protocol in the README); MODULE is imported from the working directory first",
    )
    what.add_argument(
        "--lqr-weight",
        action="append",
        metavar="NAME=VALUE",
        help="a Bryson weight of the LQR, repeatable: the largest acceptable excursion of alpha [rad], "
        "alpha_dot [rad/s], forward_velocity [m/s], yaw_rate [rad/s], or torque_fraction (of the limit) "
        "(defaults 0.1, 2, 0.2, 1, 1)",
    )
    what.add_argument(
        "--v-ref", type=float, metavar="M_PER_S", help="free run: commanded forward speed [m/s] (default 0)"
    )
    what.add_argument(
        "--yaw-rate-ref", type=float, metavar="RAD_PER_S", help="free run: commanded yaw rate [rad/s] (default 0)"
    )
    how = parser.add_argument_group("integration")
    how.add_argument(
        "--integrator",
        default="rk4",
        metavar="|".join(INTEGRATORS),
        help="fixed-step RK4, or scipy's adaptive DOP853 (default rk4)",
    )
    how.add_argument(
        "--dt",
        type=float,
        metavar="SECONDS",
        default=DEFAULT_DT,
        help=f"RK4 step / adaptive sample interval [s] (default {DEFAULT_DT})",
    )
    how.add_argument(
        "--rtol", type=float, default=DEFAULT_RTOL, help=f"adaptive relative tolerance (default {DEFAULT_RTOL})"
    )
    how.add_argument(
        "--atol", type=float, default=DEFAULT_ATOL, help=f"adaptive absolute tolerance (default {DEFAULT_ATOL})"
    )
    how.add_argument(
        "--torque-limit",
        type=float,
        metavar="N_M",
        help="per-motor torque limit [N m] (default: half the torque that holds the body still at 0.5 rad)",
    )
    out = parser.add_argument_group("output")
    out.add_argument(
        "--out",
        metavar="FILE.npz|FILE.csv",
        help="write the trajectory: .npz (wip_pin format, replayable) or .csv (the samples, one row each)",
    )
    out.add_argument(
        "--plot",
        metavar="FILE.png",
        help="write a figure of alpha, v, yaw rate, torques, energy, p, path (.png, .jpg, .pdf or .svg)",
    )
    out.add_argument(
        "--html", metavar="FILE.html", help="write a standalone HTML replay (plays from file://, no server)"
    )
    out.add_argument("--json", action="store_true", help="print the summary as JSON instead of a table")
    how.add_argument(
        "--no-crosscheck",
        dest="crosscheck",
        action="store_false",
        help="skip the second run on the paper's corrected Case II equations (done by default when the robot "
        "is expressible as WipParameters)",
    )
    progress = out.add_mutually_exclusive_group()
    progress.add_argument(
        "--progress", dest="progress", action="store_true", default=None, help="always show progress on stderr"
    )
    progress.add_argument("--no-progress", dest="progress", action="store_false", help="never show progress")
    parser.set_defaults(func=run)


def select_scenario(args: argparse.Namespace) -> Scenario:
    """The scenario named by --scenario, or a free run from the free-run options."""
    if args.scenario is not None:
        for name in _FREE_RUN_OPTIONS:
            if getattr(args, name) is not None:
                raise StateError(
                    "--" + name.replace("_", "-"),
                    getattr(args, name),
                    f"no value with --scenario (scenario '{args.scenario}' sets it)",
                )
        return get_scenario(args.scenario)
    custom = is_custom(args.controller)
    scenario = free_scenario(
        DEFAULT_ALPHA0 if args.alpha0 is None else args.alpha0,
        DEFAULT_DURATION if args.duration is None else args.duration,
        "lqr" if args.controller is None or custom else args.controller,
        0.0 if args.v_ref is None else args.v_ref,
        0.0 if args.yaw_rate_ref is None else args.yaw_rate_ref,
    )
    if custom:
        description = scenario.description.replace("controller lqr", f"controller {args.controller}")
        scenario = dataclasses.replace(scenario, controller=args.controller, description=description)
    return scenario


def check_outputs(args: argparse.Namespace) -> None:
    """Refuse unusable output paths and formats before the run, not after it."""
    check_output_targets(
        args, {"--out": args.out, "--plot": args.plot, "--html": args.html}, binary=("--out", "--plot", "--html")
    )
    if args.out:
        trajectory_format(args.out)
    if args.plot:
        from wip_pin.simulation.plotting import plot_format

        plot_format(args.plot)


def check_html_robot(args: argparse.Namespace, wip) -> None:
    """Load the visual geometry --html needs before the run, so a bad mesh fails before any work."""
    if args.html:
        from wip_pin.viewer.scene import build_visual_model

        build_visual_model(wip)


def write_outputs(args: argparse.Namespace, trajectory: Trajectory, wip=None) -> None:
    """Write --out, --plot and --html: all of them or none.

    Everything is rendered first (the replay page, the figure), then written
    beside its target and renamed over it only once every file is on disk.
    """
    writers: list[tuple[str, Callable[[BinaryIO], None]]] = []
    if args.out:
        file_format = trajectory_format(args.out)
        writers.append((args.out, lambda stream: write_trajectory(trajectory, stream, file_format)))
    if args.plot:
        from wip_pin.simulation.plotting import build_figure, plot_format

        figure, figure_format = build_figure(trajectory), plot_format(args.plot)
        writers.append((args.plot, lambda stream: figure.savefig(stream, format=figure_format)))
    if args.html:
        from wip_pin.viewer.export import build_html

        page = build_html(trajectory, wip=wip, title=f"WIP replay: {Path(args.html).name}").encode("utf-8")

        def write_page(stream: BinaryIO) -> None:
            stream.write(page)

        writers.append((args.html, write_page))
    if not writers:
        return
    paths = [check_output_path(args, path) for path, _ in writers]
    with atomic_outputs(paths) as streams:  # type: ignore[arg-type]
        for (_, write), stream in zip(writers, streams, strict=True):
            write(stream)
    for path, _ in writers:
        print(f"wrote {path}", file=sys.stderr)


#: Free-run fields of the library's errors, as the options that set them.
_OPTION_NAMES = {
    "alpha": "--alpha0",
    "duration": "--duration",
    "dt": "--dt",
    "rtol": "--rtol",
    "atol": "--atol",
    "torque_limit": "--torque-limit",
    "reference.forward_velocity": "--v-ref",
    "reference.yaw_rate": "--yaw-rate-ref",
}


def _as_option(exc: StateError, args: argparse.Namespace) -> StateError:
    """The error naming the command-line option that set the value (defaults and scenarios keep their names)."""
    given = {"alpha": args.alpha0, "duration": args.duration, "reference.forward_velocity": args.v_ref}
    given["reference.yaw_rate"] = args.yaw_rate_ref
    if exc.field in given and given[exc.field] is None:
        return exc
    option = _OPTION_NAMES.get(exc.field)
    return exc if option is None else StateError(option, exc.value, exc.expected)


#: Largest step accepted, as a fraction of the robot's pendulum time sqrt(b / g)
#: (b the axle-to-COM distance) [-]. RK4 resolves a motion in four or more
#: steps per time constant; a longer step reports numbers that are not the
#: robot's motion (alpha of 1e28 rad after one step), so it is refused.
MAX_STEP_FRACTION = 0.25

#: Largest torque limit accepted, as a multiple of the robot's default limit
#: [-]. Far above any motor, and far below what overflows the dynamics.
MAX_TORQUE_LIMIT_FACTOR = 1e6


def check_steps(args: argparse.Namespace, scenario: Scenario) -> None:
    """Name the option at fault when the run needs more steps than a simulation may take."""
    duration, dt = scenario.duration, args.dt
    if not (isinstance(dt, float) and math.isfinite(dt) and dt > 0.0 and math.isfinite(duration) and duration > 0.0):
        return  # SimulationOptions names the bad value
    if duration / dt > MAX_SAMPLES and dt <= duration:
        blamed = "--duration" if args.duration is not None else "--dt"  # a scenario's duration is not an option
        shorter = "" if args.scenario is not None else f"--duration <= {MAX_SAMPLES * dt:g} s at --dt {dt:g} s, or "
        raise StateError(
            blamed,
            args.dt if blamed == "--dt" else duration,
            f"at most {MAX_SAMPLES} steps: {shorter}--dt >= {duration / MAX_SAMPLES:g} s for {duration:g} s",
        )


def check_step_resolves(wip, dt: float) -> None:
    """Refuse a step too long for the integrator to resolve this robot's motion."""
    com = wip.structure.body.com - wip.structure.axle_midpoint
    length = max(float(np.linalg.norm(com)), wip.wheel_radius)
    limit = MAX_STEP_FRACTION * math.sqrt(length / wip.gravity)
    if dt > limit:
        raise StateError(
            "--dt",
            dt,
            f"a step <= {limit:.3g} s: a quarter of this robot's pendulum time sqrt(b/g) = "
            f"{limit / MAX_STEP_FRACTION:.3g} s, below which the integrator resolves its motion",
        )


def check_cli_torque_limit(wip, value: float) -> float:
    """The --torque-limit, refused when it is not finite and positive or absurdly large for this robot [N m]."""
    limit = check_torque_limit(value)
    ceiling = MAX_TORQUE_LIMIT_FACTOR * compute_torque_limit(wip)
    if limit > ceiling:
        raise StateError(
            "--torque-limit", value, f"at most {ceiling:.3g} N m ({MAX_TORQUE_LIMIT_FACTOR:g} times the default limit)"
        )
    return limit


def summary(trajectory: Trajectory, result: ScenarioResult, source: str) -> dict[str, Any]:
    """The run's facts for the table or --json."""
    meta = trajectory.metadata
    return {
        "robot": source,
        "scenario": meta.get("scenario"),
        "description": meta.get("scenario_description"),
        "integrator": meta.get("integrator"),
        "controller": meta.get("controller", {}).get("name"),
        "outcome": meta.get("outcome"),
        "events": meta.get("events", []),
        "samples": len(trajectory),
        "simulated_time": trajectory.duration,
        "invariants": meta.get("invariants"),
        "figures": result.to_dict(),
    }


def _format_value(value: float | None, unit: str) -> str:
    if value is None:
        return "never"
    return f"{value:.4g} {unit}".rstrip()


def requirement_texts(scenario: Scenario) -> dict[str, str]:
    """What each tracking figure must be, as text, by row name (empty for a free run)."""
    figures = scenario.figures
    if figures is None:
        return {}
    texts = {
        "settling time": f"<= {figures.settle_within:.4g} s",
        "steady |alpha|": f"< {figures.alpha_band:g} rad",
        "steady |v - v_ref|": f"< {figures.velocity_tolerance:g} m/s",
        "steady |yaw err|": f"< {figures.yaw_rate_tolerance:g} rad/s",
    }
    if figures.closure_times is not None:
        texts["path closure"] = f"<= {figures.closure_tolerance:g} m"
    return texts


def print_table(facts: dict[str, Any], scenario: Scenario) -> None:
    """The summary as a table on stdout."""
    integrator = facts["integrator"]
    print(f"robot: {facts['robot']}")
    print(f"scenario: {facts['scenario']} ({facts['description']})")
    step = f"dt = {integrator['dt']:g} s"
    if integrator["integrator"] == "adaptive":
        step += f", rtol = {integrator['rtol']:g}, atol = {integrator['atol']:g}"
    print(f"integrator: {integrator['integrator']}, {step}; controller: {facts['controller']}")
    print(f"outcome: {facts['outcome']} after {facts['simulated_time']:.4g} s ({facts['samples']} samples)")
    for event in facts["events"]:
        print(f"  event: {event['message']}")
    print("invariants:")
    for name, value, unit, meaning in RunInvariants.from_dict(facts["invariants"]).rows():
        print(f"  {name:<20} {value: .3e} {unit:<9} {meaning}")
    figures = facts["figures"]
    required = requirement_texts(scenario)
    print("tracking figures:" + ("" if required else " (free run: measured, not judged)"))
    rows = [
        ("settling time", _format_value(figures["settling_time"], "s")),
        ("steady |alpha|", _format_value(figures["alpha_error"], "rad")),
        ("steady |v - v_ref|", _format_value(figures["velocity_error"], "m/s")),
        ("steady |yaw err|", _format_value(figures["yaw_rate_error"], "rad/s")),
        ("peak torque", _format_value(figures["peak_torque"], "N m")),
        ("saturated", f"{100.0 * figures['saturated_fraction']:.2f} % of samples"),
        ("peak |alpha|", _format_value(figures["peak_alpha"], "rad")),
    ]
    required["peak torque"] = f"<= {figures['torque_limit']:.4g} N m (limit)"
    if figures["closure_distance"] is not None:
        rows.append(("path closure", _format_value(figures["closure_distance"], "m")))
    for label, shown in rows:
        print(f"  {label:<20} {shown:<24} {required.get(label, '')}".rstrip())
    crosscheck = facts.get("case2_crosscheck")
    if crosscheck is not None:
        print("second model (the paper's corrected Case II equations, same controller and integrator):")
        print(f"  {'max path distance':<20} {crosscheck['position']: .3e} m")
        print(f"  {'max |alpha diff|':<20} {crosscheck['pitch']: .3e} rad")
        print(f"  {'max |nu diff|':<20} {crosscheck['velocity']: .3e} (rad/s, m/s)")
    elif facts.get("case2_crosscheck_skipped"):
        print(f"second model: skipped ({facts['case2_crosscheck_skipped']})")
    if figures["judged"]:
        print("verdict: " + ("PASS" if figures["passed"] else "FAIL: " + "; ".join(figures["failures"])))


def run(args: argparse.Namespace) -> int:
    try:
        scenario = select_scenario(args)
        check_steps(args, scenario)
        SimulationOptions(scenario.duration, args.dt, args.integrator, args.rtol, args.atol)  # fail before any work
        check_outputs(args)
        wip = load_robot(args)
        scenario.initial.check(wip)
        check_step_resolves(wip, args.dt)
        torque_limit = (
            compute_torque_limit(wip) if args.torque_limit is None else check_cli_torque_limit(wip, args.torque_limit)
        )
        check_html_robot(args, wip)
    except StateError as exc:
        raise _as_option(exc, args) from None
    run_options: dict[str, Any] = dict(
        dt=args.dt, integrator=args.integrator, rtol=args.rtol, atol=args.atol, torque_limit=torque_limit
    )
    weights = parse_weights(args.lqr_weight)
    if weights is not None:
        if scenario.controller != "lqr":
            raise StateError("--lqr-weight", args.lqr_weight[0], f"no value with controller {scenario.controller}")
        run_options["weights"] = weights
    if is_custom(scenario.controller):  # the same instance runs the second model too
        run_options["controller"] = build_custom_controller(scenario.controller, wip, torque_limit, scenario.reference)
    with ProgressBar("simulate", scenario.duration, "s", enabled=args.progress) as bar:
        trajectory, result = run_scenario(wip, scenario, progress=bar.update, **run_options)
    for event in trajectory.metadata["events"]:
        print(f"wip-pin simulate: {event['message']}", file=sys.stderr)
    write_outputs(args, trajectory, wip)
    facts = summary(trajectory, result, robot_label(args, wip))
    if not args.crosscheck:
        facts["case2_crosscheck_skipped"] = "--no-crosscheck"
    elif wip.params is None:
        facts["case2_crosscheck_skipped"] = "the robot is not expressible as WipParameters"
    else:
        from wip_pin.simulation.second_model import compare_with_case2

        with ProgressBar("second model", scenario.duration, "s", enabled=args.progress) as bar:
            facts["case2_crosscheck"] = compare_with_case2(
                wip, trajectory, scenario, progress=bar.update, **run_options
            ).to_dict()
    if args.json:
        print(json.dumps(facts, indent=2))
    else:
        print_table(facts, scenario)
    return 1 if result.judged and not result.passed else 0
