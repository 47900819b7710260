"""The ``wip-pin`` command line: one module per subcommand.

Each subcommand module has ``add_parser(subparsers)`` (registering its
options and setting ``func``) and a ``run(args) -> int``. Exit codes: 0
success, 1 a check that failed (a stale file, an equation of ours that does
not hold), 2 bad input (one-line error, no traceback), 130 interrupted.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import os
import signal
import sys
from collections.abc import Sequence

from wip_pin.cli import bench, bicycle, check, dynamics, params, replay, rolling, simulate, urdf
from wip_pin.exceptions import OutputError, WipError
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


def printable(text: str) -> str:
    """``text`` with every control character escaped, so that an error stays one harmless line.

    File names, TOML keys and URDF names come from the user's files: an escape
    sequence in one must not reach the terminal, nor a newline split the line.
    """
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in text)


def _standard_output_usable() -> str | None:
    """Why standard output cannot be written (closed), or None."""
    if sys.stdout is None:
        return "standard output is closed"
    try:
        fd = sys.stdout.fileno()
    except (OSError, ValueError):  # a Python-level stream (a test's capture): nothing native to check
        return None
    try:
        os.fstat(fd)
    except OSError:
        return "standard output is closed"
    return None


def _flush_standard_output() -> str | None:
    """Flush standard output; the reason when that fails (a full disk, ``/dev/full``), else None."""
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        _discard_standard_output()
        return None  # the reader went away (``| head``): not an error of the command
    except OSError as exc:
        _discard_standard_output()
        return f"cannot write to standard output: {exc.strerror or exc}"
    return None


def _discard_standard_output() -> None:
    """Point file descriptor 1 at /dev/null so that the interpreter's final flush cannot fail again."""
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``wip-pin`` with ``argv`` (default: ``sys.argv[1:]``); return the exit code."""
    parser = get_argument_parser()
    args = parser.parse_args(argv)
    closed = _standard_output_usable()
    if closed is not None:
        print(f"wip-pin {args.command}: error: {closed}; redirect it (e.g. > /dev/null) instead", file=sys.stderr)
        return 2
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        code = int(args.func(args))
        failure = _flush_standard_output()
        if failure is not None:
            raise OutputError("<standard output>", failure)
        return code
    except Terminated:
        print(f"wip-pin {args.command}: terminated", file=sys.stderr)
        return 143
    except WipError as exc:
        print(f"wip-pin {args.command}: error: {printable(str(exc))}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        _discard_standard_output()
        return 0
    except OSError as exc:
        if exc.errno not in (errno.ENOSPC, errno.EBADF, errno.EIO):
            raise
        _discard_standard_output()
        print(f"wip-pin {args.command}: error: cannot write to standard output: {exc.strerror}", file=sys.stderr)
        return 2
    except MemoryError:
        print(
            f"wip-pin {args.command}: error: out of memory (an input larger than this machine can hold; see "
            "'Limits on inputs' in the README)",
            file=sys.stderr,
        )
        return 2
    except KeyboardInterrupt:
        print(f"wip-pin {args.command}: interrupted", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
