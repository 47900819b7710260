"""``wip-pin check --equations FILE``: the user's own equations against Pinocchio (see docs/equations.md)."""

from __future__ import annotations

import argparse
import sys

from wip_pin.cli.common import check_output_targets, load_robot, write_text_output
from wip_pin.exceptions import StateError
from wip_pin.progress import ProgressBar

#: Most states an equation file is checked at [-]: its statements are evaluated over all the
#: states at once (no streaming, unlike the paper's check), at about 17 kB of memory per state
#: (docs/performance.md), so this keeps a run under about 1 GB.
MAX_EQUATION_STATES = 50_000

#: Options of ``wip-pin check`` that belong to the paper's check only.
PAPER_ONLY_OPTIONS = {
    "only": "no --only with --equations (it names paper entries)",
    "jobs": "no --jobs with --equations (an equation file is checked in one process, all states at once)",
}


def run_equations(args: argparse.Namespace) -> int:
    """Check the statements of ``args.equations``: 0 all hold, 1 one fails or errs, 2 the file is unusable."""
    from wip_pin.equations.check import run_equations_check
    from wip_pin.equations.loader import load_equation_file
    from wip_pin.equations.report import report_to_json, report_to_markdown, report_to_table, summary_line
    from wip_pin.paper.check import check_sizes

    for option, why in PAPER_ONLY_OPTIONS.items():
        if getattr(args, option, None) is not None:
            raise StateError(f"--{option}", getattr(args, option), why)
    check_sizes(args.states, args.seed)
    if args.states > MAX_EQUATION_STATES:
        raise StateError("--states", args.states, f"at most {MAX_EQUATION_STATES} with --equations (held at once)")
    args.check = args.equations  # an input: never overwritten by --json / --markdown
    check_output_targets(args, {"--json": args.json, "--markdown": args.markdown})
    wip = load_robot(args)
    loaded = load_equation_file(args.equations)
    with ProgressBar("check", total=max(len(loaded.statements), 1), unit="statements", enabled=args.progress) as bar:
        report = run_equations_check(
            loaded, wip, states=args.states, seed=args.seed, progress=lambda done, total: bar.update(done)
        )
    if args.json:
        write_text_output(args, args.json, report_to_json(report))
    if args.markdown:
        write_text_output(args, args.markdown, report_to_markdown(report))
    sys.stdout.write(summary_line(report) + "\n" if args.quiet else report_to_table(report))
    return 1 if report.failed else 0
