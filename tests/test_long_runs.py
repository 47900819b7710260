"""Long and extreme runs: a fall ends cleanly at the ground, and no NaN or inf reaches a result.

* 60 s uncontrolled runs from large tilts (forward, backward, at the very
  limit; both robots, both integrators, a non-symmetric robot): the run
  stops at the ground contact with a clear event, the trajectory up to
  then is complete, finite and saved, and the command line's report, plot
  and replay are written.
* A 60 s run that never reaches the ground (wheels larger than the body's
  reach) completes with its energy conserved.
* NaN never becomes a verdict: a paper entry whose terms are NaN or inf
  raises ``CheckError`` (no report written), the JSON report refuses a NaN
  residual, a NaN residual is never "holds"; a simulation that overflows
  raises ``SimulationError`` instead of returning NaN.

Not repeated here: ``tests/test_simulate.py`` (a 60 s fall from 0.5 rad,
RK4 and adaptive agreeing on the contact time, a NaN controller raising
``SimulationError``) and ``tests/test_cli_simulate.py`` (the same fall from
the command line).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from helpers.robots import ROBOTS
from helpers.swinging import swinging_parameters
from helpers.urdf_edits import COM_OFFSET, with_com_offset

import wip_pin
from wip_pin.cli import main
from wip_pin.paper import REGISTRY, CheckError, run_check
from wip_pin.paper.check import ReadingResult
from wip_pin.paper.printed.entry import Entry
from wip_pin.paper.readings import ALL_READINGS
from wip_pin.paper.report import report_to_json
from wip_pin.paper.residuals import HOLDS_TOLERANCE
from wip_pin.simulation.simulate import InitialState, SimulationError, SimulationOptions, simulate
from wip_pin.simulation.trajectory import load_trajectory

#: The issue's long run [s], and the step used for it [s] (a fall lasts
#: under a second; the step only sets the sample density).
LONG_RUN = 60.0
LONG_RUN_DT = 5e-3
#: Height of the body's lowest point at the recorded contact [m]: the
#: contact time is bisected to 1e-12 s (RK4) or found by solve_ivp's event
#: root finder, so the clearance is rounding-level.
CONTACT_CLEARANCE_TOLERANCE = 1e-9
#: Energy balance of a fall, relative to |E0| [-]: the motors do no work,
#: so E stays E0 up to the integrator's error at 5 ms over the fall
#: (measured 5e-9 for RK4, 1e-10 adaptive); a lost term gives order one.
FALL_ENERGY_TOLERANCE = 1e-6
#: Energy drift of the 60 s swing, relative [-]: RK4 at 5 ms over 12000
#: steps of a pendulum swinging through the bottom (measured 2.8e-5, the
#: h^4 error accumulating); order one if a term were missing.
SWING_ENERGY_TOLERANCE = 1e-3
#: A torque beyond any physical motor [N m]: with it the state overflows
#: double precision within a few steps.
OVERFLOWING_TORQUE = 1e200


def _finite_json(text: str):
    """Parse JSON that must hold only finite numbers (NaN, Infinity are refused)."""

    def refuse(constant):
        raise AssertionError(f"non-finite number {constant} in a report")

    return json.loads(text, parse_constant=refuse)


def assert_clean_fall(wip: wip_pin.WipModel, trajectory: wip_pin.Trajectory) -> None:
    """The run stopped at the ground, with a clear event, complete and finite up to then."""
    assert trajectory.metadata["outcome"] == "ground_contact"
    (event,) = trajectory.metadata["events"]
    assert event["kind"] == "ground_contact"
    assert "reached the ground" in event["message"] and "stops there" in event["message"]
    assert trajectory.time[-1] == event["time"] < LONG_RUN
    alphas = trajectory.q_paper[:, 3]
    clearances = np.array([wip.ground_clearance(a) for a in alphas])
    assert abs(clearances[-1]) < CONTACT_CLEARANCE_TOLERANCE
    assert np.all(clearances[:-1] >= 0.0)
    for name in ("time", "q", "q_paper", "nu", "tau", "energy", "momenta", "constraint_residual"):
        assert np.all(np.isfinite(getattr(trajectory, name))), name
    invariants = trajectory.metadata["invariants"]
    assert all(math.isfinite(v) for v in _numbers(invariants))
    assert invariants["energy_balance_relative"] < FALL_ENERGY_TOLERANCE


def _numbers(value):
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return []
    if isinstance(value, dict):
        return [x for v in value.values() for x in _numbers(v)]
    if isinstance(value, (list, tuple)):
        return [x for v in value for x in _numbers(v)]
    return [float(value)]


@pytest.mark.parametrize("robot", sorted(ROBOTS))
@pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
@pytest.mark.parametrize("direction", [1.0, -1.0], ids=["forward", "backward"])
def test_a_60_s_fall_from_a_large_tilt_ends_at_the_ground(robot, integrator, direction, tmp_path):
    wip = wip_pin.load_wip(ROBOTS[robot]())
    alpha0 = direction * 0.9 * wip.tilt_limit()
    options = SimulationOptions(LONG_RUN, dt=LONG_RUN_DT, integrator=integrator)
    trajectory = simulate(wip, InitialState(alpha=alpha0, yaw_rate=0.5), options)
    assert_clean_fall(wip, trajectory)
    assert np.sign(trajectory.q_paper[-1, 3]) == direction
    path = tmp_path / "fall.npz"
    wip_pin.save_trajectory(trajectory, path)
    loaded = load_trajectory(path)
    assert np.array_equal(loaded.q, trajectory.q) and loaded.metadata["events"] == trajectory.metadata["events"]


def test_a_fall_of_a_nonsymmetric_robot_ends_at_the_ground(tmp_path):
    path = tmp_path / "offset.urdf"
    path.write_text(with_com_offset(wip_pin.WipParameters.default(), *COM_OFFSET))
    wip = wip_pin.load_wip(path)
    trajectory = simulate(wip, InitialState(alpha=1.2), SimulationOptions(LONG_RUN, dt=LONG_RUN_DT))
    assert_clean_fall(wip, trajectory)


def test_a_run_starting_at_the_tilt_limit_stops_at_once(default_wip):
    limit = default_wip.tilt_limit()
    trajectory = simulate(default_wip, InitialState(alpha=limit), SimulationOptions(LONG_RUN, dt=LONG_RUN_DT))
    assert_clean_fall(default_wip, trajectory)
    assert len(trajectory) == 2 and trajectory.time[-1] < LONG_RUN_DT


def test_the_command_line_reports_a_fall_and_writes_everything(capsys, tmp_path):
    out, plot, html = tmp_path / "fall.npz", tmp_path / "fall.png", tmp_path / "fall.html"
    argv = ["simulate", "--alpha0", "1.4", "--controller", "none", "--duration", "60", "--json", "--no-progress"]
    code = main([*argv, "--out", str(out), "--plot", str(plot), "--html", str(html)])
    stdout, err = capsys.readouterr()
    assert code == 0, err
    facts = _finite_json(stdout)
    assert facts["outcome"] == "ground_contact" and facts["simulated_time"] < LONG_RUN
    (event,) = facts["events"]
    assert f"wip-pin simulate: {event['message']}" in err.splitlines()
    assert all(math.isfinite(v) for v in _numbers(facts))
    loaded = load_trajectory(out)
    assert loaded.time[-1] == event["time"]
    assert plot.read_bytes().startswith(b"\x89PNG") and html.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")


@pytest.mark.slow
def test_a_60_s_swing_that_never_touches_the_ground_completes(capsys, tmp_path):
    params = tmp_path / "swing.toml"
    wip_pin.save_parameters(swinging_parameters(wip_pin.WipParameters.default()), params)
    out = tmp_path / "swing.npz"
    argv = ["simulate", "--params", str(params), "--alpha0", "1.0", "--controller", "none", "--duration", "60"]
    code = main([*argv, "--dt", str(LONG_RUN_DT), "--json", "--no-progress", "--no-crosscheck", "--out", str(out)])
    stdout, err = capsys.readouterr()
    assert code == 0, err
    facts = _finite_json(stdout)
    assert facts["outcome"] == "completed" and facts["events"] == [] and facts["simulated_time"] == LONG_RUN
    assert facts["invariants"]["energy_balance_relative"] < SWING_ENERGY_TOLERANCE
    trajectory = load_trajectory(out)
    assert np.max(np.abs(np.unwrap(trajectory.q_paper[:, 3]))) > math.pi  # it swung through the bottom


# -- NaN never becomes a verdict -------------------------------------------------------------------------------


def _entry(name: str, value: float, corrected_value: float | None = None) -> Entry:
    """A paper entry whose printed terms (or only its corrected ones) are ``value``."""

    def terms(ctx, corrected=False):
        n = len(ctx.alpha)
        if corrected and corrected_value is not None:
            return {"": [np.full(n, corrected_value), np.zeros(n)]}
        return {"": [np.full(n, value), -np.full(n, value if math.isfinite(value) else 0.0)]}

    return Entry(
        id=name,
        section=REGISTRY.entries[0].section,
        title="a broken entry",
        printed_latex="0 = 0",
        terms=terms,
        dims={"": "kg m^2 s^-2"},
        corrected_latex=None if corrected_value is None else "0 = 0",
        explicit=False,
    )


@pytest.mark.parametrize(
    "entry",
    [_entry("nan_term", float("nan")), _entry("inf_term", float("inf")), _entry("nan_correction", 0.0, float("nan"))],
    ids=lambda e: e.id,
)
def test_a_non_finite_term_is_an_error_never_a_verdict(entry, default_wip):
    with pytest.raises(CheckError, match=entry.id):
        run_check(default_wip, states=4, seed=0, entries=[entry], units=False)


def test_a_finite_entry_of_the_same_shape_is_evaluated(default_wip):
    """The broken entries above differ from a working one only in their numbers."""
    report = run_check(default_wip, states=4, seed=0, entries=[_entry("zero", 0.0, 0.0)], units=False)
    (result,) = report.results
    assert result.verdict == "holds" and result.corrected_holds is True


def test_a_nan_entry_from_the_command_line_writes_no_report(monkeypatch, tmp_path):
    broken = _entry("nan_term", float("nan"))
    monkeypatch.setattr(REGISTRY, "entries", [*REGISTRY.entries, broken])
    report = tmp_path / "report.json"
    try:
        code = main(["check", "--states", "3", "--only", "nan_term", "--json", str(report)])
    except CheckError:  # a bug of ours, not bad input: it escapes as CheckError
        code = None
    assert code != 0  # never "every corrected form holds"
    assert not report.exists() and list(tmp_path.iterdir()) == []


def test_a_nan_residual_is_never_holds_and_never_reported(default_wip):
    nan = ReadingResult(ALL_READINGS[0], float("nan"))
    assert nan.verdict == "fails"
    assert ReadingResult(ALL_READINGS[0], 0.5 * HOLDS_TOLERANCE).verdict == "holds"
    report = run_check(default_wip, states=3, seed=0, entries=[REGISTRY.entries[0]], units=False)
    report_to_json(report)  # a finite report is written
    report.results[0].readings[0].max_rel_residual = float("nan")
    with pytest.raises(ValueError, match="non-finite"):
        report_to_json(report)


class OverflowingTorque:
    """Zero torque, then a torque no motor has: the state overflows double precision."""

    name = "overflow"

    def torque(self, t, alpha, alpha_dot, forward_velocity, yaw_rate):
        value = OVERFLOWING_TORQUE if t > 0.01 else 0.0
        return (value, value)

    def describe(self):
        return {"name": self.name}


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # on the way to the error
@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
@pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
def test_an_overflowing_run_raises_instead_of_returning_inf(default_wip, integrator):
    options = SimulationOptions(1.0, dt=0.01, integrator=integrator)
    with pytest.raises(SimulationError, match="non-finite"):
        simulate(default_wip, InitialState(alpha=0.1), options, OverflowingTorque())
