"""``wip-pin bench``: the performance figures, one table, ratios against same-process baselines."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from wip_pin.cli.common import write_text_output
from wip_pin.exceptions import ChoiceError, OutputError


def add_parser(subparsers) -> None:
    from wip_pin.bench.suite import GROUPS

    parser = subparsers.add_parser(
        "bench",
        help="measure the speed of the dynamics, the check, the simulation and the replay export",
        description=(
            "Measure every performance figure of wip_pin in one run and print one table: the reduced dynamics "
            "against pin.aba on the same model (and two floors: Pinocchio's own constrained solve, and the "
            "evaluator's own Pinocchio calls without the Python around them), the check's "
            "throughput in states per second, 10 s of closed-loop simulation at 1 kHz against the same run on "
            "the corrected closed-form Case II equations, the standalone replay export, and the scaling (the "
            "check's cost per state as the number of states grows), and the general rolling engine's reduced "
            "dynamics on the rolling disc, TIAGo (nv 51) and Upkie against pin.aba of each. Times are medians "
            "over interleaved rounds, and figures are ratios against a baseline timed in the same process, so "
            "they hold on a noisy machine. Each target gets PASS or MISS. "
            "A full run takes about 15 s on a 2-core machine; --quick is a smoke run of about 2 s (figures marked "
            "'smoke', not comparable with the targets). Exit status 0 whatever the verdicts (speed depends on "
            "the machine), 2 for bad input."
        ),
    )
    parser.add_argument("--quick", action="store_true", help="smoke run: few iterations, small sizes (a few seconds)")
    parser.add_argument("--json", metavar="FILE", help="also write the figures as JSON ('-' for standard output)")
    parser.add_argument(
        "--only",
        metavar="GROUP",
        nargs="+",
        help=f"run only these groups ({', '.join(GROUPS)})",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from wip_pin.bench.suite import GROUPS, run_benchmarks

    for name in args.only or []:
        if name not in GROUPS:
            raise ChoiceError("benchmark group", name, GROUPS)
    if args.json and args.json != "-":
        # refuse a bad output before a run of 20 s, not after it
        directory = Path(args.json).parent
        if not directory.is_dir():
            raise OutputError(args.json, f"directory '{directory}' does not exist")
        if Path(args.json).is_dir():
            raise OutputError(args.json, "is a directory, expected a file path")

    def progress(name: str) -> None:
        print(f"wip-pin bench: measuring {name} ...", file=sys.stderr, flush=True)

    report = run_benchmarks(quick=args.quick, groups=args.only, progress=progress)
    if args.json == "-":
        sys.stdout.write(json.dumps(report.to_dict(), indent=2) + "\n")
        return 0
    sys.stdout.write(report.table())
    if args.json:
        write_text_output(args, args.json, json.dumps(report.to_dict(), indent=2) + "\n")
    return 0
