"""``wip-pin bench`` smoke run, the timing helper, and the rolling constraints of the benchmarks' larger robot.

No wall-clock time is asserted anywhere: speed is measured by the
benchmarks, not tested. What is tested is that the smoke run works and
reports every row, and that the constrained dynamics the benchmarks time
are right (computed two ways).
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from robots import relative_difference

import wip_pin
from wip_pin.bench.suite import GROUPS
from wip_pin.bench.tiago_rolling import (
    RollingDynamics,
    RollingWheel,
    compute_projected_accelerations,
    compute_rolling_constraints,
    compute_rolling_drift,
    load_tiago_rolling,
)
from wip_pin.bench.timing import compare_interleaved, cpu_model
from wip_pin.cli import main
from wip_pin.engine.constraints import compute_constraint_matrix

#: KKT solve against the explicit projection on TIAGo (nv 51): both direct
#: solves of well-conditioned systems, they agree to ~1e-14 relative.
TWO_PATHS_AGREEMENT = 1e-10
#: A a = 0 and the drift to rounding of the frame Jacobians [m/s^2 per unit].
CONSTRAINT_ROUNDING = 1e-12
#: Two orthonormal row bases of the same 3-D row space: |A1 - A1 A2^T A2| to rounding [-].
ROW_SPACE_ROUNDING = 1e-12
#: Drift of the rolling rows at velocities of order one: zero up to the
#: rounding of Pinocchio's accelerations (~1e-15 |v|^2) [m/s^2].
DRIFT_ROUNDING = 1e-10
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
    expected_starts = ("reduced dynamics", "floor:", "check throughput", "simulation:", "replay export:", "scaling:")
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
    assert "pin.forwardDynamics" in result.stdout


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


# -- the constrained dynamics the benchmarks time --------------------------------------


@pytest.fixture(scope="module")
def tiago():
    model, wheels = load_tiago_rolling()
    return model, wheels, RollingDynamics(model, wheels)


def test_tiago_kkt_solve_agrees_with_the_projection(tiago):
    model, _, rolling = tiago
    data = model.createData()
    rng = np.random.default_rng(6)
    assert rolling.A.shape == (3, model.nv)  # two coaxial wheels: shared lateral row
    for _ in range(10):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        v = rolling.S @ rng.normal(size=rolling.S.shape[1])
        tau = rng.normal(size=model.nv)
        a_kkt = rolling.accelerations(q, v, tau)
        a_projected = compute_projected_accelerations(model, data, q, v, tau, rolling.S)
        assert relative_difference(a_kkt, a_projected) < TWO_PATHS_AGREEMENT
        assert np.max(np.abs(rolling.A @ a_kkt)) < CONSTRAINT_ROUNDING * (1.0 + np.abs(a_kkt).max())


def test_tiago_wheels_roll_on_the_ground(tiago):
    model, wheels, _ = tiago
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    for wheel in wheels:
        # PMB2: the wheel centres are at the wheel radius above the floor, 0.2022 m either side
        assert wheel.radius == pytest.approx(0.0985, abs=1e-12)
        assert abs(data.oMf[wheel.frame].translation[1]) == pytest.approx(0.2022, abs=1e-12)


def test_generic_rolling_rows_match_the_core_constraints(wip, rng):
    """On the WIP, the generic wheel-frame construction spans the same rows as wip_pin.engine.constraints."""
    structure = wip.structure
    wheels = [
        RollingWheel(wip.wheel_frames.left, structure.left.axis_in_joint, wip.wheel_radius),
        RollingWheel(wip.wheel_frames.right, structure.right.axis_in_joint, wip.wheel_radius),
    ]
    data = wip.model.createData()
    for _ in range(10):
        q = wip.configuration(*rng.uniform(-2, 2, 2), *rng.uniform(-3, 3, 2), *rng.uniform(-3, 3, 2))
        generic = compute_rolling_constraints(wip.model, data, q, wheels)
        core = compute_constraint_matrix(wip, q)
        core = np.linalg.qr(core.T)[0].T  # orthonormal basis of the core rows
        assert generic.shape == core.shape
        assert np.max(np.abs(core - core @ generic.T @ generic)) < ROW_SPACE_ROUNDING
        drift = compute_rolling_drift(wip.model, data, q, rng.normal(size=wip.model.nv), wheels)
        assert np.max(np.abs(drift)) < DRIFT_ROUNDING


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
