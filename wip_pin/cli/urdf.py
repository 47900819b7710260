"""``wip-pin urdf``: generate the URDF, or check that a URDF file is up to date."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from wip_pin.cli.common import load_robot_parameters, write_text_output
from wip_pin.robot.urdf_writer import build_urdf
from wip_pin.robot.urdf_xml import read_urdf_text


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "urdf",
        help="generate the robot's URDF (or check a URDF file is up to date)",
        description=(
            "Write the URDF generated from the robot parameters (default robot, or --params FILE). "
            "With --check FILE, write nothing and exit 1 when FILE differs from what the parameters "
            "generate (a stale file), 0 when it matches."
        ),
    )
    parser.add_argument("--params", metavar="FILE", help="robot parameters as TOML (default: the built-in robot)")
    parser.add_argument("--out", metavar="FILE", help="write to FILE (atomically) instead of standard output")
    parser.add_argument("--check", metavar="FILE", help="compare FILE with the generated URDF; exit 1 if it differs")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    text = build_urdf(load_robot_parameters(args))
    if args.check:
        path = Path(args.check)
        current = read_urdf_text(path)
        if current != text:
            params = f" --params {shlex.quote(args.params)}" if args.params else ""
            print(
                f"wip-pin urdf: {path} is stale: it differs from the URDF the parameters generate "
                f"(regenerate with: wip-pin urdf{params} --out {shlex.quote(str(path))})",
                file=sys.stderr,
            )
            return 1
        print(f"{path} is up to date", file=sys.stderr)
        return 0
    write_text_output(args, args.out, text)
    return 0
