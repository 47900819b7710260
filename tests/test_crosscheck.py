"""The corrected Case II equations, integrated on their own, reproduce the Pinocchio runs."""

import dataclasses

import pytest
from helpers.robots import segway_parameters

import wip_pin
from wip_pin.cli import main
from wip_pin.paper.corrected_systems import Case2Constants
from wip_pin.simulation.scenarios import get_scenario, run_scenario
from wip_pin.simulation.second_model import CorrectedCase2System, compare_with_case2

#: Adaptive runs at rtol 1e-10, atol 1e-12 (DOP853, sampled every 10 ms): two
#: integrations of different state variables agree to ~1e-9 in position and
#: ~1e-7 in velocity (the dense-output interpolation error of the sampling).
TIGHT = dict(integrator="adaptive", dt=0.01, rtol=1e-10, atol=1e-12)
POSITION_AGREEMENT = 1e-7  # [m]
VELOCITY_AGREEMENT = 1e-5  # [rad/s, m/s]


def short(name, duration):
    return dataclasses.replace(get_scenario(name), duration=duration)


@pytest.mark.parametrize("params", [wip_pin.WipParameters.default(), segway_parameters()])
@pytest.mark.parametrize("name", ["recover", "turn"])
def test_case2_run_agrees_with_pinocchio(params, name):
    wip = wip_pin.load_wip(params)
    scenario = short(name, 1.5)
    trajectory, _ = run_scenario(wip, scenario, **TIGHT)
    agreement = compare_with_case2(wip, trajectory, scenario, **TIGHT)
    assert agreement.samples == len(trajectory)
    assert agreement.position < POSITION_AGREEMENT
    assert agreement.pitch < POSITION_AGREEMENT
    assert agreement.velocity < VELOCITY_AGREEMENT


def test_a_wrong_case2_equation_is_caught(monkeypatch):
    """With h off by 1 % the second model drifts far beyond the agreement bounds: the test can fail."""
    wip = wip_pin.load_wip(wip_pin.WipParameters.default())
    scenario = short("recover", 1.5)
    trajectory, _ = run_scenario(wip, scenario, **TIGHT)
    original = Case2Constants.from_parameters

    def wrong(params):
        k = original(params)
        return dataclasses.replace(k, h=1.01 * k.h)

    monkeypatch.setattr(Case2Constants, "from_parameters", staticmethod(wrong))
    agreement = compare_with_case2(wip, trajectory, scenario, **TIGHT)
    assert agreement.velocity > 1e3 * VELOCITY_AGREEMENT


def test_non_expressible_robot_is_refused():
    text = wip_pin.build_urdf(wip_pin.WipParameters.default()).replace(
        'ixy="0" ixz="0" iyy="0.0125"', 'ixy="0" ixz="0.001" iyy="0.0125"'
    )
    with pytest.raises(wip_pin.NotExpressibleError, match="products of inertia"):
        CorrectedCase2System(wip_pin.load_wip(text))


def test_simulate_reports_the_second_model_and_writes_html(tmp_path, capsys):
    html = tmp_path / "run.html"
    code = main(["simulate", "--scenario", "turn", "--html", str(html)])
    out = capsys.readouterr().out
    assert code == 0
    assert "corrected Case II" in out and "max path distance" in out
    text = html.read_text()
    assert text.lstrip().lower().startswith("<!doctype html") or "<html" in text[:500].lower()
    code = main(["simulate", "--scenario", "turn", "--no-crosscheck"])
    assert code == 0 and "skipped (--no-crosscheck)" in capsys.readouterr().out
