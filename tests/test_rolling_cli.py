"""``wip-pin rolling``: what it prints and writes, and its one-line errors (exit 2) on bad input."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from helpers.cli_errors import assert_one_line_error

from wip_pin.cli import main
from wip_pin.engine.rolling import (
    constraint_matrix,
    forward_dynamics,
    load_rolling_model,
    project_to_manifold,
)
from wip_pin.engine.rolling.examples import tiago_urdf
from wip_pin.exceptions import StateError

ROBOTS = Path(__file__).parent / "robots"


def _one_line_error(capsys, *needles: str) -> None:
    assert_one_line_error(capsys.readouterr().err, "rolling", *needles)


def test_tiago_report_and_json(tmp_path, capsys):
    out = tmp_path / "tiago.json"
    code = main(
        ["rolling", "--urdf", str(tiago_urdf()), "--root", "planar", "--wheels", "wheel_left_joint,wheel_right_joint"]
        + ["--samples", "10", "--json", str(out)]
    )
    assert code == 0
    printed = capsys.readouterr().out
    assert "rank of A: 3; dimension of D: 48" in printed
    assert "degree of mobility 2, degree of steerability 0" in printed
    assert "row dropped: wheel_right_link lateral: dependent on wheel_left_link lateral" in printed
    report = json.loads(out.read_text())
    assert [w["joint"] for w in report["wheels"]] == ["wheel_left_joint", "wheel_right_joint"]
    assert all(w["radius"] == pytest.approx(0.0985) for w in report["wheels"])
    assert report["rank"] == 3 and report["dimension_of_D"] == 48
    assert len(report["rows_kept"]) == 3
    assert 0.0 <= report["kkt_vs_projection_max_rel_error"] <= 1e-10


def test_auto_detection_prints_the_rejected_candidates(capsys):
    import upkie_description

    urdf = Path(upkie_description.URDF_PATH)
    assert main(["rolling", "--urdf", str(urdf), "--samples", "5"]) == 0
    printed = capsys.readouterr().out
    assert "wheel left_wheel_tire: joint left_wheel, radius 0.05 m" in printed
    assert "not a wheel: left_wheel_hub: turns with the larger wheel 'left_wheel_tire'" in printed
    assert "rank of A: 6; dimension of D: 6" in printed


def test_cart_on_a_free_flyer_is_a_wip(capsys):
    assert main(["rolling", "--urdf", str(ROBOTS / "cart.urdf"), "--samples", "5"]) == 0
    assert "rank of A: 5; dimension of D: 3" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("arguments", "needles"),
    [
        (["--urdf", "no_such_file.urdf"], ["no_such_file.urdf", "no such URDF file"]),
        (["--urdf", str(ROBOTS / "cart_without_cylinders.urdf")], ["no wheel found", "no link has a cylinder"]),
        (
            ["--urdf", str(ROBOTS / "cart_without_cylinders.urdf"), "--wheels", "left_wheel_joint"],
            ["has no cylinder geometry", "NAME:RADIUS"],
        ),
        (["--urdf", str(ROBOTS / "cart_cylinder_without_radius.urdf")], ["left_wheel", "radius"]),
        (
            ["--urdf", str(ROBOTS / "cart_axis_across_cylinder.urdf")],
            ["no wheel found", "not along its cylinder's axis"],
        ),
        (
            ["--urdf", str(ROBOTS / "cart_axis_across_cylinder.urdf"), "--wheels", "left_wheel_joint"],
            ["left_wheel_joint", "not along its cylinder's axis"],
        ),
        (["--urdf", str(ROBOTS / "cart.urdf"), "--root", "fixed"], ["leave no motion", "nv 2"]),
        (["--urdf", str(ROBOTS / "cart.urdf"), "--wheels", "left_wheel_joint:-1"], ["--wheels", "positive"]),
        (["--urdf", str(ROBOTS / "cart.urdf"), "--wheels", "nonsense"], ["nonsense", "neither a link nor a joint"]),
        (["--urdf", str(ROBOTS / "cart.urdf"), "--ground-height", "nan"], ["--ground-height"]),
        (["--urdf", str(ROBOTS / "cart.urdf"), "--samples", "0"], ["--samples"]),
        (["--urdf", str(ROBOTS / "cart.urdf"), "--json", "/no/such/dir/out.json"], ["does not exist"]),
    ],
)
def test_bad_input_is_a_one_line_error(arguments, needles, capsys):
    assert main(["rolling", *arguments]) == 2
    _one_line_error(capsys, *needles)


def test_nan_and_inf_states_are_refused():
    rm = load_rolling_model(ROBOTS / "cart.urdf")
    data = rm.create_data()
    q = project_to_manifold(rm, data, pin.neutral(rm.model))
    v, tau = np.zeros(rm.model.nv), np.zeros(rm.model.nv)
    for bad in (math.nan, math.inf):
        broken = q.copy()
        broken[0] = bad
        with pytest.raises(StateError, match="'q'"):
            forward_dynamics(rm, data, broken, v, tau)
        with pytest.raises(StateError, match="'q'"):
            constraint_matrix(rm, data, broken)
        with pytest.raises(StateError, match="'q'"):
            project_to_manifold(rm, data, broken)
        with pytest.raises(StateError, match="'tau'"):
            forward_dynamics(rm, data, q, v, np.full(rm.model.nv, bad))
    with pytest.raises(StateError, match="'v'"):
        forward_dynamics(rm, data, q, np.zeros(3), tau)


def test_wheels_named_with_their_radius_need_no_cylinder(capsys):
    """The cart without geometry, its wheels named with r = 0.1 m: the same rows as the cart with cylinders."""
    named = ["--wheels", "left_wheel_joint:0.1,right_wheel_joint:0.1", "--samples", "5"]
    assert main(["rolling", "--urdf", str(ROBOTS / "cart_without_cylinders.urdf"), *named]) == 0
    assert "rank of A: 5; dimension of D: 3" in capsys.readouterr().out
    bare = load_rolling_model(
        ROBOTS / "cart_without_cylinders.urdf", wheels=[("left_wheel_joint", 0.1), ("right_wheel_joint", 0.1)]
    )
    full = load_rolling_model(ROBOTS / "cart.urdf")
    data_bare, data_full = bare.create_data(), full.create_data()
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = project_to_manifold(
            full, data_full, pin.integrate(full.model, pin.neutral(full.model), 0.3 * rng.normal(size=full.model.nv))
        )
        assert np.max(np.abs(constraint_matrix(bare, data_bare, q) - constraint_matrix(full, data_full, q))) < 1e-14


def test_hostile_urdf_files_are_refused_before_any_parse(tmp_path, capsys):
    """The rolling engine reads a URDF as every reader does: a regular file of bounded size, parsed strictly."""
    fifo = tmp_path / "robot.urdf"
    os.mkfifo(fifo)  # a FIFO with no writer: an unbounded read would hang here
    assert main(["rolling", "--urdf", str(fifo)]) == 2
    _one_line_error(capsys, "robot.urdf", "a FIFO", "regular file")
    bomb = tmp_path / "entities.urdf"
    text = (ROBOTS / "cart.urdf").read_text()
    bomb.write_text('<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa">]>\n' + text.split("?>", 1)[-1])
    before = bomb.read_bytes()
    assert main(["rolling", "--urdf", str(bomb)]) == 2
    _one_line_error(capsys, "entities.urdf", "DOCTYPE")
    assert bomb.read_bytes() == before
