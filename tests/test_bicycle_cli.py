"""``wip-pin bicycle``: output, JSON, plot, short simulation, one-line errors with exit code 2."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from wip_pin.bicycle import WhippleParameters
from wip_pin.cli import main

#: Published critical speeds (Meijaard et al. 2007) [m/s] and the acceptance tolerance [m/s].
WEAVE_SPEED = 4.29238253634111
CAPSIZE_SPEED = 6.02426201538837
SPEED_TOLERANCE = 1e-9


def test_prints_critical_speeds_and_writes_json_and_plot(tmp_path, capsys):
    out_json, out_png = tmp_path / "eig.json", tmp_path / "eig.png"
    code = main(["bicycle", "--speeds", "0:10:0.25", "--json", str(out_json), "--plot", str(out_png)])
    assert code == 0
    printed = capsys.readouterr().out
    assert "weave speed   4.292382536" in printed
    assert "capsize speed 6.024262015" in printed
    assert printed.count("m/s  ") == 11  # eigenvalues at 0, 1, ..., 10 m/s
    document = json.loads(out_json.read_text())
    assert document["weave_speed"] == pytest.approx(WEAVE_SPEED, abs=SPEED_TOLERANCE)
    assert document["capsize_speed"] == pytest.approx(CAPSIZE_SPEED, abs=SPEED_TOLERANCE)
    assert document["double_root_speed"] == pytest.approx(0.68428307889246, abs=SPEED_TOLERANCE)  # Table 2
    assert len(document["eigenvalues"]) == 41
    first = document["eigenvalues"][0]
    assert first["speed"] == 0.0 and len(first["values"]) == 4 and all(len(x) == 2 for x in first["values"])
    # At rest the benchmark's eigenvalues are +-3.13164324790656 and +-5.53094371765393 (Meijaard, Table 2).
    real = sorted(x[0] for x in first["values"])
    np.testing.assert_allclose(
        real, [-5.53094371765393, -3.13164324790656, 3.13164324790656, 5.53094371765393], atol=1e-9
    )
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_params_file_and_round_trip_outputs(tmp_path, capsys):
    params = tmp_path / "bike.toml"
    params.write_text(WhippleParameters.benchmark().with_values(c=0.1).to_toml())
    urdf = tmp_path / "bike.urdf"
    code = main(["bicycle", "--params", str(params), "--speeds", "0:10:0.5", "--write-urdf", str(urdf)])
    assert code == 0
    assert "weave speed" in capsys.readouterr().out
    assert main(["bicycle", "--urdf", str(urdf), "--speeds", "3:8:0.5"]) == 0


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0], err
    return err[0]


@pytest.mark.parametrize(
    ("content", "fragment"),
    [
        ("w = 1.0\n", "missing"),
        (WhippleParameters.benchmark().to_toml().replace("m_B = 85.0", "m_B = -85.0"), "'m_B'"),
        ("not toml [", "not valid TOML"),
    ],
)
def test_bad_parameters_exit_2_with_one_line(tmp_path, capsys, content, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(content)
    out = tmp_path / "out.json"
    assert main(["bicycle", "--params", str(path), "--json", str(out)]) == 2
    assert fragment in _one_line_error(capsys)
    assert not out.exists()
    assert path.read_text() == content


@pytest.mark.parametrize("speeds", ["0:10", "10:0:1", "0:10:-1", "a:b:c", "0:nan:1"])
def test_bad_speeds_exit_2(capsys, speeds):
    assert main(["bicycle", f"--speeds={speeds}"]) == 2
    assert "--speeds" in _one_line_error(capsys)


def test_missing_output_directory_exits_2(tmp_path, capsys):
    assert main(["bicycle", "--json", str(tmp_path / "no" / "x.json")]) == 2
    assert "does not exist" in _one_line_error(capsys)


def test_bad_simulation_option_exits_2(capsys):
    assert main(["bicycle", "--simulate", "--duration", "0"]) == 2
    assert "--duration" in _one_line_error(capsys)


def test_short_simulation_writes_a_run(tmp_path, capsys):
    out = tmp_path / "run.npz"
    code = main(
        ["bicycle", "--simulate", "--speed", "5", "--roll-rate0", "0.2", "--duration", "0.1", "--out", str(out)]
    )
    assert code == 0
    assert "energy drift" in capsys.readouterr().out
    with np.load(out) as run:
        assert str(run["kind"]) == "whipple_bicycle"
        assert run["q"].shape == (11, 12) and run["moore_q"].shape == (11, 8)
        assert "<robot" in str(run["urdf"])
        assert run["moore_u"][0, 3] == pytest.approx(0.2)


def test_unknown_plot_format_exits_2_before_any_work(tmp_path, capsys):
    out = tmp_path / "eig.json"
    assert main(["bicycle", "--plot", str(tmp_path / "eig.txt"), "--json", str(out)]) == 2
    assert "plot format" in _one_line_error(capsys)
    assert not out.exists()


def test_write_params_round_trips_and_never_overwrites_the_input(tmp_path, capsys):
    from wip_pin.bicycle import load_whipple_parameters

    written = tmp_path / "written.toml"
    assert main(["bicycle", "--speeds", "4:7:0.5", "--write-params", str(written)]) == 0
    assert load_whipple_parameters(written) == WhippleParameters.benchmark()
    capsys.readouterr()
    before = written.read_text()
    assert main(["bicycle", "--params", str(written), "--write-params", str(written)]) == 2
    assert "is an input" in _one_line_error(capsys)
    assert written.read_text() == before


def test_parameter_file_that_is_not_a_regular_file_exits_2(tmp_path, capsys):
    fifo = tmp_path / "bike.toml"
    os.mkfifo(fifo)  # no writer: an unbounded read would hang
    assert main(["bicycle", "--params", str(fifo)]) == 2
    line = _one_line_error(capsys)
    assert "bike.toml" in line and "regular file" in line


def test_parameter_file_nested_too_deeply_exits_2(tmp_path, capsys):
    path = tmp_path / "deep.toml"
    path.write_text("w = " + "[" * 100_000 + "]" * 100_000 + "\n")
    assert main(["bicycle", "--params", str(path)]) == 2
    line = _one_line_error(capsys)
    assert "deep.toml" in line and "nested too deeply" in line
