"""``wip-pin replay`` without a browser: exit codes, refusals, listening sockets, cleanup.

The live server's sockets are read from /proc (``/proc/<pid>/fd`` gives the
socket inodes of the server process, ``/proc/net/tcp{,6}`` their addresses
and states), which needs no ``ss`` or ``netstat`` on the machine. These
tests start real servers; each follows its own server's sockets by inode,
not by port, so that they may run beside other servers.
"""

from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest
from helpers.viewer_motions import rolling_trajectory
from helpers.viewer_processes import (
    EXIT_TIMEOUT,
    check_loopback_only,
    is_gone,
    listening_inodes,
    server_processes,
    still_listening,
    url_port,
    wait_until,
)

import wip_pin
from wip_pin.cli import main
from wip_pin.simulation.trajectory import save_trajectory
from wip_pin.viewer.live import PlaybackReport


@pytest.fixture(scope="module")
def run_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("replay") / "run.npz"
    save_trajectory(rolling_trajectory(duration=1.0, rate=50.0)[1], path)
    return path


def test_live_replay_listens_on_loopback_only_and_stops_after_playing(run_file, replay_command):
    command = replay_command(str(run_file), "--no-open", "--wait", "0", "--speed", "0.5")
    port = url_port(command.wait_for_line("meshcat viewer: "))
    pid = command.server_pid()
    check_loopback_only(pid, port)
    sockets = listening_inodes(pid)
    code, stderr = command.finish()
    assert code == 0, stderr
    assert wait_until(lambda: is_gone(pid), EXIT_TIMEOUT)
    # the kernel may list a dead process's sockets a moment longer: wait for them to go, within the timeout
    assert wait_until(lambda: not still_listening(sockets), EXIT_TIMEOUT)


@pytest.mark.parametrize("how", ["SIGINT", "SIGTERM", "SIGKILL"])
def test_no_server_survives_the_command(run_file, how, replay_command):
    """Ctrl-C ends --keep normally; SIGTERM runs the finally blocks; SIGKILL leaves it to the watchdog."""
    command = replay_command(str(run_file), "--no-open", "--wait", "0", "--speed", "4", "--keep")
    port = url_port(command.wait_for_line("meshcat viewer: "))
    command.wait_for_line("serving ")
    pid = command.server_pid()
    check_loopback_only(pid, port)
    sockets = listening_inodes(pid)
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
    assert wait_until(lambda: not still_listening(sockets), EXIT_TIMEOUT)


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
    import wip_pin.viewer.live as live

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

    monkeypatch.setattr(live, "LiveViewer", FakeViewer)  # what the command imports when it runs
    code, out, err = run_cli(capsys, str(run_file), "--host", "0.0.0.0", "--allow-remote", "--no-open", "--wait", "0")
    assert code == 0 and calls == [("0.0.0.0", None, True), "closed"]
    assert "warning" in err and "other machines" in err
