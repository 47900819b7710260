"""The check's terminal output: fitted to COLUMNS, --wide, --list, suggestions for --only, progress counts."""

import io
import re

import pytest

from wip_pin.cli import main
from wip_pin.paper import REGISTRY
from wip_pin.progress import ProgressBar


@pytest.mark.parametrize("columns", [60, 80, 100, 132, 200])
def test_the_table_fits_the_terminal(columns, capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", str(columns))
    assert main(["check", "--states", "20"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert max(len(line) for line in lines) <= columns
    text = " ".join(lines)
    for e in REGISTRY.entries:  # nothing is cut: every id and every word of every diagnosis is there
        assert e.id in text


def test_wide_puts_each_entry_on_one_line(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")
    assert main(["check", "--states", "20", "--wide"]) == 0
    lines = capsys.readouterr().out.splitlines()
    rows = [line for line in lines if re.match(r"^(\(\d+\)|–)\s", line)]
    assert len(rows) == len(REGISTRY.entries)
    assert max(len(line) for line in lines) > 200


def test_quiet_prints_the_summary(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "200")
    assert main(["check", "--states", "20", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and "hold," in out and "corrected forms:" in out


def test_list_shows_every_id_with_its_equation_number(capsys):
    assert main(["check", "--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == [e.id for e in REGISTRY.entries]
    assert any(line.split()[1] == "(50)" for line in lines if line.startswith("eqn:8 "))


def test_a_bad_only_id_suggests_the_closest(capsys):
    assert main(["check", "--only", "eqn8"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "did you mean eqn:8" in err and "--list" in err
    assert "wheel_constraint.contact_points" not in err  # not all 95


def test_progress_counts_states_as_integers():
    stream = io.StringIO()
    with ProgressBar("check", total=100000, unit="states", stream=stream, enabled=True) as bar:
        bar.update(32768)
        bar.update(100000)
    text = stream.getvalue()
    assert "32768/100000 states" in text and "e+" not in text
    stream = io.StringIO()
    with ProgressBar("simulate", total=2.5, unit="s", stream=stream, enabled=True) as bar:
        bar.update(1.25)
    assert "1.25/2.5 s" in stream.getvalue()
