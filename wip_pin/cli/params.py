"""``wip-pin params``: the robot parameters as TOML."""

from __future__ import annotations

import argparse
from pathlib import Path

from wip_pin.cli.common import write_text_output
from wip_pin.robot.parameters import WipParameters, load_parameters
from wip_pin.robot.urdf_reader import read_parameters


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
    parser.add_argument("--out", metavar="FILE", help="write to FILE (atomically) instead of standard output")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.urdf:
        params = read_parameters(Path(args.urdf), gravity=args.gravity)
    elif args.params:
        params = load_parameters(args.params)
    else:
        params = WipParameters.default()
    write_text_output(args, args.out, params.to_toml())
    return 0
