"""Atomic output: a failure or a kill in the middle leaves the previous file intact and no stray file.

:func:`wip_pin.atomic.atomic_output` writes into an anonymous file
(``O_TMPFILE``) or, where that is unavailable, a named hidden temporary
file, and renames it over the target only once complete. Tested here:

* a Python exception mid-write, in each mode (anonymous, named, copy when
  linking is refused);
* a separate process writing a large file slowly, killed with SIGKILL mid
  write (anonymous mode: nothing can be left behind) and stopped with
  SIGTERM turned into ``Terminated`` as the command line does (both modes);
* every writer of the tool (URDF, TOML, JSON, Markdown, npz, PNG, HTML,
  from the API and from ``wip-pin``) failing at its very last step: if one
  bypassed ``atomic_output`` the new file would appear;
* SIGTERM during a long ``wip-pin check --json`` and ``wip-pin simulate
  --out``: exit code 143, the previous outputs intact, no new or temporary file.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
import uuid
from pathlib import Path

import pytest

import wip_pin
from wip_pin import atomic
from wip_pin.cli import main
from wip_pin.exceptions import OutputError
from wip_pin.workers import usable_cpus

#: What the target holds before each write.
OLD = b"the previous, complete content\n"
#: Chunk size and number of chunks of the slow writer (64 MiB in all): large
#: enough that the kill lands mid-write, small enough for any CI disk.
CHUNK = 1 << 20
CHUNKS = 64
#: Pause between chunks of the slow writer [s] (the whole write would take ~1.3 s).
CHUNK_PAUSE = 0.02
#: Longest wait for a child process to start writing, to print progress or to exit [s]
#: (imports on a loaded 2-core machine take a few seconds).
PROCESS_TIMEOUT = 120.0
#: Exit code of a command stopped by SIGTERM (128 + 15).
TERMINATED = 143

SLOW_WRITER = textwrap.dedent(
    """
    import signal, sys, time
    from wip_pin import atomic
    from wip_pin.cli import _raise_terminated

    mode, target = sys.argv[1], sys.argv[2]
    chunks, chunk, pause = int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
    if mode == "named":
        atomic._open_anonymous = lambda directory: None
    signal.signal(signal.SIGTERM, _raise_terminated)
    block = b"x" * chunk
    with atomic.atomic_output(target) as stream:
        for i in range(chunks):
            stream.write(block)
            stream.flush()
            if i == 0:
                print("writing", flush=True)
            time.sleep(pause)
    print("done", flush=True)
    """
)


def start_slow_writer(mode: str, target: Path, chunks: int = CHUNKS) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-c", SLOW_WRITER, mode, str(target), str(chunks), str(CHUNK), str(CHUNK_PAUSE)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def wait_for_line(process: subprocess.Popen, expected: str) -> None:
    line = process.stdout.readline()
    assert line.strip() == expected, (line, process.stderr.read() if process.poll() is not None else "")


def open_files_in(pid: int, directory: Path) -> list[str]:
    """Targets of the process's file descriptors inside ``directory`` (an O_TMPFILE shows as '#inode (deleted)')."""
    found = []
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith(str(directory) + "/"):
            found.append(target)
    return found


@pytest.fixture
def target(tmp_path) -> Path:
    path = tmp_path / "out.bin"
    path.write_bytes(OLD)
    return path


def test_a_complete_write_replaces_the_file(target):
    with atomic.atomic_output(target) as stream:
        stream.write(b"new")
        assert target.read_bytes() == OLD  # not visible before the end
    assert target.read_bytes() == b"new"
    assert os.listdir(target.parent) == [target.name]


@pytest.mark.parametrize("mode", ["anonymous", "named", "copied"])
def test_an_exception_mid_write_keeps_the_previous_file(mode, target, monkeypatch):
    if mode == "named":
        monkeypatch.setattr(atomic, "_open_anonymous", lambda directory: None)
    if mode == "copied":
        monkeypatch.setattr(atomic, "_link_anonymous", lambda fd, path: False)
    with pytest.raises(RuntimeError, match="disk on fire"):
        with atomic.atomic_output(target) as stream:
            stream.write(b"half of the new content")
            raise RuntimeError("disk on fire")
    assert target.read_bytes() == OLD
    assert os.listdir(target.parent) == [target.name]
    with atomic.atomic_output(target) as stream:  # and the same mode completes a write
        stream.write(b"new")
    assert target.read_bytes() == b"new" and os.listdir(target.parent) == [target.name]


def test_unwritable_targets_are_output_errors(tmp_path):
    with pytest.raises(OutputError, match="does not exist"):
        with atomic.atomic_output(tmp_path / "missing" / "x.json"):
            pass
    with pytest.raises(OutputError, match="is a directory"):
        with atomic.atomic_output(tmp_path):
            pass
    assert os.listdir(tmp_path) == []


def test_sigkill_during_a_large_write_leaves_the_previous_file(target):
    control = target.parent / "control.bin"
    writer = start_slow_writer("anonymous", control, chunks=3)
    wait_for_line(writer, "writing")
    assert writer.wait(PROCESS_TIMEOUT) == 0
    assert control.stat().st_size == 3 * CHUNK  # the writer does write when left alone
    control.unlink()

    writer = start_slow_writer("anonymous", target)
    wait_for_line(writer, "writing")
    in_progress = open_files_in(writer.pid, target.parent)
    assert in_progress and all("(deleted)" in name for name in in_progress)  # the anonymous file, mid-write
    writer.send_signal(signal.SIGKILL)
    assert writer.wait(PROCESS_TIMEOUT) == -signal.SIGKILL
    assert target.read_bytes() == OLD
    assert os.listdir(target.parent) == [target.name]


@pytest.mark.parametrize("mode", ["anonymous", "named"])
def test_sigterm_during_a_large_write_leaves_the_previous_file(mode, target):
    writer = start_slow_writer(mode, target)
    wait_for_line(writer, "writing")
    if mode == "named":
        stray = [name for name in os.listdir(target.parent) if name.startswith(atomic.TEMP_PREFIX)]
        assert len(stray) == 1  # the named temporary file exists while writing ...
    writer.send_signal(signal.SIGTERM)
    writer.wait(PROCESS_TIMEOUT)
    assert "Terminated" in writer.stderr.read()
    assert target.read_bytes() == OLD
    assert os.listdir(target.parent) == [target.name]  # ... and is gone after the signal


def _fail_at_fsync(fd):
    raise OSError(28, "No space left on device")


def _trajectory(wip):
    return wip_pin.simulate(wip, wip_pin.InitialState(alpha=0.1), wip_pin.SimulationOptions(0.1, dt=0.01))


def test_every_api_writer_goes_through_atomic_output(tmp_path, monkeypatch, default_wip):
    from wip_pin.simulation.plotting import write_plot
    from wip_pin.viewer import export_html

    trajectory = _trajectory(default_wip)
    writers = {
        "p.toml": lambda path: wip_pin.save_parameters(wip_pin.WipParameters.default(), path),
        "run.npz": lambda path: wip_pin.save_trajectory(trajectory, path),
        "run.png": lambda path: write_plot(trajectory, path),
        "run.html": lambda path: export_html(trajectory, path),
        "notes.md": lambda path: atomic.write_text_atomic(path, "text"),
    }
    for name in writers:
        (tmp_path / name).write_bytes(OLD)
    monkeypatch.setattr(os, "fsync", _fail_at_fsync)  # the last step before the rename fails
    for name, write in writers.items():
        with pytest.raises(OutputError, match="No space left"):
            write(tmp_path / name)
    assert sorted(os.listdir(tmp_path)) == sorted(writers)
    assert all((tmp_path / name).read_bytes() == OLD for name in writers)


def test_every_command_line_writer_goes_through_atomic_output(tmp_path, monkeypatch, capfd, default_wip):
    run = tmp_path / "input.npz"
    wip_pin.save_trajectory(_trajectory(default_wip), run)
    params = tmp_path / "input.toml"
    wip_pin.save_parameters(wip_pin.WipParameters.default(), params)
    inputs = {path: path.read_bytes() for path in (run, params)}
    check = ["check", "--states", "2", "--only", "constraint_eqn1"]
    simulate = ["simulate", "--duration", "0.05", "--dt", "0.01", "--no-crosscheck"]
    commands = {  # one output per command: each writer meets the failure itself
        ("robot.urdf",): ["urdf", "--out", "{}"],
        ("params.toml",): ["params", "--params", str(params), "--out", "{}"],
        ("report.json",): [*check, "--json", "{}"],
        ("errata.md",): [*check, "--markdown", "{}"],
        ("sim.npz",): [*simulate, "--out", "{}"],
        ("sim.png",): [*simulate, "--plot", "{}"],
        ("sim.html",): [*simulate, "--html", "{}"],
        ("replay.html",): ["replay", str(run), "--html", "{}"],
    }
    monkeypatch.setattr(os, "fsync", _fail_at_fsync)
    for names, template in commands.items():
        for name in names:
            (tmp_path / name).write_bytes(OLD)
        paths = iter(str(tmp_path / name) for name in names)
        argv = [next(paths) if a == "{}" else a for a in template]
        assert main(argv) == 2, argv
        err = capfd.readouterr().err.strip().splitlines()
        assert err[-1].startswith(f"wip-pin {argv[0]}: error: ") and "No space left" in err[-1], err
        assert all((tmp_path / name).read_bytes() == OLD for name in names), names
    expected = {name for names in commands for name in names} | {run.name, params.name}
    assert set(os.listdir(tmp_path)) == expected  # no temporary file anywhere
    assert {path: path.read_bytes() for path in inputs} == inputs


class StderrWatcher:
    """Collects a child's standard error in the background and waits for a marker in it."""

    def __init__(self, process: subprocess.Popen):
        self.process = process
        self.text = ""
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        while chunk := os.read(self.process.stderr.fileno(), 4096):
            self.text += chunk.decode(errors="replace")

    def wait_for(self, marker: str) -> None:
        deadline = time.monotonic() + PROCESS_TIMEOUT
        while marker not in self.text:
            assert self.process.poll() is None, self.text
            assert time.monotonic() < deadline, self.text
            time.sleep(0.05)

    def finish(self) -> str:
        self.process.wait(PROCESS_TIMEOUT)
        self._thread.join(PROCESS_TIMEOUT)
        return self.text


def _processes_with(marker: str) -> list[int]:
    """Pids of the live processes whose environment holds ``marker`` (NAME=VALUE)."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                environment = (Path("/proc") / entry / "environ").read_bytes().split(b"\0")
            except OSError:  # gone meanwhile, or not ours to read
                continue
            if marker.encode() in environment:
                found.append(int(entry))
    return found


@pytest.mark.slow
@pytest.mark.parametrize(
    ("argv", "marker", "outputs"),
    [
        (["check", "--states", "200000", "--progress"], "check [", {"--json": "out.json", "--markdown": "out.md"}),
        (
            ["simulate", "--duration", "60", "--progress", "--no-crosscheck"],
            "simulate [",
            {"--out": "run.npz", "--plot": "run.png", "--html": "run.html"},
        ),
    ],
    ids=["check", "simulate"],
)
def test_sigterm_during_a_long_command_writes_nothing(argv, marker, outputs, tmp_path):
    existing = next(iter(outputs.values()))
    (tmp_path / existing).write_bytes(OLD)  # one output exists already, the others do not
    options = [x for option, name in outputs.items() for x in (option, str(tmp_path / name))]
    tag = f"WIP_PIN_TEST_RUN={uuid.uuid4().hex}"  # inherited by any worker process the command forks
    process = subprocess.Popen(
        [sys.executable, "-m", "wip_pin", *argv, *options],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env={**os.environ, tag.split("=")[0]: tag.split("=")[1]},
    )
    watcher = StderrWatcher(process)
    watcher.wait_for(marker)  # the long run is under way
    if argv[0] == "check":  # 200,000 states are 25 chunks: one worker per usable CPU, none with one CPU
        workers = min(usable_cpus(), 25)
        assert len(_processes_with(tag)) == 1 + (workers if workers > 1 else 0)
    process.send_signal(signal.SIGTERM)
    err = watcher.finish()
    assert process.returncode == TERMINATED, err
    assert err.strip().splitlines()[-1] == f"wip-pin {argv[0]}: terminated"
    assert "Traceback" not in err
    assert os.listdir(tmp_path) == [existing]
    assert (tmp_path / existing).read_bytes() == OLD
    assert _processes_with(tag) == [], "a worker process outlived the command"


@pytest.mark.slow
def test_ctrl_c_during_a_check_in_worker_processes_writes_nothing_and_leaves_no_worker(tmp_path):
    """Ctrl-C reaches the whole process group, workers included: one line, exit 130, every worker gone."""
    (tmp_path / "out.json").write_bytes(OLD)
    tag = f"WIP_PIN_TEST_RUN={uuid.uuid4().hex}"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "wip_pin",
            "check",
            "--states",
            "200000",
            "--progress",
            "--json",
            str(tmp_path / "out.json"),
            "--markdown",
            str(tmp_path / "out.md"),
        ],  # fmt: skip
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env={**os.environ, tag.split("=")[0]: tag.split("=")[1]},
        start_new_session=True,  # its own process group, as a terminal's foreground job
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),  # even under a suite that ignores it
    )
    watcher = StderrWatcher(process)
    watcher.wait_for("check [")
    os.killpg(process.pid, signal.SIGINT)  # what the terminal does on Ctrl-C
    err = watcher.finish()
    assert process.returncode == 130, err
    assert err.strip().splitlines()[-1] == "wip-pin check: interrupted"
    assert "Traceback" not in err
    assert os.listdir(tmp_path) == ["out.json"] and (tmp_path / "out.json").read_bytes() == OLD
    assert _processes_with(tag) == [], "a worker process outlived the command"
