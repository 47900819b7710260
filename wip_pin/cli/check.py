"""``wip-pin check``: every equation of the paper against Pinocchio, with an errata report."""

from __future__ import annotations

import argparse
import shutil
import sys
import textwrap

from wip_pin.cli.common import add_robot_options, check_output_targets, load_robot, write_text_output
from wip_pin.exceptions import ChoiceError
from wip_pin.progress import ProgressBar
from wip_pin.workers import check_jobs


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "check",
        help="check every equation of the paper against Pinocchio (the main job)",
        description=(
            "Evaluate every equation of Gajbhiye, Banavar & Delgado, 'Symmetries in the wheeled inverted pendulum "
            "mechanism' (sections 2-3 and the appendix), as printed and as corrected, against the Pinocchio model "
            "of the robot at random states, under each reading of the paper's conventions (d as track or "
            "half-track; absolute or relative wheel angles; zero torque, motor torques with or without their "
            "reaction on the body). Prints a table (equation number | id | verdict | residual | holds under | "
            "diagnosis) fitted to the terminal width (COLUMNS); --json and --markdown write the full report and an "
            "errata document. Exit status: 0 when every corrected form holds, 1 when one does not (a bug of ours), "
            "2 for bad input."
        ),
    )
    add_robot_options(parser)
    parser.add_argument("--states", type=int, default=2000, metavar="N", help="number of random states (default 2000)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random states (default 0)")
    parser.add_argument("--json", metavar="FILE", help="write the report as JSON (schema in the README)")
    parser.add_argument("--markdown", metavar="FILE", help="write the errata document as Markdown")
    parser.add_argument(
        "--only", metavar="ID", nargs="+", help="check only these entries (ids as in the table; --list shows them)"
    )
    parser.add_argument(
        "--list", action="store_true", help="list the entry ids with their equation numbers and titles, and exit"
    )
    parser.add_argument(
        "--equations",
        metavar="FILE",
        help="check your own equations instead of the paper's: a Python file declaring them (see docs/equations.md; "
        "it is executed, so only check files you trust). Exit status 0 when every statement holds, 1 when one "
        "fails or cannot be evaluated, 2 when the file cannot be used",
    )
    parser.add_argument("--quiet", action="store_true", help="print only the summary line")
    parser.add_argument(
        "--wide", action="store_true", help="one line per entry, the diagnosis in full (no wrapping to the terminal)"
    )
    parser.add_argument(
        "--progress", action="store_true", default=None, help="show progress even when not on a terminal"
    )
    parser.add_argument(
        "--jobs",
        type=int,
        metavar="N",
        help="worker processes for the paper's check (default: one per usable CPU). The states are split into "
        "chunks of a few thousand, one per process at a time, so a check of a single chunk runs in this process. "
        "The report is the same, to the bit, for any N",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if getattr(args, "equations", None):
        from wip_pin.cli.check_equations import run_equations

        return run_equations(args)
    from wip_pin.paper import REGISTRY, CheckError, run_check
    from wip_pin.paper.check import check_sizes
    from wip_pin.paper.errata import report_to_markdown
    from wip_pin.paper.report import report_to_json
    from wip_pin.paper.table import report_to_table, summary_line

    if args.list:
        sys.stdout.write(entry_listing())
        return 0
    check_sizes(args.states, args.seed)
    if args.jobs is not None:  # refused before the long run; the default is run_check's
        check_jobs(args.jobs)
    check_output_targets(args, {"--json": args.json, "--markdown": args.markdown})  # before the long run
    entries = None
    if args.only:
        known = {e.id: e for e in REGISTRY.entries}
        for name in args.only:
            if name not in known:
                raise ChoiceError("paper entry", name, known, listing="wip-pin check --list")
        entries = [known[name] for name in args.only]
    wip = load_robot(args)
    try:
        with ProgressBar("check", total=args.states, unit="states", enabled=args.progress) as bar:
            report = run_check(
                wip,
                states=args.states,
                seed=args.seed,
                entries=entries,
                progress=lambda d, t: bar.update(d),
                jobs=args.jobs,
            )
    except CheckError as exc:  # a NaN or a broken entry: a bug of ours, never a verdict
        print(f"wip-pin check: internal error (a bug of wip_pin, please report it): {exc}", file=sys.stderr)
        return 1
    if args.json:
        write_text_output(args, args.json, report_to_json(report))
    if args.markdown:
        write_text_output(args, args.markdown, report_to_markdown(report))
    width = shutil.get_terminal_size().columns  # COLUMNS when set, else the terminal's, else 80
    if args.quiet:
        line = summary_line(report)
        sys.stdout.write((line if args.wide else "\n".join(textwrap.wrap(line, width))) + "\n")
    else:
        sys.stdout.write(report_to_table(report, width=width, wide=args.wide))
    failures = report.failures_of_corrections
    if failures:
        names = ", ".join(r.entry.id for r in failures)
        print(f"wip-pin check: corrected forms that do not hold (a bug of wip_pin): {names}", file=sys.stderr)
        return 1
    return 0


def entry_listing() -> str:
    """Every entry id, with its typeset equation number and its title (for --only)."""
    from wip_pin.paper import REGISTRY
    from wip_pin.paper.notation import to_math
    from wip_pin.paper.numbering import equation_number

    rows = [(e.id, equation_number(e.id).split(";")[0], to_math(e.title)) for e in REGISTRY.entries]
    width = max(len(row[0]) for row in rows)
    number_width = max(len(row[1]) for row in rows)
    return "".join(f"{i.ljust(width)}  {n.ljust(number_width)}  {t}\n" for i, n, t in rows)
