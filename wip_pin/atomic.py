"""Atomic output files: a writer sees either the old file or the new one.

Every file wip_pin writes goes through :func:`atomic_output`. The content is
written to an anonymous file in the target's directory (Linux ``O_TMPFILE``:
it has no name, so a crash or a ``kill -9`` mid-write leaves nothing behind),
flushed to disk, linked under a hidden temporary name (``linkat`` with
``AT_EMPTY_PATH``, else through ``/proc/self/fd``, else copied) and renamed
over the target in one step. Where ``O_TMPFILE`` is not available a named
temporary file is used from the start, removed on any Python-level failure
or termination signal (the command line turns SIGTERM into one).

The target must be a regular file, a symbolic link to one (the file it names
is replaced, the link kept) or a new name. A device, FIFO, socket or
directory is refused with :class:`~wip_pin.exceptions.OutputError` ("not a
regular file", as ``sed -i`` says): renaming over ``/dev/null`` or
``/dev/stdout`` would replace the system's node with a regular file. So is
a path that leads through /proc (``/dev/stdout`` when standard output is a
regular file): it names a file a process has open. A file
replaced keeps its permission bits (and its owner, where the process may set
it). A hard-linked target is replaced, not written through: its other names
keep the old content.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import secrets
import shutil
import stat
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from wip_pin.exceptions import OutputError
from wip_pin.input_files import describe_file_type

#: Prefix of the short-lived names used between link and rename.
TEMP_PREFIX = ".wip_pin-tmp-"


#: Longest file name the file systems wip_pin writes to accept [bytes].
NAME_MAX = 255


def resolve_output_target(path: str | Path) -> tuple[Path, os.stat_result | None]:
    """The regular file an output to ``path`` replaces, and its current status (None when new).

    A symbolic link is followed to the file it names (the link itself is
    kept, as ``cp`` keeps it). Anything that is not a regular file (a
    character or block device, a FIFO, a socket, a directory, a link to one
    of them or to nothing) is refused: an atomic write replaces its target,
    and replacing ``/dev/null`` or ``/dev/stdout`` would damage the system.

    Raises:
        OutputError: When ``path`` is not a usable output file, or its
            directory does not exist.
    """
    path = Path(path)
    name = str(path)
    if len(os.fsencode(path.name)) > NAME_MAX:
        raise OutputError(name, f"file name longer than {NAME_MAX} bytes")
    if _reaches_through_proc(path):
        raise OutputError(
            name,
            "reaches a process's open file through /proc (as /dev/stdout does): wip_pin never writes through "
            "such a link; use '-' for standard output where the option takes it, or name the file itself",
        )
    try:
        info: os.stat_result | None = os.stat(path)  # follows symbolic links
    except FileNotFoundError:
        if os.path.islink(path):
            raise OutputError(name, "is a symbolic link to a file that does not exist; name the file itself") from None
        info = None
    except OSError as exc:
        raise OutputError(name, exc.strerror or str(exc)) from None
    if info is not None and stat.S_ISDIR(info.st_mode):
        raise OutputError(name, "is a directory, expected a file path")
    if info is not None and not stat.S_ISREG(info.st_mode):
        raise OutputError(
            name,
            f"is {describe_file_type(info.st_mode)}, not a regular file: wip_pin writes an output by replacing "
            "the file, never into a device or pipe (use '-' for standard output where the option takes it)",
        )
    target = Path(os.path.realpath(path)) if os.path.islink(path) else path
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.is_dir():
        raise OutputError(name, f"directory '{directory}' does not exist")
    return target, info


#: Most symbolic links followed when looking for /proc on the way (the kernel's own limit).
_MAX_LINK_HOPS = 40


def _reaches_through_proc(path: Path) -> bool:
    """Whether ``path`` leads through /proc (``/dev/stdout``, ``/proc/self/fd/1``, ``/dev/fd/1``, a link to one).

    Such a path names a file some process has open: renaming over the file
    it resolves to would leave that process writing into a deleted file.
    """
    current = os.path.abspath(path)
    for _ in range(_MAX_LINK_HOPS):
        if current.startswith("/proc/") or os.path.realpath(os.path.dirname(current)).startswith("/proc"):
            return True
        if not os.path.islink(current):
            return False
        current = os.path.normpath(os.path.join(os.path.dirname(current), os.readlink(current)))
    return True  # a loop of links: refused too


def _temporary_name(directory: Path, target: Path) -> Path:
    """A hidden name beside ``target``, within the file-name length limit."""
    stem = f"{TEMP_PREFIX}{secrets.token_hex(6)}"
    suffix = f"-{target.name}"
    if len(os.fsencode(stem + suffix)) > NAME_MAX:
        suffix = ""
    return directory / (stem + suffix)


def _keep_status(fd: int, previous: os.stat_result | None) -> None:
    """Give the new file the permissions (and, where allowed, the owner) of the file it replaces."""
    if previous is None:
        return
    os.fchmod(fd, stat.S_IMODE(previous.st_mode))
    with contextlib.suppress(OSError):  # only root (or the owner, for the group) may chown
        os.fchown(fd, previous.st_uid, previous.st_gid)


_AT_FDCWD = -100
_AT_EMPTY_PATH = 0x1000


def _open_anonymous(directory: Path) -> int | None:
    flag = getattr(os, "O_TMPFILE", None)
    if flag is None:
        return None
    try:
        return os.open(directory, flag | os.O_RDWR, 0o666)  # the umask applies, as for any new file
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


class _StagedOutput:
    """One output being written: an anonymous (or hidden) file beside its target, renamed over it on commit."""

    def __init__(self, path: str | Path):
        self.name = str(path)
        self.path = Path(path)
        self.target, self.previous = resolve_output_target(path)
        self.directory = self.target.parent if str(self.target.parent) else Path(".")
        self.named_temp: Path | None = None
        fd = _open_anonymous(self.directory)
        try:
            if fd is None:
                self.named_temp = _temporary_name(self.directory, self.target)
                fd = os.open(self.named_temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except OSError as exc:
            raise OutputError(self.name, exc.strerror or str(exc)) from None
        self.stream: BinaryIO = os.fdopen(fd, "wb")

    def finish(self) -> None:
        """Flush the content to disk and give it a hidden name beside the target."""
        try:
            self.stream.flush()
            _keep_status(self.stream.fileno(), self.previous)
            os.fsync(self.stream.fileno())
            if self.named_temp is None:
                self.named_temp = _temporary_name(self.directory, self.target)
                if not _link_anonymous(self.stream.fileno(), self.named_temp):
                    _copy_to_named(self.stream.fileno(), self.named_temp)
                    _keep_status_of_path(self.named_temp, self.previous)
        except OSError as exc:
            raise OutputError(self.name, exc.strerror or str(exc)) from None

    def commit(self) -> None:
        """Rename the finished file over the target (checked again to be a regular file or absent)."""
        assert self.named_temp is not None
        try:
            resolve_output_target(self.path)
            os.replace(self.named_temp, self.target)
        except OSError as exc:
            raise OutputError(self.name, exc.strerror or str(exc)) from None
        self.named_temp = None

    def discard(self) -> None:
        """Close the stream and remove whatever was written (the target is untouched)."""
        self.stream.close()
        if self.named_temp is not None:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self.named_temp)
            self.named_temp = None


@contextlib.contextmanager
def atomic_output(path: str | Path) -> Iterator[BinaryIO]:
    """Open ``path`` for binary writing, replacing it only on success.

    Usage::

        with atomic_output("run.npz") as stream:
            numpy.savez(stream, ...)

    The target must be a regular file or not exist (see
    :func:`resolve_output_target`); a file replaced keeps its permissions.

    Raises:
        OutputError: When the target is not a regular file, its directory
            does not exist or is not writable.
    """
    with atomic_outputs([path]) as (stream,):
        yield stream


@contextlib.contextmanager
def atomic_outputs(paths: list[str | Path]) -> Iterator[tuple[BinaryIO, ...]]:
    """Open several outputs at once: every one is replaced, or none is.

    Each is written beside its target; only when the block has ended without
    an error and every file is on disk are they renamed over their targets,
    one after the other (a rename is the only step left that can fail).

    Raises:
        OutputError: As :func:`atomic_output`, for the first output at fault.
    """
    staged: list[_StagedOutput] = []
    try:
        for path in paths:
            staged.append(_StagedOutput(path))
        yield tuple(output.stream for output in staged)
        for output in staged:
            output.finish()
        for output in staged:
            output.commit()
    except OSError as exc:
        raise OutputError(str(paths[len(staged) - 1] if staged else paths[0]), exc.strerror or str(exc)) from None
    finally:
        for output in staged:
            output.discard()


def _keep_status_of_path(path: Path, previous: os.stat_result | None) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        _keep_status(fd, previous)
    finally:
        os.close(fd)


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_output(path) as stream:
        stream.write(data)


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    write_bytes_atomic(path, text.encode("utf-8"))
