"""Two-wheeled robots outside the paper's closed forms are not bad input.

Three robots are built by editing the generated URDF text of the default
robot: the body inertia with products of inertia (its principal axes turned
away from the body axes), the body centre of mass off the body's vertical
axis, and unequal wheels (different masses and inertias). For each:
``load_wip`` loads it, the Pinocchio reduced dynamics agree with the KKT
solve and show the asymmetry, a simulation runs and keeps its invariants,
the HTML replay is exported, ``read_parameters`` refuses it with
:class:`NotExpressibleError` naming what differs, and ``wip-pin check``
reports every explicit equation "not evaluable" with that reason (exit 0),
and still evaluates the general forms, instead of false failures.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers.robots import random_state, relative_difference
from helpers.urdf_edits import (
    BODY_ROTATION,
    COM_OFFSET,
    LEFT_WHEEL_INERTIA_FACTOR,
    LEFT_WHEEL_MASS_FACTOR,
    rotation_matrix,
    with_com_offset,
    with_products_of_inertia,
    with_unequal_wheels,
)
from helpers.verdicts import EXPECTED

import wip_pin
from wip_pin.cli import main
from wip_pin.paper.check import NEEDS_PAPER_SYMBOLS
from wip_pin.simulation.simulate import InitialState, SimulationOptions
from wip_pin.simulation.trajectory import load_trajectory, save_trajectory

#: Projection against Pinocchio's KKT solve [-]: two direct solves of a
#: system with cond(M) < 1e5 agree to ~1e-13 (measured); as in test_dynamics.
KKT_AGREEMENT = 1e-10
#: The fast evaluator against the projection [-] (same reasoning).
FAST_AGREEMENT = 1e-10
#: Random states per robot for the two-path comparison.
STATES = 30
#: An asymmetry counts as visible in the dynamics above this [rad/s^2] (a
#: symmetric robot gives exactly 0 up to rounding, ~1e-15; the edits below
#: give 1e-2 and more).
ASYMMETRY_FLOOR = 1e-6
#: Energy balance of a free run, relative (invariants of the simulator):
#: RK4 at dt = 2 ms over 1 s gives ~1e-10 for these robots; 1e-6 still
#: flags any missing term (a wrong model gives order one).
ENERGY_BALANCE_TOLERANCE = 1e-6
#: Largest contact-point speed along the run [m/s] (velocities are S nu:
#: rounding only).
ROLLING_TOLERANCE = 1e-12
#: Length and step of the free runs [s].
RUN_DURATION = 1.0
RUN_DT = 2e-3


ROBOTS = {
    "products_of_inertia": (
        lambda p: with_products_of_inertia(p, BODY_ROTATION),
        "products of inertia",
    ),
    "com_off_axis": (lambda p: with_com_offset(p, *COM_OFFSET), "off the body z axis"),
    "unequal_wheels": (
        lambda p: with_unequal_wheels(p, LEFT_WHEEL_MASS_FACTOR, LEFT_WHEEL_INERTIA_FACTOR),
        "different masses",
    ),
}


@pytest.fixture(params=sorted(ROBOTS))
def robot(request, tmp_path):
    """(name, URDF file, loaded model, the reason read_parameters must give)."""
    build, reason = ROBOTS[request.param]
    path = tmp_path / f"{request.param}.urdf"
    path.write_text(build(wip_pin.WipParameters.default()))
    return request.param, path, wip_pin.load_wip(path), reason


def test_read_parameters_refuses_and_names_what_differs(robot):
    _, path, wip, reason = robot
    with pytest.raises(wip_pin.NotExpressibleError, match=reason) as info:
        wip_pin.read_parameters(path)
    assert str(path) in str(info.value) and "load_wip" in str(info.value)
    assert wip.params is None and reason in wip.params_unavailable_reason
    code = main(["params", "--urdf", str(path)])
    assert code == 2


def test_the_edit_reached_the_model(robot):
    """The URDF edit shows in Pinocchio's inertias, not only in the text."""
    name, _, wip, _ = robot
    symmetric = wip_pin.load_wip(wip_pin.WipParameters.default())
    body = wip.structure.body
    if name == "products_of_inertia":
        R = rotation_matrix(BODY_ROTATION)
        expected = R @ np.diag(wip_pin.WipParameters.default().body_inertia) @ R.T
        assert relative_difference(body.inertia_at_com, expected) < KKT_AGREEMENT
    elif name == "com_off_axis":
        assert relative_difference(body.com[:2], COM_OFFSET) < KKT_AGREEMENT
    else:
        assert wip.structure.left.inertia.mass == pytest.approx(
            LEFT_WHEEL_MASS_FACTOR * wip.structure.right.inertia.mass, rel=KKT_AGREEMENT
        )
    total = sum(inertia.mass for inertia in wip.model.inertias)
    reference = sum(inertia.mass for inertia in symmetric.model.inertias)
    if name == "unequal_wheels":
        assert total > reference
    else:
        assert total == pytest.approx(reference, rel=KKT_AGREEMENT)


def test_reduced_dynamics_agree_with_the_kkt_solve(robot, rng):
    _, _, wip, _ = robot
    worst_a = worst_lambda = worst_fast = 0.0
    for _ in range(STATES):
        q, v, tau = random_state(wip, rng)
        projected = wip_pin.compute_constrained_dynamics(wip, q, v, tau)
        a_kkt, lambda_kkt = wip_pin.compute_kkt_dynamics(wip, q, v, tau)
        fast = wip.reduced_dynamics.accelerations(q, projected.nu, tau)
        worst_a = max(worst_a, relative_difference(projected.a, a_kkt))
        worst_lambda = max(worst_lambda, relative_difference(projected.multipliers, lambda_kkt))
        worst_fast = max(worst_fast, relative_difference(fast, projected.nu_dot))
    assert worst_a < KKT_AGREEMENT
    assert worst_lambda < KKT_AGREEMENT
    assert worst_fast < FAST_AGREEMENT


def test_the_asymmetry_shows_in_the_dynamics(robot):
    """Where the symmetric robot gives exactly zero, the edited one does not."""
    name, _, wip, _ = robot
    symmetric = wip_pin.load_wip(wip_pin.WipParameters.default())
    if name == "unequal_wheels":
        # equal torques from rest: the symmetric robot does not turn, this one does
        state = (0.1, 0.0, 0.0, 0.0, 0.05, 0.05)
        index = 2
    elif name == "com_off_axis":
        # upright at rest: an equilibrium of the symmetric robot only
        state = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        index = 0
    else:
        # turning at constant speed: the products of inertia couple yaw and pitch
        state = (0.0, 0.0, 0.0, 1.5, 0.0, 0.0)
        index = 0
    assert abs(symmetric.reduced_accelerations(*state)[index]) < ASYMMETRY_FLOOR
    assert abs(wip.reduced_accelerations(*state)[index]) > ASYMMETRY_FLOOR


def test_a_free_run_keeps_its_invariants_and_replays(robot, tmp_path):
    from wip_pin.viewer import export_html

    name, _, wip, _ = robot
    options = SimulationOptions(RUN_DURATION, dt=RUN_DT)
    trajectory = wip_pin.simulate(wip, InitialState(alpha=0.1, forward_velocity=0.3, yaw_rate=0.5), options)
    invariants = trajectory.metadata["invariants"]
    assert trajectory.params is None
    assert invariants["energy_balance_relative"] < ENERGY_BALANCE_TOLERANCE
    assert float(np.max(trajectory.constraint_residual)) < ROLLING_TOLERANCE
    path = tmp_path / f"{name}.npz"
    save_trajectory(trajectory, path)
    loaded = load_trajectory(path)
    assert loaded.params is None and np.array_equal(loaded.q, trajectory.q)
    html = tmp_path / f"{name}.html"
    export_html(loaded, html)
    assert html.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
    code = main(["replay", str(path), "--html", str(tmp_path / "cli.html")])
    assert code == 0 and (tmp_path / "cli.html").stat().st_size > 0


def test_replay_refuses_another_nonsymmetric_robot(capsys, tmp_path):
    """Without WipParameters the robots are compared through their Pinocchio models."""
    params = wip_pin.WipParameters.default()
    first, second = tmp_path / "first.urdf", tmp_path / "second.urdf"
    first.write_text(with_com_offset(params, *COM_OFFSET))
    second.write_text(with_com_offset(params, COM_OFFSET[0], -COM_OFFSET[1]))
    wip = wip_pin.load_wip(first)
    trajectory = wip_pin.simulate(wip, InitialState(alpha=0.1), SimulationOptions(0.1, dt=0.01))
    run = tmp_path / "run.npz"
    save_trajectory(trajectory, run)
    out = tmp_path / "out.html"
    assert main(["replay", str(run), "--urdf", str(first), "--html", str(out)]) == 0
    out.unlink()
    capsys.readouterr()
    assert main(["replay", str(run), "--urdf", str(second), "--html", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "another robot" in err and "inertia" in err
    assert not out.exists()


def test_check_reports_not_evaluable_with_the_reason(robot, capsys, tmp_path):
    """Explicit entries that need the paper's robot symbols are 'not evaluable', the reason stated once; the
    general forms, and the explicit ones that read only r, d and the motion, keep the paper robot's verdicts."""

    _, path, _, reason = robot
    report = tmp_path / "report.json"
    code = main(["check", "--urdf", str(path), "--states", "30", "--json", str(report)])
    out, err = capsys.readouterr()
    assert code == 0, err
    document = json.loads(report.read_text())
    assert reason in document["not_evaluable_reason"]
    explicit = [entry for entry in document["entries"] if entry["evaluation"] == "explicit"]
    general = [entry for entry in document["entries"] if entry["evaluation"] == "general"]
    assert explicit and general
    refused = [entry for entry in explicit if entry["verdict"] == "not evaluable"]
    kinematic = [entry for entry in explicit if entry["verdict"] != "not evaluable"]
    assert refused and all(entry["not_evaluable"] == NEEDS_PAPER_SYMBOLS for entry in refused)
    assert {"constraint_eqn1", "constraint_eqn3", "X1.case1"} <= {entry["id"] for entry in kinematic}
    for entry in general + kinematic:
        expected = {f"{r.track}/{r.wheel_angles}/{r.torque}" for r in EXPECTED[entry["id"]]}
        assert set(entry["holds_under"]) == expected, entry["id"]
        assert entry["corrected_max_rel_residual"] is None or entry["corrected_max_rel_residual"] < 1e-9
    summary = " ".join(out.split())  # the summary line may be wrapped to the terminal
    assert f"{len(refused)} not evaluable (primary reading)" in summary
    assert summary.count(" ".join(reason.split())) == 1  # the reason once, not on every row


def test_simulate_says_why_the_second_model_is_skipped(robot, capsys):
    _, path, _, _ = robot
    code = main(["simulate", "--urdf", str(path), "--duration", "0.2", "--dt", "0.01", "--no-progress"])
    out, _ = capsys.readouterr()
    assert code == 0
    assert "second model: skipped (the robot is not expressible as WipParameters)" in out
