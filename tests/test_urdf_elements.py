"""wip_pin's URDF element reader against yourdfpy's parse of the same trees (yourdfpy: test dependency only).

yourdfpy is an independent URDF parser: the links, joints, origins, axes,
limits, inertials and geometry wip_pin reads must be what it reads, on every
URDF the project ships or loads (the WIP's, the bicycle's, the test robots,
example-robot-data's robots, Upkie).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yourdfpy

from wip_pin.engine.rolling.examples import tiago_urdf, upkie_urdf
from wip_pin.exceptions import UrdfError
from wip_pin.robot.urdf_elements import read_robot_elements
from wip_pin.robot.urdf_xml import parse_urdf_xml

ROOT = Path(__file__).parent.parent
#: Transforms are products of the same sines and cosines, in another order [-].
TRANSFORM_AGREEMENT = 1e-15


def _urdfs() -> list[Path]:
    found = sorted((ROOT / "urdf").glob("*.urdf")) + sorted((ROOT / "tests" / "robots").glob("*.urdf"))
    robots = tiago_urdf().parent.parent.parent  # example-robot-data's robots/
    found += sorted(robots.glob("*/robots/*.urdf")) + sorted(robots.glob("*/urdf/*.urdf"))
    found.append(upkie_urdf())
    return found


def _tree(path: Path):
    """The strictly parsed tree, or None for a file wip_pin's strict parse refuses (a test of its own)."""
    try:
        return parse_urdf_xml(str(path), path.read_bytes())
    except UrdfError:
        return None


def _same_matrix(ours, theirs) -> bool:
    if ours is None or theirs is None:
        return ours is None and theirs is None
    return bool(np.max(np.abs(np.asarray(ours) - np.asarray(theirs))) <= TRANSFORM_AGREEMENT)


def _same_geometry(ours, theirs) -> bool:
    for kind in ("box", "cylinder", "sphere", "mesh"):
        a, b = getattr(ours, kind), getattr(theirs, kind)
        if (a is None) != (b is None):
            return False
    if ours.box is not None:
        return bool(np.array_equal(ours.box.size, theirs.box.size))
    if ours.cylinder is not None:
        return (ours.cylinder.radius, ours.cylinder.length) == (theirs.cylinder.radius, theirs.cylinder.length)
    if ours.sphere is not None:
        return ours.sphere.radius == theirs.sphere.radius
    return ours.mesh.filename == theirs.mesh.filename and np.array_equal(
        np.asarray(ours.mesh.scale if ours.mesh.scale is not None else np.nan),
        np.asarray(theirs.mesh.scale if theirs.mesh.scale is not None else np.nan),
        equal_nan=True,
    )


#: The URDFs the strict parse accepts (what it refuses never reaches the element reader).
READABLE = [path for path in _urdfs() if _tree(path) is not None]


@pytest.mark.parametrize("path", READABLE, ids=lambda p: p.name)
def test_links_and_joints_are_what_yourdfpy_reads(path):
    root = _tree(path)
    try:
        theirs = yourdfpy.URDF._parse_robot(xml_element=root)
    except (KeyError, ValueError, TypeError):  # yourdfpy refuses it: so must we
        with pytest.raises(UrdfError, match="invalid URDF"):
            read_robot_elements(str(path), root)
        return
    ours = read_robot_elements(str(path), root)
    assert ours.name == theirs.name
    assert [link.name for link in ours.links] == [link.name for link in theirs.links]
    for a, b in zip(ours.links, theirs.links, strict=True):
        assert (a.inertial is None) == (b.inertial is None), a.name
        if a.inertial is not None:
            assert a.inertial.mass == b.inertial.mass, a.name
            assert _same_matrix(a.inertial.inertia, b.inertial.inertia), a.name
            assert _same_matrix(a.inertial.origin, b.inertial.origin), a.name
        for ours_shapes, their_shapes in ((a.visuals, b.visuals), (a.collisions, b.collisions)):
            assert len(ours_shapes) == len(their_shapes), a.name
            for s, t in zip(ours_shapes, their_shapes, strict=True):
                assert _same_matrix(s.origin, t.origin), a.name
                assert _same_geometry(s.geometry, t.geometry), a.name
    assert [joint.name for joint in ours.joints] == [joint.name for joint in theirs.joints]
    for a, b in zip(ours.joints, theirs.joints, strict=True):
        assert (a.type, a.parent, a.child) == (b.type, b.parent, b.child), a.name
        assert _same_matrix(a.origin, b.origin), a.name
        assert np.array_equal(a.axis, b.axis), a.name
        assert (a.limit is None) == (b.limit is None), a.name
        if a.limit is not None:
            assert (a.limit.effort, a.limit.velocity, a.limit.lower, a.limit.upper) == (
                b.limit.effort,
                b.limit.velocity,
                b.limit.lower,
                b.limit.upper,
            ), a.name
        assert (a.mimic is None) == (b.mimic is None), a.name
        if a.mimic is not None:
            assert a.mimic.joint == b.mimic.joint


def test_the_comparison_covers_many_robots():
    assert {"wip.urdf", "whipple_benchmark.urdf", "cart.urdf", "tiago.urdf", "upkie.urdf"} <= {p.name for p in READABLE}
    assert len(READABLE) > 40


@pytest.mark.parametrize(
    ("body", "needle"),
    [
        ('<link name="a"><visual><geometry/></visual></link>', "no <geometry> shape"),
        ('<link name="a"><visual><geometry><cone/></geometry></visual></link>', "unknown geometry <cone>"),
        ('<link name="a"><visual><geometry><mesh/></geometry></visual></link>', "a <mesh> has no filename"),
        ('<link name="a"><visual><geometry><cylinder radius="1"/></geometry></visual></link>', "'length'"),
        ('<link name="a"/><link name="b"/><joint name="j"><parent link="a"/><child link="b"/></joint>', "no type"),
        ('<link name="a"/><joint name="j" type="fixed"><child link="a"/></joint>', "no <parent link=...>"),
        (
            '<link name="a"><visual><origin xyz="0 0"/><geometry><sphere radius="1"/></geometry></visual></link>',
            "has 2 numbers, expected 3",
        ),
        ('<link name="a"><visual><geometry><sphere radius="big"/></geometry></visual></link>', "'big'"),
    ],
)
def test_a_malformed_element_is_one_urdf_error(body, needle):
    text = f'<robot name="r">{body}</robot>'.encode()
    with pytest.raises(UrdfError, match="invalid URDF") as raised:
        read_robot_elements("bad.urdf", parse_urdf_xml("bad.urdf", text))
    assert needle in str(raised.value)
    assert "\n" not in str(raised.value)
