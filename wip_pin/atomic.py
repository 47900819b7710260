"""Atomic output files: a writer sees either the old file or the new one.

Every file wip_pin writes goes through :func:`atomic_output`. The content is
written to an anonymous file in the target's directory (Linux ``O_TMPFILE``:
it has no name, so a crash or a ``kill -9`` mid-write leaves nothing behind),
flushed to disk, linked under a hidden temporary name (``linkat`` with
``AT_EMPTY_PATH``, else through ``/proc/self/fd``, else copied) and renamed
over the target in one step. Where ``O_TMPFILE`` is not available a named
temporary file is used from the start, removed on any Python-level failure
or termination signal (the command line turns SIGTERM into one).
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import secrets
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from wip_pin.exceptions import OutputError

#: Prefix of the short-lived names used between link and rename.
TEMP_PREFIX = ".wip_pin-tmp-"


def _check_directory(path: Path) -> Path:
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise OutputError(str(path), f"directory '{directory}' does not exist")
    if path.is_dir():
        raise OutputError(str(path), "is a directory, expected a file path")
    return directory


_AT_FDCWD = -100
_AT_EMPTY_PATH = 0x1000


def _open_anonymous(directory: Path) -> int | None:
    flag = getattr(os, "O_TMPFILE", None)
    if flag is None:
        return None
    try:
        return os.open(directory, flag | os.O_RDWR, 0o644)
    except OSError:
        return None


def _link_anonymous(fd: int, target: Path) -> bool:
    """Give the anonymous file ``fd`` the name ``target``; False when impossible here."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.linkat(fd, b"", _AT_FDCWD, os.fsencode(target), _AT_EMPTY_PATH) == 0:
            return True
    except (OSError, AttributeError):
        pass
    try:
        os.link(f"/proc/self/fd/{fd}", target, follow_symlinks=True)
        return True
    except OSError:
        return False


def _copy_to_named(fd: int, target: Path) -> None:
    """Fallback when linking is refused: copy the anonymous file to ``target``."""
    os.lseek(fd, 0, os.SEEK_SET)
    with os.fdopen(os.dup(fd), "rb") as source, open(target, "xb") as sink:
        shutil.copyfileobj(source, sink)
        sink.flush()
        os.fsync(sink.fileno())


@contextlib.contextmanager
def atomic_output(path: str | Path) -> Iterator[BinaryIO]:
    """Open ``path`` for binary writing, replacing it only on success.

    Usage::

        with atomic_output("run.npz") as stream:
            numpy.savez(stream, ...)

    Raises:
        OutputError: When the directory does not exist or is not writable.
    """
    path = Path(path)
    directory = _check_directory(path)
    fd = _open_anonymous(directory)
    named_temp: Path | None = None
    try:
        if fd is None:
            named_temp = directory / f"{TEMP_PREFIX}{secrets.token_hex(6)}-{path.name}"
            fd = os.open(named_temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    except OSError as exc:
        raise OutputError(str(path), exc.strerror or str(exc)) from None
    stream = os.fdopen(fd, "wb")
    try:
        yield stream  # type: ignore[misc]
        stream.flush()
        os.fsync(stream.fileno())
        if named_temp is None:
            named_temp = directory / f"{TEMP_PREFIX}{secrets.token_hex(6)}-{path.name}"
            if not _link_anonymous(stream.fileno(), named_temp):
                _copy_to_named(stream.fileno(), named_temp)
        os.replace(named_temp, path)
        named_temp = None
    except OSError as exc:
        raise OutputError(str(path), exc.strerror or str(exc)) from None
    finally:
        stream.close()
        if named_temp is not None:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(named_temp)


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_output(path) as stream:
        stream.write(data)


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    write_bytes_atomic(path, text.encode("utf-8"))
