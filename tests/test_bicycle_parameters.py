"""WhippleParameters and the bicycle URDF: Table 1, validation, TOML and URDF round trips."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from helpers.dtk_reference import dtk_bicycle

from wip_pin.bicycle import (
    WhippleParameters,
    build_whipple_urdf,
    load_whipple_parameters,
    read_whipple_parameters,
    save_whipple_parameters,
)
from wip_pin.bicycle.urdf import FRONT_WHEEL_JOINT, REAR_WHEEL_JOINT, STEER_JOINT
from wip_pin.exceptions import ParameterError, ParameterFileError, UrdfError

#: Pinocchio's kinematics of the URDF against the benchmark geometry: sums of a
#: few terms of order 1 m, so a few ulps [m].
GEOMETRY_TOLERANCE = 1e-14


def _random_bicycle(rng: np.random.Generator) -> WhippleParameters:
    """A benchmark-like bicycle with every parameter perturbed by up to 15 % (redrawn until valid)."""
    base = WhippleParameters.benchmark().to_dict()
    while True:
        values = {name: value * (1.0 + 0.3 * (rng.random() - 0.5)) for name, value in base.items()}
        try:
            return WhippleParameters(**values)
        except ParameterError:
            continue


def test_benchmark_is_table_one_of_dynamicisttoolkit():
    reference = dtk_bicycle().benchmark_parameters()
    ours = WhippleParameters.benchmark().to_dict()
    assert len(ours) == 26
    for name, value in ours.items():
        key = name.replace("_", "") if name != "lam" else "lam"
        assert value == reference[key], name


def test_toml_round_trip(tmp_path):
    params = WhippleParameters.benchmark()
    path = tmp_path / "bike.toml"
    save_whipple_parameters(params, path)
    assert load_whipple_parameters(path) == params


@pytest.mark.parametrize(
    ("field", "value", "fragment"),
    [
        ("w", 0.0, "> 0"),
        ("m_B", -1.0, "> 0"),
        ("lam", 2.0, "pi/2"),
        ("c", math.nan, "finite"),
        ("I_Ryy", 0.2, "2 I_Rxx"),
        ("I_Bxz", 6.0, "positive definite"),
        ("I_Byy", 30.0, "sum of the other two"),
        ("r_F", "0.3", "a number"),
    ],
)
def test_bad_parameters_name_the_field(field, value, fragment):
    with pytest.raises(ParameterError) as info:
        WhippleParameters.benchmark().with_values(**{field: value})
    message = str(info.value)
    assert field in message.split("=")[0] or "I_B" in message
    assert fragment in message
    assert "\n" not in message


def test_parameter_file_errors(tmp_path):
    missing = tmp_path / "none.toml"
    with pytest.raises(ParameterFileError, match="no such parameter file"):
        load_whipple_parameters(missing)
    bad = tmp_path / "bad.toml"
    bad.write_text("w = [1\n")
    with pytest.raises(ParameterFileError, match="not valid TOML"):
        load_whipple_parameters(bad)
    partial = tmp_path / "partial.toml"
    partial.write_text("w = 1.0\n")
    with pytest.raises(ParameterError, match="missing"):
        load_whipple_parameters(partial)
    unknown = tmp_path / "unknown.toml"
    unknown.write_text(WhippleParameters.benchmark().to_toml() + "lambda = 0.3\n")
    with pytest.raises(ParameterError, match="one of the fields"):
        load_whipple_parameters(unknown)


def test_urdf_round_trip_is_bit_exact():
    rng = np.random.default_rng(15)
    cases = [WhippleParameters.benchmark()] + [_random_bicycle(rng) for _ in range(200)]
    for params in cases:
        text = build_whipple_urdf(params)
        assert read_whipple_parameters(text, gravity=params.g) == params
        assert build_whipple_urdf(read_whipple_parameters(text, gravity=params.g)) == text


def test_urdf_file_round_trip_and_errors(tmp_path):
    params = WhippleParameters.benchmark()
    path = tmp_path / "bike.urdf"
    path.write_text(build_whipple_urdf(params))
    assert read_whipple_parameters(path) == params
    with pytest.raises(UrdfError, match="no such URDF"):
        read_whipple_parameters(tmp_path / "none.urdf")
    with pytest.raises(UrdfError, match="malformed XML"):
        read_whipple_parameters("<robot")
    with pytest.raises(UrdfError, match="no link 'rear_frame'"):
        read_whipple_parameters('<robot name="x"/>')
    moved = build_whipple_urdf(params).replace('xyz="0 0 0.3"', 'xyz="0 0 0.31"')
    with pytest.raises(UrdfError, match="rear_wheel_joint"):
        read_whipple_parameters(moved)


def _upright(model: pin.Model) -> tuple[pin.Data, np.ndarray]:
    data = model.createData()
    q = pin.neutral(model)
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    return data, q


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pinocchio_reads_the_benchmark_geometry(seed):
    """Pinocchio's model of the URDF has the benchmark's masses, centre of mass, wheel centres and steer axis."""
    params = WhippleParameters.benchmark() if seed == 0 else _random_bicycle(np.random.default_rng(seed))
    model = pin.buildModelFromXML(build_whipple_urdf(params), pin.JointModelFreeFlyer())
    data, q = _upright(model)
    assert pin.computeTotalMass(model) == pytest.approx(params.total_mass, rel=1e-15)
    # Total centre of mass, benchmark frame (z down) -> URDF (z up), computed from Table 1 directly.
    p = params
    x_t = (p.x_B * p.m_B + p.x_H * p.m_H + p.w * p.m_F) / p.total_mass
    z_t = (-p.r_R * p.m_R + p.z_B * p.m_B + p.z_H * p.m_H - p.r_F * p.m_F) / p.total_mass
    com = pin.centerOfMass(model, data, q)
    np.testing.assert_allclose(com, [x_t, 0.0, -z_t], rtol=0, atol=GEOMETRY_TOLERANCE)
    rear = data.oMi[model.getJointId(REAR_WHEEL_JOINT)].translation
    front = data.oMi[model.getJointId(FRONT_WHEEL_JOINT)].translation
    np.testing.assert_allclose(rear, [0.0, 0.0, p.r_R], atol=GEOMETRY_TOLERANCE)
    np.testing.assert_allclose(front, [p.w, 0.0, p.r_F], atol=GEOMETRY_TOLERANCE)
    # The steer axis: tilted back by lambda from the vertical, meeting the ground at x = w + c. A joint's
    # WORLD-frame Jacobian column is (p x a, a) for an axis a through the point p.
    jacobian = pin.computeJointJacobians(model, data, q)
    column = jacobian[:, model.joints[model.getJointId(STEER_JOINT)].idx_v]
    axis = np.array([-math.sin(p.lam), 0.0, math.cos(p.lam)])
    np.testing.assert_allclose(column[3:], axis, atol=GEOMETRY_TOLERANCE)
    np.testing.assert_allclose(column[:3], np.cross([p.w + p.c, 0.0, 0.0], axis), atol=GEOMETRY_TOLERANCE)


def test_committed_benchmark_urdf_is_up_to_date():
    """urdf/whipple_benchmark.urdf is build_whipple_urdf(benchmark): regenerate it with
    'wip-pin bicycle --write-urdf urdf/whipple_benchmark.urdf' when the generator changes."""
    from pathlib import Path

    committed = Path(__file__).resolve().parents[1] / "urdf" / "whipple_benchmark.urdf"
    assert committed.read_text() == build_whipple_urdf(WhippleParameters.benchmark())
