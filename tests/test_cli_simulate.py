"""`wip-pin simulate`: files that reload, plots that show curves, summaries, exit codes, progress."""

import io
import json

import numpy as np
import pytest
from matplotlib import image

import wip_pin
from wip_pin.cli import main
from wip_pin.progress import ProgressBar
from wip_pin.simulation.plotting import FIGURE_DPI, FIGURE_SIZE, PANEL_GRID
from wip_pin.simulation.scenarios import get_scenario, run_scenario
from wip_pin.simulation.trajectory import load_trajectory

#: Panels of the figure: 5 rows by 2 columns; the last one holds the text summary.
TEXT_PANEL = PANEL_GRID[0] * PANEL_GRID[1] - 1
#: A pixel is part of a curve when its channels spread by more than this
#: [0-1]: the curves are coloured, while axes, ticks, grid and text are grey.
COLOUR_SPREAD = 0.25
#: A plot panel shows a curve when at least this fraction of its pixels is
#: coloured [-]: one curve across the panel gives ~0.4 % and more, a legend
#: alone 0.03 %, empty axes 0.
MIN_CURVE_FRACTION = 0.002
#: The text panel shows its summary when this fraction of its pixels is not
#: background [-] (measured ~4 %).
MIN_TEXT_INK = 0.02
#: A pixel counts as background when every channel is above this [0-1].
BACKGROUND_LEVEL = 0.98


def run(capsys, *argv):
    code = main(["simulate", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def panel_ink(path):
    """(fraction of non-background pixels, fraction of coloured pixels) of each panel of a PNG, row by row."""
    pixels = image.imread(str(path))[:, :, :3]
    rows, cols = PANEL_GRID
    height, width = pixels.shape[0] // rows, pixels.shape[1] // cols
    out = []
    for i in range(rows):
        for j in range(cols):
            cell = pixels[i * height : (i + 1) * height, j * width : (j + 1) * width]
            ink = float(np.mean(np.any(cell < BACKGROUND_LEVEL, axis=2)))
            coloured = float(np.mean(cell.max(axis=2) - cell.min(axis=2) > COLOUR_SPREAD))
            out.append((ink, coloured))
    return out


def check_plot_shows_curves(path):
    """Raise AssertionError unless every plot panel shows a coloured curve and the text panel has text."""
    panels = panel_ink(path)
    for k, (ink, coloured) in enumerate(panels):
        if k == TEXT_PANEL:
            assert ink >= MIN_TEXT_INK, (k, ink)
        else:
            assert coloured >= MIN_CURVE_FRACTION, (k, coloured)


def test_the_plot_check_catches_blank_images(tmp_path):
    """The plot check can fail: a white PNG and a figure of empty axes are refused."""
    blank = tmp_path / "blank.png"
    image.imsave(str(blank), np.ones((1300, 1200, 3)))
    with pytest.raises(AssertionError):
        check_plot_shows_curves(blank)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=FIGURE_SIZE, dpi=FIGURE_DPI)
    FigureCanvasAgg(figure)
    figure.subplots(*PANEL_GRID)
    empty = tmp_path / "empty.png"
    figure.savefig(str(empty))
    with pytest.raises(AssertionError):
        check_plot_shows_curves(empty)


def test_scenario_run_writes_files_that_reload(capsys, tmp_path):
    out, plot = tmp_path / "run.npz", tmp_path / "run.png"
    code, stdout, err = run(capsys, "--scenario", "recover", "--out", str(out), "--plot", str(plot), "--json")
    assert code == 0, err
    facts = json.loads(stdout)
    assert facts["figures"]["passed"] and facts["outcome"] == "completed"
    loaded = load_trajectory(out)
    direct, result = run_scenario(wip_pin.load_wip(wip_pin.WipParameters.default()), get_scenario("recover"))
    for name in ("time", "q", "q_paper", "nu", "tau", "energy", "momenta", "constraint_residual"):
        assert np.array_equal(getattr(loaded, name), getattr(direct, name)), name
    assert loaded.metadata["scenario_result"] == facts["figures"] == result.to_dict()
    assert loaded.metadata["invariants"] == facts["invariants"]
    assert loaded.params == wip_pin.WipParameters.default()
    width, height = (round(FIGURE_DPI * size) for size in FIGURE_SIZE)
    assert image.imread(str(plot)).shape[:2] == (height, width)
    check_plot_shows_curves(plot)


def test_table_summary_of_a_scenario(capsys):
    code, out, _ = run(capsys, "--scenario", "turn", "--integrator", "adaptive", "--rtol", "1e-8", "--dt", "0.005")
    assert code == 0
    for text in ("scenario: turn", "integrator: adaptive", "energy_balance", "contact_speed", "p1_residual"):
        assert text in out
    for text in ("settling time", "steady |yaw err|", "peak torque", "verdict: PASS"):
        assert text in out


def test_an_unpowered_fall_stops_at_the_ground(capsys, tmp_path):
    out = tmp_path / "fall.npz"
    args = ("--alpha0", "0.5", "--controller", "none", "--duration", "60", "--out", str(out))
    code, stdout, err = run(capsys, *args)
    assert code == 0
    assert "reached the ground" in err and "outcome: ground_contact" in stdout
    loaded = load_trajectory(out)
    assert loaded.metadata["events"][0]["kind"] == "ground_contact"
    assert loaded.time[-1] < 60.0 and np.all(np.isfinite(loaded.q))


def test_missed_figures_exit_1(capsys):
    code, out, _ = run(capsys, "--scenario", "recover", "--torque-limit", "0.07", "--dt", "0.005")
    assert code == 1
    assert "verdict: FAIL" in out and "ground" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--scenario", "nope"], "unknown scenario 'nope': valid are drive, figure_eight, recover, turn"),
        (["--alpha0", "nan"], "'--alpha0' = nan"),
        (["--alpha0", "2.0"], "where the body clears the ground"),
        (["--duration", "0"], "'--duration' = 0.0"),
        (["--duration", "-3"], "'--duration' = -3.0"),
        (["--dt", "0"], "'--dt' = 0.0"),
        (["--dt", "10", "--duration", "1"], "'--dt' = 10.0"),
        (["--integrator", "adaptive", "--rtol", "0"], "'--rtol' = 0.0"),
        (["--atol", "-1"], "'--atol' = -1.0"),
        (["--integrator", "euler"], "unknown integrator 'euler': valid are adaptive, rk4"),
        (["--controller", "pid"], "unknown controller 'pid': valid are lqr, none"),
        (["--scenario", "recover", "--alpha0", "0.1"], "'--alpha0' = 0.1"),
        (["--torque-limit", "-1"], "'--torque-limit' = -1.0"),
        (["--params", "/nonexistent.toml"], "no such parameter file"),
        (["--urdf", "/nonexistent.urdf"], "no such URDF file"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_no_file(capsys, tmp_path, argv, message):
    out, plot = tmp_path / "run.npz", tmp_path / "run.png"
    code, _, err = run(capsys, *argv, "--out", str(out), "--plot", str(plot))
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_outputs_are_checked_before_the_run(capsys, tmp_path):
    params = tmp_path / "p.toml"
    wip_pin.save_parameters(wip_pin.WipParameters.default(), params)
    before = params.read_bytes()
    code, _, err = run(capsys, "--params", str(params), "--out", str(params))
    assert code == 2 and "is an input" in err
    assert params.read_bytes() == before
    code, _, err = run(capsys, "--out", str(tmp_path / "x"), "--plot", str(tmp_path / "x"))
    assert code == 2 and "--out" in err
    code, _, err = run(capsys, "--plot", "/nonexistent-dir/x.png")
    assert code == 2 and "does not exist" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.toml"]


def test_progress_only_when_asked_on_a_pipe(capsys):
    code, _, err = run(capsys, "--alpha0", "0.1", "--duration", "0.5", "--progress")
    assert code == 0 and "simulate [" in err and "100.0%" in err and "\r" not in err
    code, _, err = run(capsys, "--alpha0", "0.1", "--duration", "0.5")
    assert code == 0 and "simulate [" not in err


class FakeTerminal(io.StringIO):
    def isatty(self):
        return True


class BrokenStream(io.StringIO):
    def isatty(self):
        return True

    def write(self, text):
        raise BrokenPipeError("reader went away")


def test_progress_bar_redraws_in_place_on_a_terminal():
    stream = FakeTerminal()
    with ProgressBar("work", 2.0, "s", stream=stream) as bar:
        bar.update(1.0)
        bar.update(2.0)
    text = stream.getvalue()
    assert text.startswith("\r") and "100.0%" in text and text.endswith("\n")
    with ProgressBar("work", 2.0, stream=BrokenStream()) as bar:  # never breaks the work
        bar.update(1.0)
    assert not bar.enabled


def test_help_explains_the_options(capsys):
    with pytest.raises(SystemExit) as info:
        main(["simulate", "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for text in ("figure_eight", "--integrator", "--alpha0", "--plot", "--out", "torque limit", "examples:"):
        assert text in out
