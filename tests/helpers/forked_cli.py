"""Real ``wip-pin`` processes forked from a server that has imported wip_pin and its dependencies once.

Each run is a separate process with its own address-space limit
(``ulimit -v``), standard input (/dev/null), output and error, working
directory and exit status, running ``wip_pin/__main__.py`` as ``python -m
wip_pin`` does; what it skips is the interpreter's start and the imports of
numpy, scipy, Pinocchio and wip_pin, which the server (``cli_fork_server.py``,
a clean interpreter with no pytest in it) paid once. The hostile-input
corpus runs some sixty processes: that start is most of their cost.
A command with standard output closed at its start must still be started by
the shell (the interpreter sees no standard output at all then), as must
anything that tests the interpreter's start itself.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

SERVER = Path(__file__).with_name("cli_fork_server.py")


class ForkedWipPin:
    """A fork server for ``wip-pin`` processes; :meth:`run` is :func:`subprocess.run` for one command line."""

    def __init__(self) -> None:
        self._scratch = tempfile.TemporaryDirectory(prefix="wip-pin-forks-")
        self._server = subprocess.Popen(
            [sys.executable, str(SERVER)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )

    def run(
        self, argv: list[str], stdout: object, cwd: Path, memory_limit_bytes: int, timeout: float
    ) -> subprocess.CompletedProcess:
        """Run ``wip-pin *argv`` in a forked process; stderr is captured as text.

        Args:
            argv: The command line after ``wip-pin``.
            stdout: ``subprocess.PIPE`` (captured as text, as ``stdout`` of the result), or an open file
                whose path the child opens for appending, as a shell's ``>>`` does.
            cwd: Working directory of the process.
            memory_limit_bytes: Its address-space limit (RLIMIT_AS).
            timeout: Its alarm [s]: SIGALRM ends it (return code -14).
        """
        scratch = Path(self._scratch.name)
        captured_out, captured_err = scratch / "stdout", scratch / "stderr"
        captured_out.write_bytes(b"")
        captured_err.write_bytes(b"")
        out_path = str(captured_out) if stdout is subprocess.PIPE else os.fspath(stdout.name)  # type: ignore[attr-defined]
        request = {
            "argv": list(argv),
            "cwd": str(cwd),
            "stdout": out_path,
            "stderr": str(captured_err),
            "memory_limit_bytes": memory_limit_bytes,
            "timeout": max(1, round(timeout)),
        }
        assert self._server.stdin is not None and self._server.stdout is not None
        self._server.stdin.write(json.dumps(request) + "\n")
        self._server.stdin.flush()
        reply = self._server.stdout.readline()
        if not reply:
            raise RuntimeError(f"the wip-pin fork server ended (exit {self._server.wait()})")
        returncode = json.loads(reply)["returncode"]
        text_out = captured_out.read_text() if stdout is subprocess.PIPE else None
        return subprocess.CompletedProcess(["wip-pin", *argv], returncode, text_out, captured_err.read_text())

    def server_address_space_kib(self) -> int:
        """The server's address space (VmSize) [KiB]: what every child has mapped when it starts."""
        with open(f"/proc/{self._server.pid}/status") as status:
            return next(int(line.split()[1]) for line in status if line.startswith("VmSize:"))

    def close(self) -> None:
        """End the server (it stops when its standard input closes) and remove the scratch files."""
        if self._server.stdin is not None:
            self._server.stdin.close()
        try:
            self._server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._server.kill()
            self._server.wait()
        if self._server.stdout is not None:
            self._server.stdout.close()
        self._scratch.cleanup()
