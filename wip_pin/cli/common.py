"""Options and helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from pathlib import Path

from wip_pin.atomic import resolve_output_target, write_text_atomic
from wip_pin.engine.model import WipModel, load_wip
from wip_pin.exceptions import OutputError, ParameterFileError, StateError, UrdfError
from wip_pin.robot.parameters import WipParameters, load_parameters


def add_robot_options(parser: argparse.ArgumentParser) -> None:
    """``--params FILE`` | ``--urdf FILE`` (default: the built-in robot)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--params", metavar="FILE", help="robot parameters as TOML (see 'wip-pin params')")
    group.add_argument("--urdf", metavar="FILE", help="a two-wheeled robot's URDF")
    parser.add_argument(
        "--package-dir",
        metavar="DIR",
        action="append",
        default=None,
        help="directory holding the packages of package:// mesh paths (of --urdf, or of the robot a replayed "
        "file stores; repeatable)",
    )


def load_robot_parameters(args: argparse.Namespace) -> WipParameters:
    """The parameters named by ``--params``, or the default robot."""
    if getattr(args, "params", None):
        return load_parameters(args.params)
    return WipParameters.default()


def load_robot(args: argparse.Namespace) -> WipModel:
    """The robot named by ``--params`` / ``--urdf``, or the default robot."""
    package_dirs = getattr(args, "package_dir", None)
    if package_dirs and not getattr(args, "urdf", None):
        raise StateError("--package-dir", package_dirs[0], "a directory given together with --urdf FILE")
    for directory in package_dirs or []:
        if not Path(directory).is_dir():
            raise StateError("--package-dir", directory, "an existing directory")
    if getattr(args, "urdf", None):
        return load_wip(Path(args.urdf), package_dirs=package_dirs)
    params = load_robot_parameters(args)
    try:
        return load_wip(params, label=getattr(args, "params", None))
    except UrdfError as exc:
        if not getattr(args, "params", None):
            raise
        reason = f"these parameters give a robot that cannot be modelled: {exc.reason}"
        raise ParameterFileError(args.params, reason) from None


def input_paths(args: argparse.Namespace) -> list[Path]:
    """Files the command reads (never to be overwritten by its output)."""
    names = ("params", "urdf", "check", "trajectory")
    return [Path(p) for n in names if isinstance(p := getattr(args, n, None), str) and p]


def check_output_path(args: argparse.Namespace, path: str) -> Path:
    """Refuse an output path that is not a usable regular file or is one of the command's inputs."""
    out = Path(path)
    target, existing = resolve_output_target(out)
    if existing is not None:
        for source in input_paths(args):
            with contextlib.suppress(OSError):
                if os.path.samefile(target, source):
                    raise OutputError(path, f"is an input of this command ({source}); choose another output file")
    return out


def check_output_targets(args: argparse.Namespace, paths: dict[str, str | None], binary: tuple[str, ...] = ()) -> None:
    """Refuse unusable output files before any work.

    Refused: an input of the command, a missing directory, a directory, a
    device, FIFO or other non-regular file, one path given twice, and ``-``
    for an option in ``binary`` (standard output takes text only).

    Args:
        args: The command's arguments (for its inputs).
        paths: Output file by option name (``--json``...); None is skipped, ``-`` (standard output) is
            skipped unless the option is in ``binary``.
        binary: Options whose output is a binary file or a whole document, which cannot go to standard output.
    """
    for option in binary:
        if paths.get(option) == "-":
            raise OutputError("-", f"{option} writes a file and cannot write to standard output; give a file name")
    given = {option: path for option, path in paths.items() if path and path != "-"}
    seen: dict[Path, str] = {}
    for option, path in given.items():
        check_output_path(args, path)
        resolved = resolve_output_target(path)[0].resolve()
        if resolved in seen:
            raise OutputError(path, f"is given for both {seen[resolved]} and {option}; choose different files")
        seen[resolved] = option


def write_text_output(args: argparse.Namespace, path: str | None, text: str) -> None:
    """Write ``text`` atomically to ``path``, or to standard output when None."""
    if path is None or path == "-":
        sys.stdout.write(text)
        return
    write_text_atomic(check_output_path(args, path), text)
    print(f"wrote {path}", file=sys.stderr)


def robot_label(args: argparse.Namespace, wip: WipModel) -> str:
    """Where the robot came from, for a summary: the URDF or parameter file, or the default robot."""
    if getattr(args, "urdf", None):
        return str(args.urdf)
    if getattr(args, "params", None):
        return str(args.params)
    if wip.source == "<WipParameters>":
        return "the default robot (wip-pin params)"
    return wip.source
