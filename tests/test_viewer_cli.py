"""``wip-pin replay`` without a browser: exit codes, refusals, listening sockets, cleanup.

The live server's sockets are read from /proc (``/proc/<pid>/fd`` gives the
socket inodes of the server process, ``/proc/net/tcp{,6}`` their addresses
and states), which needs no ``ss`` or ``netstat`` on the machine. These
tests start real servers, one at a time.
"""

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
from pathlib import Path

import pytest
from test_viewer_trajectories import rolling_trajectory

import wip_pin
from wip_pin.cli import main
from wip_pin.simulation.trajectory import save_trajectory
from wip_pin.viewer.live import PlaybackReport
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


@pytest.fixture(scope="module")
def run_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("replay") / "run.npz"
    save_trajectory(rolling_trajectory(duration=1.0, rate=50.0)[1], path)
    return path


def _decode_address(hex_address: str) -> str:
    raw = bytes.fromhex(hex_address)
    if len(raw) == 4:
        return socket.inet_ntop(socket.AF_INET, raw[::-1])
    words = b"".join(raw[i : i + 4][::-1] for i in range(0, 16, 4))
    return socket.inet_ntop(socket.AF_INET6, words)


def listening_sockets(pid: int | None = None) -> list[tuple[str, int]]:
    """(address, port) of the listening TCP sockets of process ``pid`` (all processes if None)."""
    inodes = None
    if pid is not None:
        inodes = set()
        for fd in os.listdir(f"/proc/{pid}/fd"):
            try:
                link = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if link.startswith("socket:["):
                inodes.add(link[len("socket:[") : -1])
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        with open(table) as stream:
            for line in stream.readlines()[1:]:
                fields = line.split()
                address, port = fields[1].split(":")
                if fields[3] == TCP_LISTEN and (inodes is None or fields[9] in inodes):
                    found.append((_decode_address(address), int(port, 16)))
    return found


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


@pytest.fixture
def replay_command():
    """Start ``wip-pin replay`` with ``replay_command(*argv)``; every command and its server end at teardown."""
    started: list[ReplayCommand] = []

    def start(*argv: str) -> ReplayCommand:
        started.append(ReplayCommand(*argv))
        return started[-1]

    yield start
    for command in started:
        command.close()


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


def test_live_replay_listens_on_loopback_only_and_stops_after_playing(run_file, replay_command):
    command = replay_command(str(run_file), "--no-open", "--wait", "0", "--speed", "0.5")
    port = url_port(command.wait_for_line("meshcat viewer: "))
    pid = command.server_pid()
    sockets = check_loopback_only(pid, port)
    code, stderr = command.finish()
    assert code == 0, stderr
    assert wait_until(lambda: is_gone(pid), EXIT_TIMEOUT)
    # the kernel may list a dead process's sockets a moment longer: wait for them to go, within the timeout
    assert wait_until(lambda: not set(sockets) & set(listening_sockets()), EXIT_TIMEOUT)


@pytest.mark.parametrize("how", ["SIGINT", "SIGTERM", "SIGKILL"])
def test_no_server_survives_the_command(run_file, how, replay_command):
    """Ctrl-C ends --keep normally; SIGTERM runs the finally blocks; SIGKILL leaves it to the watchdog."""
    command = replay_command(str(run_file), "--no-open", "--wait", "0", "--speed", "4", "--keep")
    port = url_port(command.wait_for_line("meshcat viewer: "))
    command.wait_for_line("serving ")
    pid = command.server_pid()
    sockets = check_loopback_only(pid, port)
    command.process.send_signal(getattr(signal, how))
    code, stderr = command.finish()
    if how == "SIGINT":
        assert code == 0 and stderr.strip().splitlines()[-1] == "stopped the viewer"
    elif how == "SIGTERM":
        assert code == 143 and stderr.strip().splitlines()[-1] == "wip-pin replay: terminated"
    else:
        assert code == -signal.SIGKILL  # no finally block ran: the server's watchdog must stop it
    assert wait_until(lambda: is_gone(pid), EXIT_TIMEOUT)
    # the kernel may list a dead process's sockets a moment longer: wait for them to go, within the timeout
    assert wait_until(lambda: not set(sockets) & set(listening_sockets()), EXIT_TIMEOUT)


def test_ctrl_c_works_when_the_test_run_ignores_sigint(run_file, replay_command):
    """Started from a process that ignores SIGINT (a suite run under nohup or in the background), the command
    still stops on Ctrl-C: the child gets the default SIGINT back."""
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        command = replay_command(str(run_file), "--no-open", "--wait", "0", "--speed", "4", "--keep")
    finally:
        signal.signal(signal.SIGINT, previous)
    command.wait_for_line("serving ")
    pid = command.server_pid()
    command.process.send_signal(signal.SIGINT)
    code, stderr = command.finish()
    assert code == 0 and stderr.strip().splitlines()[-1] == "stopped the viewer"
    assert wait_until(lambda: is_gone(pid), EXIT_TIMEOUT)


def run_cli(capsys, *argv):
    code = main(["replay", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code, err, *words):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wip-pin replay: error: "), err
    for word in words:
        assert word in lines[0], lines[0]


def test_bad_files_are_one_line_errors(capsys, tmp_path, run_file):
    out = tmp_path / "out.html"
    code, _, err = run_cli(capsys, str(tmp_path / "missing.npz"), "--html", str(out))
    assert_one_line_error(code, err, "no such trajectory file")
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(run_file.read_bytes()[:200])
    code, _, err = run_cli(capsys, str(truncated), "--html", str(out))
    assert_one_line_error(code, err, "truncated")
    code, _, err = run_cli(capsys, str(run_file), "--html", str(tmp_path / "no" / "out.html"))
    assert_one_line_error(code, err, "does not exist")
    code, _, err = run_cli(capsys, str(run_file), "--html", str(run_file))
    assert_one_line_error(code, err, "input")
    assert sorted(os.listdir(tmp_path)) == ["truncated.npz"]


def test_bad_options_are_one_line_errors_and_start_nothing(capsys, tmp_path, run_file):
    cases = [
        (("--host", "0.0.0.0"), ("0.0.0.0", "loopback", "--allow-remote")),
        (("--host", "192.0.2.1"), ("loopback",)),
        (("--speed", "0"), ("speed",)),
        (("--speed", "nan"), ("speed",)),
        (("--fps", "-5"), ("fps",)),
        (("--wait", "-1"), ("--wait",)),
        (("--html", str(tmp_path / "a.html"), "--keep"), ("--keep", "live replay only")),
    ]
    for options, words in cases:
        code, _, err = run_cli(capsys, str(run_file), "--no-open", *options)
        assert_one_line_error(code, err, *words)
        assert server_processes(os.getpid()) == []
    assert os.listdir(tmp_path) == []


def test_html_export_from_the_command_line(capsys, tmp_path, run_file):
    out = tmp_path / "run.html"
    code, _, err = run_cli(capsys, str(run_file), "--html", str(out), "--fps", "20")
    assert code == 0 and "wrote" in err and "no server" in err
    assert out.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
    assert server_processes(os.getpid()) == []


def test_a_file_written_for_another_robot_is_refused(capsys, tmp_path, run_file):
    out = tmp_path / "run.html"
    same = tmp_path / "same.toml"
    wip_pin.save_parameters(wip_pin.WipParameters.default(), same)
    assert run_cli(capsys, str(run_file), "--params", str(same), "--html", str(out))[0] == 0
    same_urdf = tmp_path / "same.urdf"
    same_urdf.write_text(wip_pin.build_urdf(wip_pin.WipParameters.default()))
    assert run_cli(capsys, str(run_file), "--urdf", str(same_urdf), "--html", str(out))[0] == 0
    other = tmp_path / "other.toml"
    wip_pin.save_parameters(wip_pin.WipParameters.default().with_values(body_mass=3.0), other)
    out.unlink()
    code, _, err = run_cli(capsys, str(run_file), "--params", str(other), "--html", str(out))
    assert_one_line_error(code, err, "another robot", "body_mass", "1.5", "3.0")
    assert not out.exists()


def test_allow_remote_warns_and_passes_the_host(capsys, monkeypatch, run_file):
    """The CLI's plumbing for --allow-remote, without opening a port to the network."""
    import wip_pin.cli.replay as replay

    calls = []

    class FakeViewer:
        url = "http://0.0.0.0:7000/static/"

        def __init__(self, host, port, *, allow_remote):
            calls.append((host, port, allow_remote))

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            calls.append("closed")

        def show(self, trajectory, **kwargs):
            pass

        def client_count(self):
            return 0

        def play(self, **kwargs):
            return PlaybackReport(frames=31, shown=31, dropped=0, wall_time=1.0, duration=1.0, speed=1.0)

    monkeypatch.setattr(replay, "LiveViewer", FakeViewer)
    code, out, err = run_cli(capsys, str(run_file), "--host", "0.0.0.0", "--allow-remote", "--no-open", "--wait", "0")
    assert code == 0 and calls == [("0.0.0.0", None, True), "closed"]
    assert "warning" in err and "other machines" in err
