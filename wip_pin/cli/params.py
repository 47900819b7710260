"""``wip-pin params``: the robot parameters as TOML."""

from __future__ import annotations

import argparse

from wip_pin.cli.common import load_robot, write_text_output
from wip_pin.exceptions import NotExpressibleError, StateError
from wip_pin.robot.parameters import WipParameters, check_parameter_values, load_parameters


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "params",
        help="print or write robot parameters as TOML",
        description=(
            "Print the default robot's parameters as TOML (the keys are the fields of "
            "wip_pin.WipParameters, SI units), or the parameters read back from a WIP URDF, "
            "or a parameter file after validation."
        ),
    )
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--urdf", metavar="FILE", help="recover the parameters of this WIP URDF")
    source.add_argument("--params", metavar="FILE", help="validate this parameter file and print it normalised")
    parser.add_argument("--gravity", type=float, default=9.81, help="g [m/s^2] to use with --urdf (default 9.81)")
    parser.add_argument(
        "--package-dir",
        metavar="DIR",
        action="append",
        default=None,
        help="directory holding the packages of package:// mesh paths in --urdf (repeatable)",
    )
    parser.add_argument("--out", metavar="FILE", help="write to FILE (atomically) instead of standard output")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.package_dir and not args.urdf:
        raise StateError("--package-dir", args.package_dir[0], "a directory given together with --urdf FILE")
    if args.urdf:
        # the full load (Pinocchio included), so that params accepts exactly the URDFs check and dynamics accept
        check_parameter_values({"gravity": args.gravity})  # a bad g is bad input, whatever the URDF
        wip = load_robot(args)
        if wip.params is None:
            raise NotExpressibleError(args.urdf, wip.params_unavailable_reason or "not expressible as WipParameters")
        params = wip.params.with_values(gravity=args.gravity)
    elif args.params:
        params = load_parameters(args.params)
    else:
        params = WipParameters.default()
    write_text_output(args, args.out, params.to_toml())
    return 0
