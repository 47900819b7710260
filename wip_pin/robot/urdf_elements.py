"""The URDF elements wip_pin reads, from the ``<robot>`` element already parsed by :mod:`urdf_xml`.

Links (inertial, visual and collision geometry) and joints (type, parent,
child, origin, axis, limit, mimic): what :mod:`wip_pin.robot.urdf_reader`
and the rolling engine's wheel detection need, read with the URDF
specification's defaults (an absent ``<origin>`` is the identity, an absent
``<axis>`` is x, an absent ``<mass>`` value is 0, an absent inertia
component is 1 on the diagonal and 0 off it, as urdfdom and yourdfpy read
them). Materials, transmissions, dynamics and calibration are not read:
wip_pin needs none of them and Pinocchio's parser checks the whole file
anyway. A malformed value (a number that does not parse, a vector of the
wrong length, a missing required attribute or element) is one
:class:`~wip_pin.exceptions.UrdfError`.

This replaces yourdfpy for reading: yourdfpy imports trimesh, scipy.spatial
and networkx at import (about a second), which every command that reads a
URDF paid for six small dataclasses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from lxml import etree

from wip_pin.exceptions import UrdfError


@dataclass(frozen=True)
class Box:
    """A ``<box>``."""

    size: np.ndarray  # (3,) full edge lengths [m]


@dataclass(frozen=True)
class Cylinder:
    """A ``<cylinder>``."""

    radius: float  # [m]
    length: float  # [m], along the geometry frame's z


@dataclass(frozen=True)
class Sphere:
    """A ``<sphere>``."""

    radius: float  # [m]


@dataclass(frozen=True)
class Mesh:
    """A ``<mesh>`` (its file is not loaded)."""

    filename: str
    scale: float | np.ndarray | None


@dataclass(frozen=True)
class Geometry:
    """One of box, cylinder, sphere, mesh (the others None)."""

    box: Box | None = None
    cylinder: Cylinder | None = None
    sphere: Sphere | None = None
    mesh: Mesh | None = None


@dataclass(frozen=True)
class Shape:
    """A ``<visual>`` or ``<collision>``: its geometry and its pose in the link frame."""

    name: str | None
    geometry: Geometry
    origin: np.ndarray | None  # (4, 4) homogeneous transform, None when absent


@dataclass(frozen=True)
class Inertial:
    """A link's ``<inertial>``."""

    origin: np.ndarray | None  # (4, 4), the COM frame in the link frame
    mass: float | None  # [kg], None when <mass> is absent
    inertia: np.ndarray | None  # (3, 3) about the COM, in the COM frame [kg m^2]


@dataclass(frozen=True)
class Link:
    """A ``<link>``."""

    name: str
    inertial: Inertial | None
    visuals: list[Shape] = field(default_factory=list)
    collisions: list[Shape] = field(default_factory=list)


@dataclass(frozen=True)
class Limit:
    """A joint's ``<limit>`` (None where an attribute is absent)."""

    effort: float | None
    velocity: float | None
    lower: float | None
    upper: float | None


@dataclass(frozen=True)
class Mimic:
    """A joint's ``<mimic>``: the joint it copies."""

    joint: str | None


@dataclass(frozen=True)
class Joint:
    """A ``<joint>``."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray | None  # (4, 4), the joint frame in the parent link frame
    axis: np.ndarray  # (3,) in the joint frame
    limit: Limit | None
    mimic: Mimic | None


@dataclass(frozen=True)
class Robot:
    """The ``<robot>``: its links and joints in file order."""

    name: str
    links: list[Link]
    joints: list[Joint]


def _float(value: str | None) -> float | None:
    return None if value is None else float(value)


def _vector(text: str, size: int, what: str) -> np.ndarray:
    values = [float(token) for token in text.split()]
    if len(values) < size:
        raise ValueError(f"{what} {text!r} has {len(values)} numbers, expected {size}")
    # more than `size` numbers: Pinocchio's parser refuses the file with the element and link named
    return np.array(values[:size], dtype=float)


def _rotation_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF's fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _origin(element: etree._Element | None) -> np.ndarray | None:
    if element is None:
        return None
    transform = np.eye(4)
    transform[:3, :3] = _rotation_rpy(*_vector(element.get("rpy", "0 0 0"), 3, "origin rpy"))
    transform[:3, 3] = _vector(element.get("xyz", "0 0 0"), 3, "origin xyz")
    return transform


def _scale(element: etree._Element) -> float | np.ndarray | None:
    text = element.get("scale")
    if text is None:
        return None
    values = [float(token) for token in text.replace(",", " ").split()]
    if not values:
        return None
    return values[0] if len(values) == 1 else np.array(values)


def _geometry(element: etree._Element | None) -> Geometry:
    if element is None or len(element) == 0:
        raise ValueError("a <visual> or <collision> has no <geometry> shape")
    shape = element[0]
    if shape.tag == "box":
        return Geometry(box=Box(size=np.array(shape.attrib["size"].replace(",", " ").split(), dtype=float)))
    if shape.tag == "cylinder":
        return Geometry(cylinder=Cylinder(radius=float(shape.attrib["radius"]), length=float(shape.attrib["length"])))
    if shape.tag == "sphere":
        return Geometry(sphere=Sphere(radius=float(shape.attrib["radius"])))
    if shape.tag == "mesh":
        filename = shape.get("filename")
        if filename is None:
            raise ValueError("a <mesh> has no filename")
        return Geometry(mesh=Mesh(filename=filename, scale=_scale(shape)))
    raise ValueError(f"unknown geometry <{shape.tag}>: expected box, cylinder, sphere or mesh")


def _shape(element: etree._Element) -> Shape:
    geometry = _geometry(element.find("geometry"))
    return Shape(name=element.get("name"), geometry=geometry, origin=_origin(element.find("origin")))


def _inertia(element: etree._Element | None) -> np.ndarray | None:
    if element is None:
        return None
    ixx, iyy, izz = (float(element.get(name, 1.0)) for name in ("ixx", "iyy", "izz"))
    ixy, ixz, iyz = (float(element.get(name, 0.0)) for name in ("ixy", "ixz", "iyz"))
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _inertial(element: etree._Element | None) -> Inertial | None:
    if element is None:
        return None
    mass = element.find("mass")
    return Inertial(
        origin=_origin(element.find("origin")),
        mass=None if mass is None else float(mass.get("value", 0.0)),
        inertia=_inertia(element.find("inertia")),
    )


def _link(element: etree._Element) -> Link:
    return Link(
        name=element.attrib["name"],
        inertial=_inertial(element.find("inertial")),
        visuals=[_shape(v) for v in element.findall("visual")],
        collisions=[_shape(c) for c in element.findall("collision")],
    )


def _joint(element: etree._Element) -> Joint:
    name = element.attrib["name"]
    joint_type = element.get("type")
    if joint_type is None:
        raise ValueError(f"joint '{name}' has no type")
    ends = {}
    for end in ("parent", "child"):
        end_element = element.find(end)
        if end_element is None or end_element.get("link") is None:
            raise ValueError(f"joint '{name}' has no <{end} link=...>")
        ends[end] = end_element.get("link")
    axis = element.find("axis")
    limit = element.find("limit")
    mimic = element.find("mimic")
    return Joint(
        name=name,
        type=joint_type,
        parent=ends["parent"],
        child=ends["child"],
        origin=_origin(element.find("origin")),
        axis=np.array([1.0, 0.0, 0.0]) if axis is None else _vector(axis.get("xyz", "1 0 0"), 3, "axis xyz"),
        limit=None
        if limit is None
        else Limit(*(_float(limit.get(key)) for key in ("effort", "velocity", "lower", "upper"))),
        mimic=None if mimic is None else Mimic(joint=mimic.get("joint")),
    )


def read_robot_elements(label: str, root: etree._Element) -> Robot:
    """The links and joints of the already parsed ``<robot>`` element.

    Args:
        label: The file (or ``<URDF text>``) for messages.
        root: The ``<robot>`` element from :func:`wip_pin.robot.urdf_xml.parse_urdf_xml`.

    Raises:
        UrdfError: On a malformed value, a missing required attribute or element.
    """
    try:
        return Robot(
            name=root.attrib["name"],
            links=[_link(link) for link in root.findall("link")],
            joints=[_joint(joint) for joint in root.findall("joint")],
        )
    except (KeyError, ValueError, TypeError) as exc:  # float(), attrib[...], a shape's fields
        raise UrdfError(label, f"invalid URDF ({type(exc).__name__}: {exc})") from None


__all__ = [
    "Box",
    "Cylinder",
    "Geometry",
    "Inertial",
    "Joint",
    "Limit",
    "Link",
    "Mesh",
    "Mimic",
    "Robot",
    "Shape",
    "Sphere",
    "read_robot_elements",
]
