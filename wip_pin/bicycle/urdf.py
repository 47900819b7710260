"""URDF of the Whipple bicycle from :class:`WhippleParameters`, and the parameters read back.

Frames. The URDF is z up (ROS): the root link ``rear_frame`` has its origin at
the rear contact point of the upright reference configuration, x forward,
y left, z up. The benchmark frame (x forward, y right, z down) is that frame
turned by pi about x, so a benchmark point (x, y, z) is (x, -y, -z) here and
a product of inertia I_xz changes sign (I_xy, I_yz are zero). Every link
frame is parallel to ``rear_frame`` in the reference configuration, so the
inertias are written exactly as the benchmark prints them (up to that sign):

* ``rear_frame`` (B, rear frame with rider): centre of mass at (x_B, 0, -z_B).
* ``rear_wheel`` (R) on ``rear_wheel_joint``, continuous about +y (left) at
  (0, 0, r_R): a positive rate rolls the bicycle forward.
* ``front_contact`` (massless marker) on the fixed joint ``front_contact_joint``
  at (w, 0, 0): the front contact point of the reference configuration.
* ``front_frame`` (H, fork and handlebar) on ``steer_joint`` at (c, 0, 0) in
  ``front_contact`` (the trail: where the steer axis meets the ground),
  revolute about the steer axis pointing up, (-sin lambda, 0, cos lambda): a
  positive angle steers left. Centre of mass at (x_H - w - c, 0, -z_H) in its
  frame.
* ``front_wheel`` (F) on ``front_wheel_joint``, continuous about +y at
  (-c, 0, r_F) in ``front_frame``, i.e. at (w, 0, r_F) upright.

The wheels are knife edges: thin cylinders (collision and visual) of radius
r_R and r_F, turned pi/2 about x so that their axis (a URDF cylinder's z) is
the axle. ``rear_frame`` and ``front_frame`` carry no cylinder (the rolling
engine takes every cylinder for a wheel).

Exact round trip. Numbers are written with ``repr``; the two values that the
URDF does not hold as such (the front frame's centre of mass x_H - (w + c),
and the axis component sin lambda) are chosen among the floats nearest to the
exact value as one from which :func:`read_whipple_parameters` recovers x_H and
lambda to the last bit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

from lxml import etree

from wip_pin.bicycle.parameters import WhippleParameters, check_whipple_values
from wip_pin.exceptions import UrdfError
from wip_pin.robot.urdf_xml import parse_urdf_xml, read_urdf_text

REAR_FRAME_LINK = "rear_frame"
REAR_WHEEL_LINK = "rear_wheel"
FRONT_FRAME_LINK = "front_frame"
FRONT_WHEEL_LINK = "front_wheel"
FRONT_CONTACT_LINK = "front_contact"
FRONT_CONTACT_JOINT = "front_contact_joint"
REAR_WHEEL_JOINT = "rear_wheel_joint"
STEER_JOINT = "steer_joint"
FRONT_WHEEL_JOINT = "front_wheel_joint"

#: Width of the wheels' cylinders [m]: for the viewer only, the rolling engine
#: puts the contact on the mid-plane disc whatever the width.
WHEEL_WIDTH = 0.03

#: How many floats on each side of the exact sum the writer tries for one that
#: reads back exactly (one or two are enough when the terms have similar size).
_READ_BACK_SEARCH_STEPS = 64

_HALF_PI = repr(math.pi / 2.0)


def _num(x: float) -> str:
    value = float(x)
    return "0" if value == 0.0 else repr(value)


def _vec(*xs: float) -> str:
    return " ".join(_num(x) for x in xs)


def _reading_back(first_guess: float, read: Callable[[float], float], target: float) -> float:
    """The float nearest ``first_guess`` whose ``read`` is exactly ``target`` (else ``first_guess``)."""
    if read(first_guess) == target:
        return first_guess
    below = above = first_guess
    for _ in range(_READ_BACK_SEARCH_STEPS):
        above = math.nextafter(above, math.inf)
        if read(above) == target:
            return above
        below = math.nextafter(below, -math.inf)
        if read(below) == target:
            return below
    return first_guess


def _inertial(mass: float, com: tuple[float, float, float], ixx: float, iyy: float, izz: float, ixz: float) -> str:
    return (
        "    <inertial>\n"
        f'      <origin xyz="{_vec(*com)}" rpy="0 0 0"/>\n'
        f'      <mass value="{_num(mass)}"/>\n'
        f'      <inertia ixx="{_num(ixx)}" ixy="0" ixz="{_num(ixz)}" iyy="{_num(iyy)}" iyz="0" izz="{_num(izz)}"/>\n'
        "    </inertial>\n"
    )


def _visual(xyz: tuple[float, float, float], rpy: tuple[float, float, float], geometry: str, material: str) -> str:
    return (
        "    <visual>\n"
        f'      <origin xyz="{_vec(*xyz)}" rpy="{_vec(*rpy)}"/>\n'
        f"      <geometry>{geometry}</geometry>\n"
        f'      <material name="{material}"/>\n'
        "    </visual>\n"
    )


def _wheel_link(name: str, mass: float, radius: float, i_diametral: float, i_axial: float) -> str:
    cylinder = f'<cylinder radius="{_num(radius)}" length="{_num(WHEEL_WIDTH)}"/>'
    spoke = f'<box size="{_vec(1.8 * radius, 1.1 * WHEEL_WIDTH, 0.1 * radius)}"/>'
    return (
        f'  <link name="{name}">\n'
        + _inertial(mass, (0.0, 0.0, 0.0), i_diametral, i_axial, i_diametral, 0.0)
        + f'    <visual>\n      <origin xyz="0 0 0" rpy="{_HALF_PI} 0 0"/>\n'
        f'      <geometry>{cylinder}</geometry>\n      <material name="tyre"/>\n    </visual>\n'
        + _visual((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), spoke, "spoke")
        + f'    <collision>\n      <origin xyz="0 0 0" rpy="{_HALF_PI} 0 0"/>\n'
        f"      <geometry>{cylinder}</geometry>\n    </collision>\n"
        "  </link>\n"
    )


def _joint(name: str, kind: str, parent: str, child: str, xyz: tuple[float, float, float], axis: str) -> str:
    limit = (
        f'    <limit lower="{_num(-math.pi)}" upper="{_num(math.pi)}" effort="1000" velocity="100"/>\n'
        if kind == "revolute"
        else ""
    )
    return (
        f'  <joint name="{name}" type="{kind}">\n'
        f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
        f'    <origin xyz="{_vec(*xyz)}" rpy="0 0 0"/>\n'
        f'    <axis xyz="{axis}"/>\n' + limit + "  </joint>\n"
    )


def build_whipple_urdf(params: WhippleParameters) -> str:
    """The URDF text of the Whipple bicycle (deterministic: same parameters, same bytes).

    Args:
        params: The bicycle (``g`` is not part of a URDF).

    Returns:
        URDF text with the links ``rear_frame``, ``rear_wheel``, ``front_frame``, ``front_wheel``.
    """
    p = params
    steer_x = p.w + p.c  # the reader's sum, for the front frame's centre of mass
    front_com_x = _reading_back(p.x_H - steer_x, lambda h: steer_x + h, p.x_H)
    cos_lam = math.cos(p.lam)
    axis_x = _reading_back(-math.sin(p.lam), lambda a: math.atan2(-a, cos_lam), p.lam)
    steer_axis = _vec(axis_x, 0.0, cos_lam)
    # Steer axis' top point for the visuals: 0.35 m above the front hub's height.
    head_height = p.r_F + 0.35
    head_x = steer_x - head_height * math.tan(p.lam)
    frame_tube = math.hypot(head_x, head_height - p.r_R)
    frame_pitch = -math.atan2(head_height - p.r_R, head_x)
    fork_length = head_height / math.cos(p.lam)
    parts = [
        '<?xml version="1.0"?>\n',
        "<!-- Whipple bicycle (Meijaard et al. 2007 parameters), generated by wip_pin.bicycle -->\n",
        '<robot name="whipple_bicycle">\n',
        '  <material name="frame"><color rgba="0.15 0.35 0.75 1"/></material>\n',
        '  <material name="rider"><color rgba="0.85 0.55 0.25 1"/></material>\n',
        '  <material name="tyre"><color rgba="0.1 0.1 0.1 1"/></material>\n',
        '  <material name="spoke"><color rgba="0.85 0.85 0.85 1"/></material>\n',
        f'  <link name="{REAR_FRAME_LINK}">\n',
        _inertial(p.m_B, (p.x_B, 0.0, -p.z_B), p.I_Bxx, p.I_Byy, p.I_Bzz, -p.I_Bxz),
        _visual((p.x_B, 0.0, -p.z_B), (0.0, 0.0, 0.0), '<sphere radius="0.15"/>', "rider"),
        _visual(
            (0.5 * head_x, 0.0, 0.5 * (p.r_R + head_height)),
            (0.0, frame_pitch, 0.0),
            f'<box size="{_vec(frame_tube, 0.04, 0.04)}"/>',
            "frame",
        ),
        "  </link>\n",
        _joint(REAR_WHEEL_JOINT, "continuous", REAR_FRAME_LINK, REAR_WHEEL_LINK, (0.0, 0.0, p.r_R), "0 1 0"),
        _wheel_link(REAR_WHEEL_LINK, p.m_R, p.r_R, p.I_Rxx, p.I_Ryy),
        _joint(FRONT_CONTACT_JOINT, "fixed", REAR_FRAME_LINK, FRONT_CONTACT_LINK, (p.w, 0.0, 0.0), "1 0 0"),
        f'  <link name="{FRONT_CONTACT_LINK}"/>\n',
        _joint(STEER_JOINT, "revolute", FRONT_CONTACT_LINK, FRONT_FRAME_LINK, (p.c, 0.0, 0.0), steer_axis),
        f'  <link name="{FRONT_FRAME_LINK}">\n',
        _inertial(p.m_H, (front_com_x, 0.0, -p.z_H), p.I_Hxx, p.I_Hyy, p.I_Hzz, -p.I_Hxz),
        _visual(
            (-0.5 * head_height * math.tan(p.lam), 0.0, 0.5 * head_height),
            (0.0, -p.lam, 0.0),
            f'<box size="{_vec(0.03, 0.03, fork_length)}"/>',
            "frame",
        ),
        _visual(
            (-head_height * math.tan(p.lam), 0.0, head_height),
            (0.0, 0.0, 0.0),
            f'<box size="{_vec(0.03, 0.6, 0.03)}"/>',
            "frame",
        ),
        "  </link>\n",
        _joint(FRONT_WHEEL_JOINT, "continuous", FRONT_FRAME_LINK, FRONT_WHEEL_LINK, (-p.c, 0.0, p.r_F), "0 1 0"),
        _wheel_link(FRONT_WHEEL_LINK, p.m_F, p.r_F, p.I_Fxx, p.I_Fyy),
        "</robot>\n",
    ]
    return "".join(parts)


def _floats(element: etree._Element | None, attribute: str, count: int, source: str, where: str) -> list[float]:
    if element is None or element.get(attribute) is None:
        raise UrdfError(source, f"{where}: missing '{attribute}' (expected a URDF from build_whipple_urdf)")
    try:
        values = [float(x) for x in element.get(attribute, "").split()]
    except ValueError:
        raise UrdfError(source, f"{where}: '{attribute}' is not {count} number(s)") from None
    if len(values) != count:
        raise UrdfError(source, f"{where}: '{attribute}' has {len(values)} numbers, expected {count}")
    return values


def _link_inertial(root: etree._Element, name: str, source: str) -> tuple[float, list[float], dict[str, float]]:
    link = root.find(f"link[@name='{name}']")
    if link is None:
        raise UrdfError(
            source,
            f"no link '{name}' (expected the links {REAR_FRAME_LINK}, {REAR_WHEEL_LINK}, "
            f"{FRONT_FRAME_LINK}, {FRONT_WHEEL_LINK} of build_whipple_urdf)",
        )
    inertial = link.find("inertial")
    where = f"link '{name}' inertial"
    if inertial is None:
        raise UrdfError(source, f"{where}: missing")
    origin = inertial.find("origin")
    xyz = _floats(origin, "xyz", 3, source, where) if origin is not None else [0.0, 0.0, 0.0]
    rpy = _floats(origin, "rpy", 3, source, where) if origin is not None and origin.get("rpy") else [0.0] * 3
    if any(rpy):
        raise UrdfError(source, f"{where}: rpy {rpy} is not zero (the inertia must be in the link frame)")
    (mass,) = _floats(inertial.find("mass"), "value", 1, source, where)
    tensor = inertial.find("inertia")
    inertia = {k: _floats(tensor, k, 1, source, where)[0] for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    if inertia["ixy"] != 0.0 or inertia["iyz"] != 0.0:
        raise UrdfError(source, f"{where}: ixy and iyz must be 0 (a bicycle symmetric about its x-z plane)")
    return mass, xyz, inertia


def _joint_origin(
    root: etree._Element, name: str, parent: str, child: str, source: str
) -> tuple[list[float], list[float]]:
    joint = root.find(f"joint[@name='{name}']")
    if joint is None:
        raise UrdfError(source, f"no joint '{name}' (expected a URDF from build_whipple_urdf)")
    where = f"joint '{name}'"
    for tag, expected in (("parent", parent), ("child", child)):
        element = joint.find(tag)
        if element is None or element.get("link") != expected:
            raise UrdfError(source, f"{where}: {tag} must be '{expected}'")
    origin = joint.find("origin")
    xyz = _floats(origin, "xyz", 3, source, where)
    rpy = _floats(origin, "rpy", 3, source, where) if origin is not None and origin.get("rpy") else [0.0] * 3
    if any(rpy):
        raise UrdfError(source, f"{where}: rpy {rpy} is not zero (every link frame parallel to rear_frame)")
    return xyz, _floats(joint.find("axis"), "xyz", 3, source, where)


def _wheel_radius(root: etree._Element, name: str, source: str) -> float:
    cylinder = root.find(f"link[@name='{name}']/collision/geometry/cylinder")
    if cylinder is None:
        cylinder = root.find(f"link[@name='{name}']/visual/geometry/cylinder")
    (radius,) = _floats(cylinder, "radius", 1, source, f"link '{name}' cylinder")
    return radius


def read_whipple_parameters(urdf: str | Path, gravity: float = 9.81) -> WhippleParameters:
    """The parameters of a bicycle URDF written by :func:`build_whipple_urdf`.

    Args:
        urdf: URDF text, or the path of a URDF file.
        gravity: g [m/s^2] (a URDF has none).

    Returns:
        The parameters; ``read_whipple_parameters(build_whipple_urdf(p), p.g) == p`` exactly.

    Raises:
        UrdfError: When the file cannot be read or does not have the generator's structure.
        ParameterError: When the values read are not a valid bicycle.
    """
    if isinstance(urdf, Path):
        source, text = str(urdf), read_urdf_text(urdf)  # a regular file of bounded size, UTF-8
    else:
        source, text = "URDF text", urdf
    root = parse_urdf_xml(source, text.encode("utf-8"))  # the strict parse every URDF reader shares
    m_B, com_B, i_B = _link_inertial(root, REAR_FRAME_LINK, source)
    m_R, com_R, i_R = _link_inertial(root, REAR_WHEEL_LINK, source)
    m_H, com_H, i_H = _link_inertial(root, FRONT_FRAME_LINK, source)
    m_F, com_F, i_F = _link_inertial(root, FRONT_WHEEL_LINK, source)
    rear_xyz, rear_axis = _joint_origin(root, REAR_WHEEL_JOINT, REAR_FRAME_LINK, REAR_WHEEL_LINK, source)
    contact_xyz, _ = _joint_origin(root, FRONT_CONTACT_JOINT, REAR_FRAME_LINK, FRONT_CONTACT_LINK, source)
    steer_xyz, steer_axis = _joint_origin(root, STEER_JOINT, FRONT_CONTACT_LINK, FRONT_FRAME_LINK, source)
    front_xyz, front_axis = _joint_origin(root, FRONT_WHEEL_JOINT, FRONT_FRAME_LINK, FRONT_WHEEL_LINK, source)
    r_R, r_F = _wheel_radius(root, REAR_WHEEL_LINK, source), _wheel_radius(root, FRONT_WHEEL_LINK, source)
    checks = [
        (rear_xyz == [0.0, 0.0, r_R], f"{REAR_WHEEL_JOINT} at (0, 0, r_R = {r_R!r}) (the rear contact at the origin)"),
        (contact_xyz[1:] == [0.0, 0.0], f"{FRONT_CONTACT_JOINT} at the front contact (w, 0, 0)"),
        (steer_xyz[1:] == [0.0, 0.0], f"{STEER_JOINT} at the steer axis' ground point (c, 0, 0)"),
        (front_xyz == [-steer_xyz[0], 0.0, r_F], f"{FRONT_WHEEL_JOINT} at (-c, 0, r_F = {r_F!r})"),
        (rear_axis == [0.0, 1.0, 0.0] and front_axis == [0.0, 1.0, 0.0], "wheel joint axes (0 1 0)"),
        (steer_axis[1] == 0.0 and steer_axis[2] > 0.0, f"{STEER_JOINT} axis (-sin lambda, 0, cos lambda)"),
        (com_R == [0.0] * 3 and com_F == [0.0] * 3, "wheel centres of mass on their axles"),
        (com_B[1] == 0.0 and com_H[1] == 0.0, "centres of mass in the bicycle's plane of symmetry (y = 0)"),
        (
            i_R["ixx"] == i_R["izz"] and i_F["ixx"] == i_F["izz"] and i_R["ixz"] == 0.0 and i_F["ixz"] == 0.0,
            "axisymmetric wheels (ixx = izz, ixz = 0)",
        ),
    ]
    for ok, expected in checks:
        if not ok:
            raise UrdfError(source, f"not a bicycle of build_whipple_urdf: expected {expected}")
    w, c = contact_xyz[0], steer_xyz[0]
    values = {
        "w": w,
        "c": c,
        "lam": math.atan2(-steer_axis[0], steer_axis[2]),
        "g": gravity,
        "r_R": r_R,
        "m_R": m_R,
        "I_Rxx": i_R["ixx"],
        "I_Ryy": i_R["iyy"],
        "x_B": com_B[0],
        "z_B": -com_B[2],
        "m_B": m_B,
        "I_Bxx": i_B["ixx"],
        "I_Byy": i_B["iyy"],
        "I_Bzz": i_B["izz"],
        "I_Bxz": -i_B["ixz"],
        "x_H": (w + c) + com_H[0],
        "z_H": -com_H[2],
        "m_H": m_H,
        "I_Hxx": i_H["ixx"],
        "I_Hyy": i_H["iyy"],
        "I_Hzz": i_H["izz"],
        "I_Hxz": -i_H["ixz"],
        "r_F": r_F,
        "m_F": m_F,
        "I_Fxx": i_F["ixx"],
        "I_Fyy": i_F["iyy"],
    }
    return WhippleParameters(**check_whipple_values(values, source))
