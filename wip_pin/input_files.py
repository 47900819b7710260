"""Bounded reads of input files: only regular files, never more than a stated size.

Every file wip_pin reads (a URDF, a parameter file, a trajectory) goes
through :func:`read_regular_file` or :func:`open_regular_file`. A device
(``/dev/zero``), a FIFO, a socket or a directory is refused before a byte is
read, so that a hostile or mistaken path can neither hang the command nor
grow it without bound; a regular file larger than the limit of its kind is
refused from its size alone. The limits are documented in the README
("Limits on inputs").
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

#: Largest URDF file read [bytes]. The robots of example-robot-data are
#: below 1 MB; 16 MiB leaves room for inline comments and generated files
#: while bounding what one read can cost.
URDF_SIZE_LIMIT = 16 * 1024 * 1024

#: Largest parameter (TOML) file read [bytes]: a parameter file holds ten
#: numbers (about 400 bytes).
PARAMETER_SIZE_LIMIT = 1024 * 1024

#: Largest trajectory (.npz) file read [bytes]: the longest run simulate
#: allows (10^6 steps) stores about 210 MB uncompressed.
TRAJECTORY_SIZE_LIMIT = 1024 * 1024 * 1024


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def describe_file_type(mode: int) -> str:
    """``a character device``, ``a FIFO (named pipe)``... for a non-regular ``st_mode``."""
    return _kind(mode)


def open_regular_file(
    path: str | Path, limit: int, what: str, error: Callable[[str, str], Exception], missing: str | None = None
) -> tuple[BinaryIO, int]:
    """Open ``path`` for reading when it is a regular file of at most ``limit`` bytes.

    The file is opened without blocking (a FIFO with no writer does not hang
    the open) and its type and size are read from the open descriptor, so
    the file checked is the file read.

    Args:
        path: The file.
        limit: Largest size accepted [bytes].
        what: What the file should be, for messages (``a URDF file``).
        error: Builds the exception from (path, reason).
        missing: The reason given for a missing file (default: ``no such
            file, expected WHAT``).

    Returns:
        (binary stream positioned at the start, size in bytes).

    Raises:
        The exception ``error`` builds: when the file is missing, not a
        regular file, unreadable or larger than ``limit``.
    """
    name = str(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise error(name, missing or f"no such file, expected {what}") from None
    except IsADirectoryError:
        raise error(name, f"is a directory, expected {what}") from None
    except OSError as exc:
        raise error(name, f"cannot open: {exc.strerror or exc}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise error(name, f"is {_kind(info.st_mode)}, expected {what} (a regular file)")
        if info.st_size > limit:
            raise error(name, f"is {info.st_size} bytes, larger than the {limit} bytes accepted for {what}")
        os.set_blocking(fd, True)
        stream = os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise
    return stream, int(info.st_size)


def read_regular_file(
    path: str | Path, limit: int, what: str, error: Callable[[str, str], Exception], missing: str | None = None
) -> bytes:
    """The bytes of ``path`` when it is a regular file of at most ``limit`` bytes.

    Reads at most ``limit + 1`` bytes, so a file that grows after the size
    check is still refused.

    Raises:
        The exception ``error`` builds (see :func:`open_regular_file`).
    """
    stream, _ = open_regular_file(path, limit, what, error, missing)
    with stream:
        try:
            data = stream.read(limit + 1)
        except OSError as exc:
            raise error(str(path), f"cannot read: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise error(str(path), f"grew past the {limit} bytes accepted for {what} while being read")
    return data
