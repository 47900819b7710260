"""``wip-pin bench`` smoke run, the timing helper and the WIP's tilt range.

No wall-clock time is asserted anywhere: speed is measured by the
benchmarks, not tested. What is tested is that the smoke run works and
reports every row (the rolling engine's rows are tested in
tests/test_rolling_*.py).
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import wip_pin
from wip_pin.bench.suite import GROUPS
from wip_pin.bench.timing import compare_interleaved, cpu_model
from wip_pin.cli import main

#: Ground clearance at the ends of the tilt range: zero to rounding [m].
CONSTRAINT_ROUNDING = 1e-12
#: Pitch step near the ends of WipModel.clear_tilt_range [rad]: well above
#: the range's rounding (~1e-15 rad), well below any tilt that matters.
TILT_PROBE = 1e-7

REPOSITORY = Path(__file__).resolve().parent.parent


def _proc_cpu_model() -> str | None:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


#: Rows whose value is a ratio of differences of run times (marginal costs): on a loaded machine a pause in
#: the smaller run makes a difference, and so the ratio, negative (-2.33 was seen). A smoke run only checks
#: that they are reported; their sign and size are the benchmark's to judge, on a quiet machine.
DIFFERENCE_ROWS = ("scaling: check marginal cost",)


def test_quick_bench_prints_every_row_and_writes_json(tmp_path, capsys):
    """The smoke run (a few seconds) through the command line."""
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--json", str(out)]) == 0
    printed = capsys.readouterr()
    report = json.loads(out.read_text())
    assert report["quick"] is True
    cpu = _proc_cpu_model()
    if cpu is not None:
        assert report["cpu"].startswith(cpu)
    assert f"CPU: {report['cpu']}" in printed.out
    names = [row["name"] for row in report["rows"]]
    for row in report["rows"]:
        assert row["name"] in printed.out
        assert math.isfinite(row["value"])
        if not row["name"].startswith(DIFFERENCE_ROWS):
            assert row["value"] > 0.0, row["name"]
        # a smoke run is never judged against the targets
        assert row["verdict"] == ("smoke" if row["target"] else "-")
    expected_starts = (
        "reduced dynamics",
        "floor:",
        "check throughput",
        "simulation:",
        "replay export:",
        "scaling:",
        "rolling:",
    )
    for start in expected_starts:
        assert any(name.startswith(start) for name in names), start
    for group in GROUPS:
        assert f"measuring {group}" in printed.err


def test_unknown_group_is_a_one_line_error(capsys):
    assert main(["bench", "--quick", "--only", "nonsense"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nonsense" in err[0] and "reduced" in err[0]


def test_bad_json_path_is_refused_before_the_run(tmp_path, capsys):
    missing = tmp_path / "no_such_directory" / "bench.json"
    assert main(["bench", "--quick", "--json", str(missing)]) == 2
    captured = capsys.readouterr()
    assert "no_such_directory" in captured.err and len(captured.err.strip().splitlines()) == 1
    assert "measuring" not in captured.err  # nothing was run
    assert not missing.parent.exists()


def test_benchmark_script_runs_its_group():
    result = subprocess.run(
        [sys.executable, str(REPOSITORY / "benchmarks" / "reduced_dynamics.py"), "--quick"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert "reduced dynamics: WipModel.reduced_accelerations" in result.stdout
    assert "floor: the evaluator's Pinocchio calls" in result.stdout


def test_interleaved_timing_reports_every_round():
    calls = {"a": 0, "b": 0}

    def make(name):
        def fn():
            calls[name] += 1

        return fn

    comparison = compare_interleaved({"a": make("a"), "b": make("b")}, number=7, rounds=5, warmup=1)
    for name in ("a", "b"):
        timing = comparison[name]
        assert len(timing.rounds) == 5 and timing.number == 7
        assert calls[name] == 7 * (5 + 1)
        assert all(t > 0.0 and math.isfinite(t) for t in timing.rounds)
        assert timing.minimum <= timing.median
    ratios = [a / b for a, b in zip(comparison["a"].rounds, comparison["b"].rounds, strict=True)]
    assert comparison.ratio("a", "b") == pytest.approx(float(np.median(ratios)))
    assert cpu_model()


# -- the fast validation of the public reduced dynamics --------------------------------


def test_clear_tilt_range_is_where_the_body_clears_the_ground(wip):
    lo, hi = wip.clear_tilt_range()
    assert lo < 0.0 < hi
    for alpha in np.linspace(lo, hi, 2001):
        assert wip.ground_clearance(float(alpha)) >= -CONSTRAINT_ROUNDING
    for end, outward in ((lo, -1.0), (hi, 1.0)):
        if abs(end) < math.pi:  # an end inside (-pi, pi) is where the body touches the ground
            assert wip.ground_clearance(end + outward * TILT_PROBE) < 0.0
            assert wip.ground_clearance(end - outward * TILT_PROBE) > 0.0


@pytest.mark.parametrize(
    ("field", "value"),
    # (a pitch where the body is through the floor is no error: the equations of motion hold at any pitch)
    [("alpha", True), ("alpha", math.nan), ("tau_left", "1"), ("yaw_rate", math.inf), ("alpha", -math.inf)],
)
def test_fast_path_keeps_every_check(default_wip, field, value):
    state = dict(alpha=0.1, alpha_dot=0.0, forward_velocity=0.0, yaw_rate=0.0, tau_left=0.0, tau_right=0.0)
    state[field] = value
    with pytest.raises(wip_pin.StateError, match=field):
        default_wip.reduced_accelerations(**state)


def test_fast_path_and_checked_path_agree(default_wip, rng):
    """Python floats take the fast path; numpy floats and ints the checked one: same numbers."""
    for _ in range(20):
        values = [float(x) for x in (rng.uniform(-1, 1), *rng.normal(size=5))]
        fast = default_wip.reduced_accelerations(*values)
        checked = default_wip.reduced_accelerations(*(np.float64(x) for x in values))
        assert fast == checked
