"""Hostile inputs and outputs (``bad_inputs/hostile.py``) through real ``wip-pin`` processes.

The processes are forked from a server that has imported wip_pin once (``helpers/forked_cli.py``): each
is its own process, with its own limits, descriptors, directory and exit status; the one with standard
output closed at its start is started by the shell.

Each case runs under an address-space limit (``ulimit -v``), with its files
made inside ``tmp_path`` (device nodes by ``mknod``: these tests run as
root, as CI does). It must exit 2 with one line on standard error holding
its fragments, no traceback, and leave every node it names as it was: a
device stays a device, a FIFO a FIFO, a link the same link, a file the same
bytes, and no temporary file is left in the directory.
"""

from __future__ import annotations

import hashlib
import os
import resource
import stat
import subprocess
import sys
from pathlib import Path

import pytest
from bad_inputs.hostile import HOSTILE_CASES, MEMORY_LIMIT_KIB, HostileCase, make_reference_trajectory
from bad_inputs.hostile_files import robot_text
from helpers.forked_cli import ForkedWipPin

from wip_pin.atomic import TEMP_PREFIX
from wip_pin.simulation.simulate import DEFAULT_DT

#: Longest time one hostile case may take (import, building a bomb is outside) [s].
PROCESS_TIMEOUT = 180.0
#: Address space left to a starved check beyond what its process inherits [KiB]: room for the command's start
#: (a few MB), not for the states of an equation file held at once (hundreds of MB).
STARVED_HEADROOM_KIB = 150_000
#: The issue asks for this many hostile cases at least (its list and 20 more).
MIN_CASES = 45

pytestmark = pytest.mark.skipif(os.geteuid() != 0, reason="device nodes need root (CI runs as root)")


def _limit_memory() -> None:
    limit = MEMORY_LIMIT_KIB * 1024
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


def _resolve(argument: str, directory: Path) -> str:
    return argument.replace("DIR/", f"{directory}/")


def _snapshot(path: Path) -> tuple:
    """What must not change about a path: its node type, link target, mode and (for a regular file) bytes."""
    info = os.lstat(path)
    if stat.S_ISLNK(info.st_mode):
        return ("link", os.readlink(path))
    if stat.S_ISREG(info.st_mode):
        return ("file", stat.S_IMODE(info.st_mode), hashlib.sha256(path.read_bytes()).hexdigest())
    return (stat.S_IFMT(info.st_mode), stat.S_IMODE(info.st_mode), info.st_rdev)


@pytest.fixture(scope="session")
def wip_pin_processes():
    """The fork server of this worker's ``wip-pin`` processes (session scope: no test shares a worker for it)."""
    server = ForkedWipPin()
    yield server
    server.close()


def run_wip_pin(processes: ForkedWipPin, argv: list[str], stdout, cwd: Path) -> subprocess.CompletedProcess:
    """``wip-pin *argv`` in its own process under the memory limit, standard input /dev/null, stderr captured."""
    return processes.run(argv, stdout, cwd, MEMORY_LIMIT_KIB * 1024, PROCESS_TIMEOUT)


def test_the_hostile_corpus_is_large_and_named_uniquely():
    assert len(HOSTILE_CASES) >= MIN_CASES
    assert len({case.id for case in HOSTILE_CASES}) == len(HOSTILE_CASES)


@pytest.mark.parametrize("case", HOSTILE_CASES, ids=lambda case: case.id)
def test_hostile_input_fails_closed(case: HostileCase, tmp_path, wip_pin_processes):
    directory = tmp_path / "case"
    directory.mkdir()
    case.prepare(directory)
    before = {name: _snapshot(Path(_resolve(name, directory))) for name in case.untouched}
    entries_before = set(os.listdir(directory))
    argv = [_resolve(a, directory) for a in case.argv]
    if case.stdout == "pipe":
        result = run_wip_pin(wip_pin_processes, argv, subprocess.PIPE, tmp_path)
    elif case.stdout == "closed":
        result = subprocess.run(  # the shell starts wip-pin with file descriptor 1 closed (``>&-``)
            ["sh", "-c", 'exec "$0" "$@" >&-', sys.executable, "-m", "wip_pin", *argv],
            stdin=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
            timeout=PROCESS_TIMEOUT,
            preexec_fn=_limit_memory,
            cwd=tmp_path,
        )
    else:
        with open(_resolve(case.stdout, directory), "a") as stream:  # appending: the file keeps its bytes
            result = run_wip_pin(wip_pin_processes, argv, stream, tmp_path)
    err = result.stderr
    assert result.returncode == case.code, (case.id, result.returncode, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, (case.id, err)
    assert "Traceback" not in err and "\x1b" not in err
    assert lines[0].startswith(f"wip-pin {case.argv[0]}: error: "), lines[0]
    for fragment in case.fragments:
        assert fragment in lines[0], (case.id, fragment, lines[0])
    after = {name: _snapshot(Path(_resolve(name, directory))) for name in case.untouched}
    assert after == before
    assert set(os.listdir(directory)) == entries_before  # nothing new, no temporary file
    assert not any(name.startswith(TEMP_PREFIX) for name in os.listdir(directory))


# -- what is written instead of refused -------------------------------------------------------------------------------


def test_a_symlink_to_a_regular_file_is_written_through_and_kept(tmp_path, wip_pin_processes):
    target = tmp_path / "real.toml"
    target.write_text("old\n")
    target.chmod(0o600)
    link = tmp_path / "link.toml"
    link.symlink_to(target)
    result = run_wip_pin(wip_pin_processes, ["params", "--out", str(link)], subprocess.PIPE, tmp_path)
    assert result.returncode == 0, result.stderr
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text().startswith("# wip_pin robot parameters")
    assert stat.S_IMODE(target.stat().st_mode) == 0o600  # permissions kept


def test_a_replaced_file_keeps_its_permissions(tmp_path, wip_pin_processes):
    out = tmp_path / "robot.urdf"
    out.write_text("old\n")
    out.chmod(0o640)
    result = run_wip_pin(wip_pin_processes, ["urdf", "--out", str(out)], subprocess.PIPE, tmp_path)
    assert result.returncode == 0, result.stderr
    assert stat.S_IMODE(out.stat().st_mode) == 0o640
    assert out.read_text() == robot_text()


def test_a_name_of_240_bytes_is_written(tmp_path, wip_pin_processes):
    out = tmp_path / ("n" * 235 + ".toml")  # 240 bytes: with the temporary prefix it would pass 255
    result = run_wip_pin(wip_pin_processes, ["params", "--out", str(out)], subprocess.PIPE, tmp_path)
    assert result.returncode == 0, result.stderr
    assert out.read_text().startswith("# wip_pin robot parameters")
    assert sorted(os.listdir(tmp_path)) == [out.name]


@pytest.mark.parametrize(
    ("name", "magic"),
    [("run.jpg", b"\xff\xd8\xff"), ("run.pdf", b"%PDF"), ("run.svg", b"<?xml")],
    ids=["jpg", "pdf", "svg"],
)
def test_plot_and_out_are_written_in_the_format_their_names_say(name, magic, tmp_path, capsys):
    """In this process: the formats are the point here, not the process boundary."""
    from wip_pin.cli import main

    csv = tmp_path / f"{name}.csv"
    argv = ["simulate", "--duration", "0.05", "--no-crosscheck", "--plot", str(tmp_path / name), "--out", str(csv)]
    code = main(argv)
    assert code == 0, capsys.readouterr().err
    assert (tmp_path / name).read_bytes().startswith(magic), name
    header, *rows = csv.read_text().splitlines()
    assert header.split(",")[:5] == ["time", "x", "y", "theta", "alpha"]
    assert len(rows) == round(0.05 / DEFAULT_DT) + 1  # one row a sample
    assert all(len(row.split(",")) == len(header.split(",")) for row in rows)
    assert float(rows[0].split(",")[4]) == 0.1  # alpha0 of a free run, exactly (17 digits)


def test_a_trajectory_stored_by_simulate_still_replays_within_the_limits(tmp_path, wip_pin_processes):
    run = tmp_path / "run.npz"
    make_reference_trajectory(run)
    out = tmp_path / "replay.html"
    result = run_wip_pin(wip_pin_processes, ["replay", str(run), "--html", str(out)], subprocess.PIPE, tmp_path)
    assert result.returncode == 0, result.stderr
    assert out.read_bytes().startswith(b"<!DOCTYPE html>") or b"<html" in out.read_bytes()[:200]


def test_the_forked_processes_run_under_the_memory_limit(tmp_path, wip_pin_processes):
    """The limit is the child's own: a check of an equation file at 20,000 states (held at once, about 17 kB
    each: some 340 MB, see the README's "Limits on inputs") runs out of memory with 150 MB of address space to
    spare beyond what the child inherits, and ``params`` runs at the corpus's limit."""
    # params first: the server answers once its imports are done, so its address space is measured complete
    result = run_wip_pin(wip_pin_processes, ["params"], subprocess.PIPE, tmp_path)
    assert result.returncode == 0 and result.stdout.startswith("# wip_pin robot parameters"), result.stderr
    equations = Path(__file__).resolve().parents[1] / "examples" / "equations" / "paper_case2.py"
    argv = ["check", "--equations", str(equations), "--states", "20000", "--json", str(tmp_path / "report.json")]
    limit = (wip_pin_processes.server_address_space_kib() + STARVED_HEADROOM_KIB) * 1024
    starved = wip_pin_processes.run(argv, subprocess.PIPE, tmp_path, limit, PROCESS_TIMEOUT)
    assert starved.returncode == 2 and "out of memory" in starved.stderr, (starved.returncode, starved.stderr)
    assert not (tmp_path / "report.json").exists()
