"""The shipped examples work: the two example robots, and a controller of one's own on the command line."""

import json
import math
import shutil
import sys
from pathlib import Path

import pytest
from helpers.robots import odd_robot, segway_parameters

import wip_pin
from wip_pin.cli import main
from wip_pin.paper import HOLDS_TOLERANCE, run_check

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize(("name", "expected"), [("segway", segway_parameters), ("tall_light_wide", odd_robot)])
def test_example_robots_are_the_tested_robots_and_every_correction_holds(name, expected):
    params = wip_pin.load_parameters(EXAMPLES / "robots" / f"{name}.toml")
    assert params == expected()
    report = run_check(params, states=100, seed=4, units=False)
    corrected = [r.corrected_max_rel_residual for r in report.results if r.corrected_max_rel_residual is not None]
    assert corrected and max(corrected) < HOLDS_TOLERANCE


def _simulate(capsys, monkeypatch, directory, *argv):
    monkeypatch.chdir(directory)
    monkeypatch.setattr(sys, "path", list(sys.path))  # the import of the user's module leaves no trace
    code = main(["simulate", "--no-progress", "--no-crosscheck", "--json", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_a_controller_of_ones_own_runs_from_the_command_line(capsys, monkeypatch, tmp_path):
    shutil.copy(EXAMPLES / "pitch_pd.py", tmp_path / "pitch_pd.py")
    code, out, err = _simulate(
        capsys, monkeypatch, tmp_path, "--controller", "pitch_pd:PitchPD", "--alpha0", "0.1", "--duration", "3"
    )
    assert code == 0, err
    facts = json.loads(out)
    assert facts["controller"].startswith("pitch PD")
    assert facts["outcome"] == "completed" and facts["figures"]["peak_alpha"] == pytest.approx(0.1, abs=1e-3)
    assert "pitch_pd" not in sys.modules or sys.modules["pitch_pd"].__file__.startswith(str(tmp_path))


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("nosuchmodule:Thing", "importing 'nosuchmodule' failed"),
        ("pitch_pd:Nope", "has no class 'Nope'"),
        ("pitch_pd", "unknown controller"),
        ("broken:Thing", "raised ZeroDivisionError"),
    ],
)
def test_a_bad_controller_is_one_line(spec, message, capsys, monkeypatch, tmp_path):
    shutil.copy(EXAMPLES / "pitch_pd.py", tmp_path / "pitch_pd.py")
    (tmp_path / "broken.py").write_text("1 / 0\n")
    code, _, err = _simulate(capsys, monkeypatch, tmp_path, "--controller", spec, "--duration", "0.1")
    assert code == 2 and len(err.strip().splitlines()) == 1 and message in err, err


def test_lqr_weights_from_the_command_line(capsys, monkeypatch, tmp_path):
    """A looser pitch weight lets the body lean further in the same recovery."""
    peaks = {}
    for weight in ("0.05", "0.5"):
        code, out, err = _simulate(
            capsys, monkeypatch, tmp_path, "--alpha0", "0.1", "--duration", "2", "--v-ref", "0.5",
            "--lqr-weight", f"alpha={weight}",
        )  # fmt: skip
        assert code == 0, err
        peaks[weight] = json.loads(out)["figures"]["peak_alpha"]
    assert peaks["0.5"] > peaks["0.05"] and math.isfinite(peaks["0.5"])
    code, _, err = _simulate(capsys, monkeypatch, tmp_path, "--lqr-weight", "beta=1", "--duration", "0.1")
    assert code == 2 and "NAME one of alpha" in err
    code, _, err = _simulate(
        capsys, monkeypatch, tmp_path, "--lqr-weight", "alpha=1", "--controller", "none", "--duration", "0.1"
    )
    assert code == 2 and "--lqr-weight" in err
