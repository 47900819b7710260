"""The live viewer's Python API: server lifetime, host policy, playback pacing (no browser)."""

from __future__ import annotations

import os

import pytest
from helpers.viewer_motions import rolling_trajectory
from helpers.viewer_processes import EXIT_TIMEOUT, check_loopback_only, is_gone, server_processes, wait_until

from wip_pin.viewer import HostError, LiveViewer, MeshcatServer, ViewerError, check_host
from wip_pin.viewer.server import RemoteViewerWarning

#: The playback sleeps until each frame's wall time, so it can never finish
#: earlier than duration / speed; only the rounding of time.monotonic()
#: remains [s].
PACING_SLACK = 1e-3


def test_host_policy():
    for host in ("127.0.0.1", "::1", "localhost", "127.0.0.2"):
        assert check_host(host) is False
    for host in ("0.0.0.0", "::", "192.0.2.7", "2001:db8::1"):
        with pytest.raises(HostError, match="loopback"):
            check_host(host)
        assert check_host(host, allow_remote=True) is True
    with pytest.raises(HostError, match="empty"):
        check_host("")


def test_refused_host_starts_no_server():
    with pytest.raises(HostError, match="--allow-remote"):
        LiveViewer("0.0.0.0")
    with pytest.raises(HostError, match="port"):
        MeshcatServer(port=70000)
    assert server_processes(os.getpid()) == []


def test_the_server_stops_when_the_block_fails():
    with pytest.raises(RuntimeError, match="user code failed"):
        with LiveViewer() as viewer:
            pid = viewer.server.pid
            check_loopback_only(pid, int(viewer.url.rsplit(":", 1)[1].split("/")[0]))
            raise RuntimeError("user code failed")
    assert wait_until(lambda: is_gone(pid), EXIT_TIMEOUT)
    assert server_processes(os.getpid()) == []


def test_play_keeps_to_real_time_and_a_dead_server_is_an_error():
    _, trajectory = rolling_trajectory(duration=0.6, rate=50.0)
    with LiveViewer() as viewer:
        assert viewer.client_count() == 0 and viewer.wait_for_browser(0.0) is False
        played = []
        report = viewer.play(trajectory, speed=2.0, fps=20.0, progress=lambda t, total: played.append(t))
        assert report.frames == report.shown + report.dropped and played[-1] == report.duration == 0.6
        assert report.wall_time >= report.duration / report.speed - PACING_SLACK
        viewer.server.process.kill()
        viewer.server.process.wait()
        with pytest.raises(ViewerError, match="stopped"):
            viewer.play(speed=1.0)
    assert server_processes(os.getpid()) == []


def test_remote_host_warns(monkeypatch):
    """allow_remote warns before anything listens (the server start itself is not run here)."""
    import wip_pin.viewer.server as server

    def refuse_to_start(*args, **kwargs):
        raise OSError("not started in tests")

    monkeypatch.setattr(server.subprocess, "Popen", refuse_to_start)
    with pytest.warns(RemoteViewerWarning, match="other machines"), pytest.raises(OSError, match="not started"):
        MeshcatServer("0.0.0.0", allow_remote=True)
