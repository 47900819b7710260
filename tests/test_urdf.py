"""URDF generation and reading: round trip, committed file, structure checks."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from helpers.robots import ROBOTS

import wip_pin
from wip_pin.engine.model import build_root_model

ROOT = Path(__file__).resolve().parents[1]
COMMITTED_URDF = ROOT / "urdf" / "wip.urdf"


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_round_trip_parameters_urdf_parameters(name):
    params = ROBOTS[name]()
    text = wip_pin.build_urdf(params)
    assert wip_pin.read_parameters(text, gravity=params.gravity) == params
    assert wip_pin.build_urdf(params) == text  # deterministic


def test_committed_urdf_is_up_to_date():
    """Fails when urdf/wip.urdf is stale: regenerate with `wip-pin urdf --out urdf/wip.urdf`."""
    assert COMMITTED_URDF.read_text() == wip_pin.build_urdf(wip_pin.WipParameters.default())


def test_urdf_geometry_and_inertia_in_pinocchio():
    params = wip_pin.WipParameters.default()
    text = wip_pin.build_urdf(params)
    model = pin.buildModelFromXML(text)
    body = model.inertias[0] if model.njoints == 1 else None
    del body
    # fixed-base parse: the wheels are joints 1 and 2 on the body
    names = list(model.names)
    left, right = names.index("left_wheel_joint"), names.index("right_wheel_joint")
    assert model.jointPlacements[left].translation == pytest.approx([0, params.track_width / 2, 0])
    assert model.jointPlacements[right].translation == pytest.approx([0, -params.track_width / 2, 0])
    wheel = model.inertias[left]
    assert wheel.mass == pytest.approx(params.wheel_mass)
    assert np.diag(wheel.inertia) == pytest.approx(
        [params.wheel_inertia_diametral, params.wheel_inertia_axial, params.wheel_inertia_diametral]
    )
    geometry = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.COLLISION)
    for obj in geometry.geometryObjects:
        if "wheel" in obj.name:
            axis = obj.placement.rotation[:, 2]  # cylinder axis is its z
            assert abs(axis[1]) == pytest.approx(1.0)  # along the axle


def test_from_file_equals_from_string(tmp_path):
    """Pinocchio's buildModelFromXML(string) must equal buildModelFromUrdf(path)."""
    text = wip_pin.build_urdf(wip_pin.WipParameters.default())
    path = tmp_path / "wip.urdf"
    path.write_text(text)
    a = wip_pin.load_wip(text)
    b = wip_pin.load_wip(path)
    root, frame = build_root_model(0.05)
    c = pin.appendModel(root, pin.buildModelFromUrdf(str(path)), frame, pin.SE3.Identity())
    q = a.configuration(alpha=0.3, theta=1.0, phi_left=0.5)
    for model in (b.model, c):
        np.testing.assert_allclose(pin.crba(a.model, a.data, q), pin.crba(model, model.createData(), q), atol=1e-15)
    assert a.params == b.params == wip_pin.WipParameters.default()


def test_axle_away_from_the_body_origin_is_moved(tmp_path):
    """A body frame 0.1 m above the axle: the model puts the pitch axis on the axle."""
    params = wip_pin.WipParameters.default()
    text = wip_pin.build_urdf(params)
    # shift every body-frame quantity down by 0.1 m: wheels and body COM now sit at z = -0.1
    shifted = text.replace('xyz="0 0.1 0"', 'xyz="0 0.1 -0.1"').replace('xyz="0 -0.1 0"', 'xyz="0 -0.1 -0.1"')
    shifted = shifted.replace(f'xyz="0 0 {params.com_distance!r}"', f'xyz="0 0 {params.com_distance - 0.1!r}"')
    moved = wip_pin.load_wip(shifted)
    original = wip_pin.load_wip(params)
    assert moved.params is None and "axle midpoint" in moved.params_unavailable_reason
    q = original.configuration(alpha=0.4)
    np.testing.assert_allclose(
        pin.crba(moved.model, moved.data, q), pin.crba(original.model, original.data, q), atol=1e-12
    )


def _replace(text, old, new):
    assert old in text
    return text.replace(old, new)


def test_products_of_inertia_are_not_expressible_but_load():
    text = wip_pin.build_urdf(wip_pin.WipParameters.default())
    tilted = _replace(text, 'ixy="0" ixz="0" iyy="0.0125"', 'ixy="0" ixz="0.001" iyy="0.0125"')
    with pytest.raises(wip_pin.NotExpressibleError, match="products of inertia"):
        wip_pin.read_parameters(tilted)
    wip = wip_pin.load_wip(tilted)
    assert wip.params is None
    assert np.all(np.isfinite(wip.reduced_accelerations(0.1, 0.0, 0.0, 0.0, 0.0, 0.0)))
