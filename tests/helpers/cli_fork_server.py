"""The server side of :mod:`helpers.forked_cli`: forks one ``wip-pin`` process per request.

Run as a script (``python cli_fork_server.py``, a clean interpreter, no
pytest in it). It imports what ``python -m wip_pin`` imports and the heavy
packages the subcommands load when they run, then reads one JSON request a
line on its standard input and answers each with one JSON line, the child's
return code (``-N`` for a signal, as :mod:`subprocess` reports it).

Each child, before it runs ``wip_pin/__main__.py`` (``runpy``, as ``python -m
wip_pin`` does), sets its address-space limit, its working directory, its
standard input (/dev/null), output and error (the request's paths, opened as
a shell's ``>>`` and ``2>`` would) and an alarm that ends it at the timeout.
"""

from __future__ import annotations

import json
import os
import resource
import runpy
import signal
import sys
import traceback

import numpy  # noqa: F401  # what the subcommands import when they run: paid once here
import pinocchio  # noqa: F401
import scipy.integrate  # noqa: F401
import scipy.linalg  # noqa: F401

import wip_pin.cli  # noqa: F401  # what wip_pin/__main__.py imports
import wip_pin.engine.model  # noqa: F401


def _run_child(request: dict, channels: tuple[int, int]) -> None:
    """In the forked child: set up the process as the request says, run wip-pin, exit with its code."""
    code = 1
    try:
        for fd in channels:
            os.close(fd)
        limit = int(request["memory_limit_bytes"])
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        os.chdir(request["cwd"])
        stdin = os.open(os.devnull, os.O_RDONLY)
        stdout = os.open(request["stdout"], os.O_WRONLY | os.O_APPEND)
        stderr = os.open(request["stderr"], os.O_WRONLY | os.O_TRUNC)
        for fd, target in ((stdin, 0), (stdout, 1), (stderr, 2)):
            os.dup2(fd, target)
            os.close(fd)
        signal.alarm(int(request["timeout"]))
        sys.argv = ["wip-pin", *request["argv"]]
        try:
            runpy.run_module("wip_pin", run_name="__main__", alter_sys=True)
            code = 0
        except SystemExit as exit_:
            code = exit_.code if isinstance(exit_.code, int) else (0 if exit_.code is None else 1)
            if not isinstance(exit_.code, int | None):
                print(exit_.code, file=sys.stderr)  # the interpreter prints a non-integer exit value
        except BaseException:  # what the interpreter does with an uncaught exception: noqa: BLE001
            traceback.print_exc()
            code = 1
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except Exception:  # noqa: BLE001  # as at interpreter exit: a failed flush is not our concern here
                pass
    finally:
        os._exit(code)


def main() -> None:
    """Serve requests until standard input closes."""
    requests = os.fdopen(os.dup(0), "r")
    replies = os.fdopen(os.dup(1), "w")
    devnull = os.open(os.devnull, os.O_RDWR)
    os.dup2(devnull, 0)  # the children inherit none of the server's channels on 0 and 1
    os.dup2(devnull, 1)
    channels = (requests.fileno(), replies.fileno())
    for line in requests:
        request = json.loads(line)
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            _run_child(request, channels)
        _, status = os.waitpid(pid, 0)
        code = -os.WTERMSIG(status) if os.WIFSIGNALED(status) else os.WEXITSTATUS(status)
        replies.write(json.dumps({"returncode": code}) + "\n")
        replies.flush()


if __name__ == "__main__":
    main()
