"""Processes and sockets of ``wip-pin replay`` for the viewer tests, read from /proc."""

from __future__ import annotations

import contextlib
import os
import queue
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest

from wip_pin.viewer.server_process import PARENT_POLL_PERIOD

#: Longest wait for a line of the command's output (a start on a loaded 2-core machine) [s].
OUTPUT_TIMEOUT = 60.0


#: Longest wait for a process to be gone after its end was asked for [s]:
#: the server's parent watchdog polls every PARENT_POLL_PERIOD ms.
EXIT_TIMEOUT = 10.0 + PARENT_POLL_PERIOD / 1000.0


#: TCP state code of a listening socket in /proc/net/tcp.
TCP_LISTEN = "0A"


#: Module the server process runs.
SERVER_MODULE = "wip_pin.viewer.server_process"


def _decode_address(hex_address: str) -> str:
    raw = bytes.fromhex(hex_address)
    if len(raw) == 4:
        return socket.inet_ntop(socket.AF_INET, raw[::-1])
    words = b"".join(raw[i : i + 4][::-1] for i in range(0, 16, 4))
    return socket.inet_ntop(socket.AF_INET6, words)


def _socket_inodes(pid: int) -> set[str]:
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            link = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if link.startswith("socket:["):
            inodes.add(link[len("socket:[") : -1])
    return inodes


def _listening() -> list[tuple[str, int, str]]:
    """(address, port, socket inode) of every listening TCP socket of the machine."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        with open(table) as stream:
            for line in stream.readlines()[1:]:
                fields = line.split()
                address, port = fields[1].split(":")
                if fields[3] == TCP_LISTEN:
                    found.append((_decode_address(address), int(port, 16), fields[9]))
    return found


def listening_sockets(pid: int | None = None) -> list[tuple[str, int]]:
    """(address, port) of the listening TCP sockets of process ``pid`` (all processes if None)."""
    inodes = None if pid is None else _socket_inodes(pid)
    return [(address, port) for address, port, inode in _listening() if inodes is None or inode in inodes]


def listening_inodes(pid: int) -> set[str]:
    """Inodes of the listening TCP sockets of process ``pid``."""
    inodes = _socket_inodes(pid)
    return {inode for _, _, inode in _listening() if inode in inodes}


def still_listening(inodes: set[str]) -> bool:
    """Whether any of these sockets still listens.

    By inode, not by port: once a server is gone another process (a parallel
    test worker, another user of the machine) may listen on the same port.
    """
    return any(inode in inodes for _, _, inode in _listening())


def server_processes(parent: int) -> list[int]:
    """Live (non-zombie) server processes started by ``parent``."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as stream:
                stat = stream.read()
            with open(f"/proc/{entry}/cmdline", "rb") as stream:
                cmdline = stream.read().decode(errors="replace")
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()
        if int(fields[1]) == parent and fields[0] != "Z" and SERVER_MODULE in cmdline:
            found.append(int(entry))
    return found


def is_gone(pid: int) -> bool:
    """Whether ``pid`` no longer runs (absent, or a zombie whose sockets are closed)."""
    try:
        with open(f"/proc/{pid}/stat") as stream:
            stat = stream.read()
    except FileNotFoundError:
        return True
    return stat[stat.rindex(")") + 2] == "Z"


def wait_until(predicate, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return predicate()


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


class ReplayCommand:
    """``wip-pin replay`` in a subprocess, its standard output read line by line."""

    def __init__(self, *argv: str):
        self.process = subprocess.Popen(
            [sys.executable, "-m", "wip_pin", "replay", *argv],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            # Ctrl-C as a terminal would deliver it, even when the test run itself ignores SIGINT (a child
            # inherits an ignored signal, and Python then installs no KeyboardInterrupt handler)
            preexec_fn=_default_sigint,
        )
        self._servers: list[int] = []
        self.lines: queue.Queue[str] = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.process.stdout:
            self.lines.put(line.rstrip("\n"))

    def wait_for_line(self, prefix: str) -> str:
        deadline = time.monotonic() + OUTPUT_TIMEOUT
        while True:
            try:
                line = self.lines.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                self.process.kill()
                pytest.fail(f"no line starting with {prefix!r}; stderr: {self.process.stderr.read()}")
            if line.startswith(prefix):
                return line

    def server_pid(self) -> int:
        assert wait_until(lambda: server_processes(self.process.pid), OUTPUT_TIMEOUT)
        (pid,) = server_processes(self.process.pid)
        self._servers.append(pid)
        return pid

    def close(self) -> None:
        """End the command and the server it started, whatever the test did (idempotent)."""
        for pid in [*server_processes(self.process.pid), *self._servers] if self.process.poll() is None else []:
            if pid not in self._servers:
                self._servers.append(pid)
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait(timeout=OUTPUT_TIMEOUT)
        for pid in self._servers:
            if not is_gone(pid):
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGKILL)

    def finish(self) -> tuple[int, str]:
        code = self.process.wait(timeout=OUTPUT_TIMEOUT)
        return code, self.process.stderr.read()


def url_port(line: str) -> int:
    return int(line.rsplit(":", 1)[1].split("/")[0])


def check_loopback_only(pid: int, port: int) -> list[tuple[str, int]]:
    sockets = listening_sockets(pid)
    assert len(sockets) >= 2, sockets  # HTTP/WebSocket and ZMQ
    assert port in [p for _, p in sockets]
    assert all(address == "127.0.0.1" for address, _ in sockets), sockets
    return sockets
