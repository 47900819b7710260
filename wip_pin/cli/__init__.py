"""The ``wip-pin`` command line: one module per subcommand.

Each subcommand module has ``add_parser(subparsers)`` (registering its
options and setting ``func``) and a ``run(args) -> int``. Exit codes: 0
success, 1 a check that failed (a stale file, an equation of ours that does
not hold), 2 bad input (one-line error, no traceback), 130 interrupted.
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Sequence

from wip_pin.cli import bench, bicycle, check, dynamics, params, replay, rolling, simulate, urdf
from wip_pin.exceptions import WipError
from wip_pin.version import __version__

#: Subcommand modules, in the order ``--help`` lists them.
SUBCOMMANDS = (check, params, urdf, dynamics, simulate, replay, bench, rolling, bicycle)


class OneLineErrorParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (exit code 2), like every other error."""

    def error(self, message: str):
        """Print ``PROG: error: MESSAGE`` with a pointer to ``--help`` and exit with code 2."""
        if "expected one argument" in message:
            message += " (write a value that starts with '-', such as -inf, as --option=VALUE)"
        self.exit(2, f"{self.prog}: error: {message}; see '{self.prog} --help'\n")


def get_argument_parser() -> argparse.ArgumentParser:
    """The parser of ``wip-pin`` with every available subcommand."""
    parser = OneLineErrorParser(
        prog="wip-pin",
        description=(
            "Check the hand-derived equations of the wheeled inverted pendulum (Gajbhiye, Banavar & "
            "Delgado) against Pinocchio, simulate and control the robot, and replay it in Meshcat."
        ),
        epilog="Run 'wip-pin COMMAND --help' for the options of a command.",
    )
    parser.add_argument("--version", action="version", version=f"wip-pin {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module in SUBCOMMANDS:
        module.add_parser(subparsers)
    return parser


class Terminated(BaseException):
    """SIGTERM, raised so that ``finally`` blocks (servers, temporary files) run."""


def _raise_terminated(signum, frame):
    raise Terminated()


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``wip-pin`` with ``argv`` (default: ``sys.argv[1:]``); return the exit code."""
    parser = get_argument_parser()
    args = parser.parse_args(argv)
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        return int(args.func(args))
    except Terminated:
        print(f"wip-pin {args.command}: terminated", file=sys.stderr)
        return 143
    except WipError as exc:
        print(f"wip-pin {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"wip-pin {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    finally:
        signal.signal(signal.SIGTERM, previous)
