"""Rough edges a first-time user hits: the staleness hint, dynamics names, float noise in written files."""

import json
import re
import shlex

import pytest

import wip_pin
from wip_pin.cli import main

#: A number with binary rounding noise: 15 or more significant digits ending in 0000...1 or 9999...
NOISE = re.compile(r"[0-9]\.[0-9]*(0{8,}[1-9]|9{8,})[0-9]*")


def test_stale_urdf_hint_keeps_the_params_option(tmp_path, capsys):
    params = tmp_path / "heavy robot.toml"
    text = wip_pin.WipParameters.default().to_toml().replace("body_mass = 1.5", "body_mass = 3.0")
    assert text != wip_pin.WipParameters.default().to_toml()
    params.write_text(text)
    urdf = tmp_path / "wip.urdf"
    assert main(["urdf", "--out", str(urdf)]) == 0  # the default robot's URDF: stale for the heavy one
    capsys.readouterr()
    assert main(["urdf", "--params", str(params), "--check", str(urdf)]) == 1
    err = capsys.readouterr().err
    hint = re.search(r"regenerate with: (.*)\)$", err.strip())[1]
    argv = shlex.split(hint)
    assert argv[:2] == ["wip-pin", "urdf"] and "--params" in argv and argv[argv.index("--params") + 1] == str(params)
    assert main(argv[1:]) == 0  # following the hint regenerates the right robot
    capsys.readouterr()
    assert main(["urdf", "--params", str(params), "--check", str(urdf)]) == 0


def test_dynamics_table_and_json_use_the_same_names(capsys):
    assert main(["dynamics", "--alpha", "0.1", "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert main(["dynamics", "--alpha", "0.1"]) == 0
    table = capsys.readouterr().out
    names = {line.split()[0] for line in table.splitlines() if line.startswith("  ")}
    keys = {k for k in document if k not in ("robot", "state", "contact_forces")}
    keys |= {f"contact_forces.{k}" for k in document["contact_forces"]}
    assert names == keys
    assert "<WipParameters>" not in table and "<WipParameters>" not in document["robot"]
    assert "default robot" in document["robot"]


@pytest.mark.parametrize("command", [["params"], ["urdf"]])
def test_written_files_have_no_float_noise(command, capsys):
    assert main(command) == 0
    text = capsys.readouterr().out
    assert not NOISE.search(text), NOISE.search(text)[0]


def test_default_parameters_still_read_back_exactly(tmp_path):
    params = wip_pin.WipParameters.default()
    path = tmp_path / "robot.urdf"
    path.write_text(wip_pin.build_urdf(params))
    assert wip_pin.read_parameters(path) == params
    assert params.body_inertia[2] == 0.00445  # 1.5 (0.1² + 0.16²) / 12, without its binary noise


def _low_body_robot() -> wip_pin.WipParameters:
    """A body box whose bottom hangs 1 cm above the ground: it clears the ground only near upright, touches it
    at |alpha| = 0.22 rad, and is clear again near 90 degrees (the clearance is not monotonic in alpha)."""
    from wip_pin.robot.parameters import box_inertia, disc_inertia

    axial, diametral = disc_inertia(0.2, 0.05, 0.02)
    return wip_pin.WipParameters(
        body_mass=1.5,
        com_distance=0.1,
        body_inertia=box_inertia(1.5, 0.1, 0.16, 0.28),
        wheel_mass=0.2,
        wheel_radius=0.05,
        wheel_inertia_axial=axial,
        wheel_inertia_diametral=diametral,
        track_width=0.3,
    )


#: Pitch step of the brute-force scan of the ground clearance [rad].
SCAN_STEP = 1e-5


def test_tilt_limit_is_the_first_contact_even_when_the_clearance_is_not_monotonic():
    import math

    import numpy as np

    from wip_pin.exceptions import StateError
    from wip_pin.simulation.simulate import InitialState

    wip = wip_pin.load_wip(_low_body_robot())
    assert wip.ground_clearance(math.pi / 2) >= 0.0  # clear again far out: a bisection on [0, pi] is misled
    first_contact = []
    for sign in (1.0, -1.0):
        # the scan stops at the first pitch where the body touches: what lies beyond cannot move the first contact
        alphas = np.arange(0.0, math.pi, SCAN_STEP)
        first_contact.append(next(a for a in alphas if wip.ground_clearance(sign * a) < 0.0))
    assert wip.tilt_limit() == pytest.approx(min(first_contact), abs=SCAN_STEP)
    assert wip.tilt_limit() == pytest.approx(0.2213, abs=1e-4)
    # a state past it is refused with the range where the body clears the ground
    with pytest.raises(StateError, match=r"a pitch in \[-0\.221, 0\.221\] rad"):
        InitialState(alpha=0.25).check(wip)
    # the equations of motion still hold there: the dynamics evaluate at any finite pitch
    for alpha in (0.25, 1.2, -2.0):
        accelerations = wip.reduced_accelerations(alpha, 0.0, 0.0, 0.0, 0.0, 0.0)
        assert np.all(np.isfinite(accelerations))
    with pytest.raises(StateError, match="finite"):
        wip.reduced_accelerations(float("nan"), 0.0, 0.0, 0.0, 0.0, 0.0)
