"""WipParameters: validation, TOML round trip."""

import math

import pytest
from helpers.robots import segway_parameters

import wip_pin
from wip_pin.robot.parameters import box_inertia, disc_inertia


def test_default_is_the_documented_robot():
    p = wip_pin.WipParameters.default()
    assert p.body_mass == 1.5 and p.com_distance == 0.20 and p.track_width == 0.20
    assert p.body_inertia == pytest.approx(box_inertia(1.5, 0.10, 0.16, 0.30))
    assert (p.wheel_inertia_axial, p.wheel_inertia_diametral) == pytest.approx(disc_inertia(0.2, 0.05, 0.02))
    assert p.body_box_size == pytest.approx((0.10, 0.16, 0.30))
    assert p.wheel_width == pytest.approx(0.02)


def test_uniform_solid_formulas():
    # a cube: all three moments m a^2 / 6
    assert box_inertia(6.0, 1.0, 1.0, 1.0) == pytest.approx((1.0, 1.0, 1.0))
    axial, diametral = disc_inertia(2.0, 1.0, 0.0)
    assert axial == pytest.approx(1.0) and diametral == pytest.approx(0.5)


@pytest.mark.parametrize("params", [wip_pin.WipParameters.default(), segway_parameters()])
def test_toml_round_trip(tmp_path, params):
    path = tmp_path / "robot.toml"
    wip_pin.save_parameters(params, path)
    assert wip_pin.load_parameters(path) == params


BAD_VALUES = [
    ("body_mass", 0.0, "> 0"),
    ("body_mass", -1.0, "> 0"),
    ("body_mass", math.nan, "finite"),
    ("wheel_radius", math.inf, "finite"),
    ("com_distance", -0.1, "> 0"),
    ("track_width", 0.0, "> 0"),
    ("wheel_inertia_axial", 0.0, "> 0"),
    ("gravity", 0.0, "> 0"),
    ("gravity", -9.81, "> 0"),
    ("body_mass", "1.5", "a number"),
    ("body_mass", True, "a number"),
    ("body_inertia", (1.0, 1.0), "three numbers"),
    ("body_inertia", (1.0, 1.0, 3.0), "at most the sum"),
    ("body_inertia", (1.0, -1.0, 1.0), "> 0"),
    ("wheel_inertia_axial", 1.0, "at most twice"),
]


@pytest.mark.parametrize(("field", "value", "message"), BAD_VALUES)
def test_invalid_values_name_the_field(field, value, message):
    with pytest.raises(wip_pin.ParameterError, match=message) as info:
        wip_pin.WipParameters.default().with_values(**{field: value})
    assert info.value.field == field
    assert field in str(info.value)


def test_flat_plate_sits_on_the_triangle_bound():
    ixx, iyy, _ = 0.3, 0.7, None
    wip_pin.WipParameters.default().with_values(body_inertia=(ixx, iyy, ixx + iyy))


def test_from_dict_refuses_missing_and_unknown_fields():
    values = wip_pin.WipParameters.default().to_dict()
    del values["body_mass"]
    with pytest.raises(wip_pin.ParameterError, match="missing"):
        wip_pin.WipParameters.from_dict(values)
    values = wip_pin.WipParameters.default().to_dict()
    values["body_mas"] = 1.0
    with pytest.raises(wip_pin.ParameterError, match="one of the fields"):
        wip_pin.WipParameters.from_dict(values)
    values = wip_pin.WipParameters.default().to_dict()
    del values["gravity"]
    assert wip_pin.WipParameters.from_dict(values).gravity == 9.81


def test_unreadable_files(tmp_path):
    with pytest.raises(wip_pin.ParameterFileError, match="no such"):
        wip_pin.load_parameters(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("body_mass = = 3\n")
    with pytest.raises(wip_pin.ParameterFileError, match="not valid TOML"):
        wip_pin.load_parameters(bad)
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(wip_pin.ParameterFileError, match="UTF-8"):
        wip_pin.load_parameters(binary)
