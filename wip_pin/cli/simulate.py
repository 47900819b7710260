"""``wip-pin simulate``: closed-loop or free runs on the full Pinocchio dynamics, with a summary."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from typing import Any

from wip_pin.cli.common import add_robot_options, check_output_path, check_output_targets, load_robot, robot_label
from wip_pin.cli.controllers import build_custom_controller, is_custom, parse_weights
from wip_pin.exceptions import StateError
from wip_pin.progress import ProgressBar
from wip_pin.simulation.control import check_torque_limit, compute_torque_limit
from wip_pin.simulation.invariants import RunInvariants
from wip_pin.simulation.scenarios import SCENARIOS, Scenario, ScenarioResult, free_scenario, get_scenario, run_scenario
from wip_pin.simulation.simulate import DEFAULT_ATOL, DEFAULT_DT, DEFAULT_RTOL, INTEGRATORS, SimulationOptions
from wip_pin.simulation.trajectory import Trajectory, save_trajectory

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
    out.add_argument("--out", metavar="FILE.npz", help="write the trajectory (wip_pin .npz format)")
    out.add_argument("--plot", metavar="FILE.png", help="write a PNG of alpha, v, yaw rate, torques, energy, p, path")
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
    """Refuse unusable output paths before the run, not after it."""
    check_output_targets(args, {"--out": args.out, "--plot": args.plot, "--html": args.html})


def write_outputs(args: argparse.Namespace, trajectory: Trajectory) -> None:
    """Write --out and --plot (each atomically)."""
    if args.out:
        save_trajectory(trajectory, check_output_path(args, args.out))
        print(f"wrote {args.out}", file=sys.stderr)
    if args.plot:
        from wip_pin.simulation.plotting import write_plot

        write_plot(trajectory, check_output_path(args, args.plot))
        print(f"wrote {args.plot}", file=sys.stderr)
    if args.html:
        from wip_pin.viewer import export_html

        export_html(trajectory, check_output_path(args, args.html))
        print(f"wrote {args.html}", file=sys.stderr)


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
    scenario = select_scenario(args)
    SimulationOptions(scenario.duration, args.dt, args.integrator, args.rtol, args.atol)  # fail before any work
    check_outputs(args)
    wip = load_robot(args)
    scenario.initial.check(wip)
    torque_limit = compute_torque_limit(wip) if args.torque_limit is None else check_torque_limit(args.torque_limit)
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
    write_outputs(args, trajectory)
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
