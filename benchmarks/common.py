"""Common entry point of the benchmark scripts: run some groups of wip_pin.bench.suite, print one table.

Each script in this folder is a thin wrapper: ``main(["reduced"])`` runs that
group of :data:`wip_pin.bench.suite.GROUPS` with ``--quick`` / ``--json FILE`` and
prints the same table as ``wip-pin bench --only GROUP``.
"""

from __future__ import annotations

import argparse
import json
import sys

from wip_pin.bench.suite import run_benchmarks


def main(groups: list[str], description: str, argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--quick", action="store_true", help="smoke run: few iterations, small sizes")
    parser.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    args = parser.parse_args(argv)
    report = run_benchmarks(quick=args.quick, groups=groups)
    sys.stdout.write(report.table())
    if args.json:
        with open(args.json, "w", encoding="utf-8") as stream:
            json.dump(report.to_dict(), stream, indent=2)
    return 0
