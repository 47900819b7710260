"""A Meshcat server of our own, listening on loopback unless told otherwise, always stopped.

:class:`MeshcatServer` starts :mod:`wip_pin.viewer.server_process` as a
child process (in its own session, like meshcat's server, so that a Ctrl-C
meant for a notebook cell does not kill it) and stops it in :meth:`stop`,
which its context manager, ``atexit`` and the child's own parent watchdog
all guarantee. :class:`ServerWindow` is the client side: meshcat's
``ViewerWindow`` connected to that server, with reply timeouts so that a dead
server is an error instead of a hang, and without meshcat's prints.

Host policy (:func:`check_host`): 127.0.0.1, ::1 and ``localhost`` are
accepted; any other address would let other machines open the viewer, so it
is refused unless the caller passes ``allow_remote=True`` (the command
line's ``--allow-remote``), which warns.
"""

from __future__ import annotations

import atexit
import ipaddress
import os
import select
import socket
import subprocess
import sys
import tempfile
import time
import warnings

import zmq
from meshcat.visualizer import ViewerWindow

from wip_pin.viewer.defaults import LOOPBACK_HOST
from wip_pin.viewer.errors import HostError, ViewerError
from wip_pin.viewer.server_process import CLIENTS_REQUEST

#: How long the server may take to listen: importing tornado, zmq and
#: meshcat takes about 1 s, more on a loaded 2-core machine [s].
START_TIMEOUT = 30.0
#: How long the server may take to exit after SIGTERM before SIGKILL [s].
STOP_TIMEOUT = 5.0
#: How long a reply of the server may take before it is declared dead [ms].
REPLY_TIMEOUT = 10_000


class RemoteViewerWarning(UserWarning):
    """The live viewer listens on an address other machines can reach."""


def is_loopback(host: str) -> bool:
    """Whether every address ``host`` stands for is a loopback address.

    Raises:
        HostError: When ``host`` is empty or cannot be resolved.
    """
    if not host or not host.strip():
        raise HostError(host, "empty: expected an address such as 127.0.0.1")
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        pass
    try:
        infos = socket.getaddrinfo(host, None, proto=socket.IPPROTO_TCP)
    except (socket.gaierror, UnicodeError) as exc:
        raise HostError(host, f"cannot be resolved ({exc}): expected an address such as 127.0.0.1") from None
    return all(ipaddress.ip_address(info[4][0]).is_loopback for info in infos)


def check_host(host: str, allow_remote: bool = False) -> bool:
    """Accept ``host`` for the live viewer; return True when it is not loopback.

    Raises:
        HostError: When ``host`` is not a loopback address and
            ``allow_remote`` is False, or cannot be resolved.
    """
    if is_loopback(host):
        return False
    if not allow_remote:
        raise HostError(
            host,
            "not a loopback address: other machines could open the viewer. Use 127.0.0.1 (the default), "
            "or pass --allow-remote (allow_remote=True) to listen on it anyway",
        )
    return True


def _display_host(host: str) -> str:
    """Host to write in the URL: a wildcard address is reached locally through loopback."""
    try:
        address = ipaddress.ip_address(host.strip("[]"))
    except ValueError:
        return host
    if address.is_unspecified:
        return "::1" if address.version == 6 else LOOPBACK_HOST
    return str(address)


class MeshcatServer:
    """A running Meshcat server process (HTTP/WebSocket on ``host``, ZMQ on 127.0.0.1).

    Args:
        host: Address of the HTTP/WebSocket server.
        port: HTTP port, or None for the first free one from 7000.
        allow_remote: Accept a non-loopback ``host`` (with a
            :class:`RemoteViewerWarning`).
        start_timeout: How long to wait for the server to listen [s].

    Attributes:
        host: The address it listens on.
        remote: Whether that address is reachable from other machines.
        pid: The server's process id.
        zmq_url: Its command socket (``tcp://127.0.0.1:...``).
        web_url: The URL to open in a browser.

    Raises:
        HostError: See :func:`check_host`.
        ViewerError: When the server does not start.
    """

    def __init__(
        self,
        host: str = LOOPBACK_HOST,
        port: int | None = None,
        *,
        allow_remote: bool = False,
        start_timeout: float = START_TIMEOUT,
    ):
        self.remote = check_host(host, allow_remote)
        if self.remote:
            warnings.warn(
                f"the meshcat viewer listens on {host}: other machines can open it", RemoteViewerWarning, stacklevel=2
            )
        if port is not None and (isinstance(port, bool) or not isinstance(port, int) or not 0 < port < 65536):
            raise HostError(host, f"port {port!r} is invalid: expected an integer in [1, 65535]")
        self.host = host
        self._log = tempfile.TemporaryFile()
        command = [
            sys.executable,
            "-u",
            "-m",
            "wip_pin.viewer.server_process",
            "--host",
            host.strip("[]"),
            "--display-host",
            _display_host(host),
            "--parent-pid",
            str(os.getpid()),
        ]
        if port is not None:
            command += ["--port", str(port)]
        self.process = subprocess.Popen(
            command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=self._log, start_new_session=True
        )
        self.pid = self.process.pid
        atexit.register(self.stop)
        try:
            lines = self._read_start_lines(start_timeout)
        except BaseException:
            self.stop()
            raise
        self.zmq_url = lines["zmq_url"]
        self.web_url = lines["web_url"]

    def _read_start_lines(self, timeout: float) -> dict[str, str]:
        deadline = time.monotonic() + timeout
        assert self.process.stdout is not None
        fd = self.process.stdout.fileno()
        buffer = b""
        lines: dict[str, str] = {}
        while "web_url" not in lines:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise ViewerError(f"the meshcat server did not start within {timeout:g} s")
            ready, _, _ = select.select([fd], [], [], remaining)
            if not ready:
                continue
            chunk = os.read(fd, 4096)
            if not chunk:
                self.process.wait(timeout=STOP_TIMEOUT)
                raise ViewerError(f"the meshcat server exited at start: {self._log_tail()}")
            buffer += chunk
            *complete, buffer = buffer.split(b"\n")
            for raw in complete:
                key, _, value = raw.decode("utf-8", "replace").strip().partition("=")
                if key == "error":
                    raise ViewerError(value)
                lines[key] = value
        return lines

    def _log_tail(self, size: int = 600) -> str:
        self._log.seek(0)
        text = self._log.read().decode("utf-8", "replace").strip()
        return text[-size:].replace("\n", " | ") or "no message"

    @property
    def running(self) -> bool:
        """Whether the server process is alive."""
        return self.process.poll() is None

    def stop(self) -> None:
        """Stop the server (SIGTERM, then SIGKILL) and wait for it; safe to call twice."""
        process = getattr(self, "process", None)
        if process is None:
            return
        try:
            if process.poll() is None:
                process.terminate()
                try:
                    process.wait(timeout=STOP_TIMEOUT)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()
        finally:
            if process.stdout is not None:
                process.stdout.close()
            self._log.close()
            atexit.unregister(self.stop)

    def __enter__(self) -> MeshcatServer:
        return self

    def __exit__(self, *exc_info) -> None:
        self.stop()

    def __repr__(self) -> str:
        state = "running" if self.running else "stopped"
        return f"MeshcatServer({self.web_url!r}, pid={self.pid}, {state})"


class ServerWindow(ViewerWindow):
    """meshcat's ``ViewerWindow`` on a :class:`MeshcatServer` (quiet, with reply timeouts).

    Args:
        server: The running server.
        reply_timeout: Longest wait for a reply [ms].
    """

    def __init__(self, server: MeshcatServer, reply_timeout: int = REPLY_TIMEOUT):
        self.server_proc = None  # the server belongs to MeshcatServer
        self.server = server
        self.zmq_url = server.zmq_url
        self.web_url = server.web_url
        self.reply_timeout = reply_timeout
        self.connect_zmq()

    def connect_zmq(self) -> None:
        """A REQ socket to the server that gives up after :attr:`reply_timeout`."""
        self.zmq_socket = self.context.socket(zmq.REQ)
        self.zmq_socket.setsockopt(zmq.RCVTIMEO, self.reply_timeout)
        self.zmq_socket.setsockopt(zmq.SNDTIMEO, self.reply_timeout)
        self.zmq_socket.setsockopt(zmq.LINGER, 0)
        self.zmq_socket.connect(self.zmq_url)

    def _request(self, send, *args):
        if not self.server.running:
            raise ViewerError("the meshcat server has stopped")
        try:
            return send(*args)
        except zmq.Again:
            raise ViewerError(f"the meshcat server did not answer within {self.reply_timeout / 1000:g} s") from None

    def send(self, command) -> None:
        """Send one drawing command and wait for the server's acknowledgement."""
        self._request(super().send, command)

    def get_scene(self) -> str:
        """The server's static HTML of the current scene."""
        return self._request(super().get_scene)

    def client_count(self) -> int:
        """Number of browser pages connected to the server."""

        def ask() -> int:
            self.zmq_socket.send(CLIENTS_REQUEST)
            return int(self.zmq_socket.recv().decode("ascii"))

        return self._request(ask)

    def close(self) -> None:
        """Close the socket (the server keeps running)."""
        self.zmq_socket.close(linger=0)


__all__ = [
    "LOOPBACK_HOST",
    "MeshcatServer",
    "RemoteViewerWarning",
    "ServerWindow",
    "check_host",
    "is_loopback",
]
