"""The bad-input corpus through ``wip-pin``: one-line errors, exit code 2, no file written.

Every case of :data:`bad_inputs.cases.BAD_INPUTS` is run twice: with no
output file present (none may be created, not even a temporary one) and
with every output file already there (each must be left byte for byte as
it was). Standard error is captured at the file-descriptor level, so that
messages printed by native code (urdfdom, Pinocchio's URDF parser) count
too. A few cases also run as real ``wip-pin`` processes.

Cases already covered elsewhere, not repeated here: ``tests/test_cli.py``
(NaN/inf/tilt for ``dynamics``, missing files, unwritable ``--out``, an
output that is an input), ``tests/test_cli_simulate.py`` (``simulate``
options: zero durations and steps, tolerances, integrator, controller,
``--alpha0`` NaN and 2.0, unknown scenario, free-run options with
``--scenario``), ``tests/test_paper_report.py`` (``check --states 0``,
``--seed -1``, ``--only`` unknown), ``tests/test_viewer_cli.py`` (``replay``
options, hosts, a missing or truncated file, a file for another robot given
by ``--params``).
"""

from __future__ import annotations

import hashlib
import subprocess
import sys
from pathlib import Path

import pytest
from bad_inputs.cases import BAD_INPUTS, CORPUS, BadInput, make_trajectory_files

from wip_pin.cli import main

#: The issue asks for at least this many bad inputs.
MIN_CASES = 30
#: Content of the output files that already exist before a failing command.
SENTINEL = b"previous content of this output file\n"
#: Longest time one ``wip-pin`` process may take to fail (import and parse on a loaded machine) [s].
PROCESS_TIMEOUT = 120.0
#: Cases also run as separate ``wip-pin`` processes: native-parser errors,
#: an overflow, an argparse value and a corrupt binary file.
PROCESS_CASES = ("urdf_vector_of_four", "urdf_revolute_without_limit", "params_overflow", "trajectory_corrupt")


@pytest.fixture(scope="module")
def trajectory_dir(tmp_path_factory) -> Path:
    directory = tmp_path_factory.mktemp("trajectories")
    make_trajectory_files(directory)
    return directory


def resolve(argument: str, trajectory_dir: Path, out_dir: Path) -> str:
    """A command-line argument with its CORPUS/, TRAJ/ or OUT/ prefix replaced."""
    for prefix, directory in (("CORPUS", CORPUS), ("TRAJ", trajectory_dir), ("OUT", out_dir)):
        if argument == prefix:
            return str(directory)
        if argument.startswith(prefix + "/"):
            return str(directory / argument[len(prefix) + 1 :])
    return argument


def digest(path: str) -> str | None:
    file = Path(path)
    return hashlib.sha256(file.read_bytes()).hexdigest() if file.is_file() else None


def assert_one_line_error(case: BadInput, code: int, out: str, err: str) -> None:
    assert code == 2, (case.id, code, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, (case.id, err)
    assert "Traceback" not in err and "Traceback" not in out
    assert lines[0].startswith(f"wip-pin {case.command}: error: "), lines[0]
    for fragment in case.fragments:
        assert fragment in lines[0], (case.id, fragment, lines[0])
    assert "nan" not in out.lower().split(), out  # nothing half-computed reached standard output


def test_the_corpus_is_large_and_every_file_is_a_case():
    assert len(BAD_INPUTS) >= MIN_CASES
    assert len({case.id for case in BAD_INPUTS}) == len(BAD_INPUTS)
    used = {argument[len("CORPUS/") :] for case in BAD_INPUTS for argument in case.inputs}
    files = {str(p.relative_to(CORPUS)) for p in CORPUS.glob("*/*") if p.suffix in (".toml", ".urdf")}
    assert files <= used, files - used
    for path in CORPUS.glob("*/*"):
        if path.suffix in (".toml", ".urdf") and path.stat().st_size:
            assert b"BAD INPUT" in path.read_bytes()[:200], path  # each file says what is wrong with it


@pytest.mark.parametrize("existing", [False, True], ids=["no_output_yet", "outputs_exist"])
@pytest.mark.parametrize("case", BAD_INPUTS, ids=lambda case: case.id)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(case, existing, capfd, tmp_path, trajectory_dir):
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    argv = [resolve(a, trajectory_dir, out_dir) for a in case.argv]
    outputs = [resolve(a, trajectory_dir, out_dir) for a in case.outputs]
    if existing:
        for path in outputs:
            if Path(path).parent.is_dir():
                Path(path).write_bytes(SENTINEL)
    before_outputs = {path: digest(path) for path in outputs}
    inputs = [resolve(a, trajectory_dir, out_dir) for a in case.inputs]
    before_inputs = {path: digest(path) for path in inputs}
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    captured = capfd.readouterr()
    assert_one_line_error(case, code, captured.out, captured.err)
    assert {path: digest(path) for path in outputs} == before_outputs
    assert {path: digest(path) for path in inputs} == before_inputs  # inputs are never touched
    written = {str(p.relative_to(out_dir)) for p in out_dir.rglob("*")}  # no new file, no temporary file
    assert written == {str(Path(p).relative_to(out_dir)) for p in outputs if before_outputs[p] is not None}


@pytest.mark.parametrize("name", PROCESS_CASES)
def test_bad_input_in_a_real_process(name, tmp_path, trajectory_dir):
    (case,) = [c for c in BAD_INPUTS if c.id == name]
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    argv = [resolve(a, trajectory_dir, out_dir) for a in case.argv]
    result = subprocess.run(
        [sys.executable, "-m", "wip_pin", *argv],
        capture_output=True,
        text=True,
        timeout=PROCESS_TIMEOUT,
    )
    assert_one_line_error(case, result.returncode, result.stdout, result.stderr)
    assert list(out_dir.iterdir()) == []
