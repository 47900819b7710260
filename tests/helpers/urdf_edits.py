"""Robots outside the paper's closed forms, made by editing the generated URDF text of a WipParameters robot."""

from __future__ import annotations

import math
import re

import numpy as np

import wip_pin

#: Rotation of the body's principal axes (products of inertia) [rad], COM
#: offsets [m] and wheel changes [-] of the three robots.
BODY_ROTATION = (0.3, -0.2, 0.4)


COM_OFFSET = (0.03, -0.02)


LEFT_WHEEL_MASS_FACTOR = 1.6


LEFT_WHEEL_INERTIA_FACTOR = 1.3


def _number(x: float) -> str:
    return repr(float(x))


def _body_inertial(text: str) -> re.Match:
    match = re.search(r'(<link name="body">\s*<inertial>\s*<origin xyz=")([^"]*)(".*?<inertia )([^/]*)(/>)', text, re.S)
    assert match is not None
    return match


def rotation_matrix(rotation_vector) -> np.ndarray:
    """Rodrigues' formula for a rotation vector [rad]."""
    w = np.asarray(rotation_vector, dtype=float)
    angle = float(np.linalg.norm(w))
    if angle == 0.0:
        return np.eye(3)
    k = w / angle
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * K @ K


def inertia_attributes(inertia: np.ndarray) -> str:
    """The attributes of a URDF ``<inertia>`` element for a 3 x 3 tensor."""
    names = {"ixx": (0, 0), "ixy": (0, 1), "ixz": (0, 2), "iyy": (1, 1), "iyz": (1, 2), "izz": (2, 2)}
    return " ".join(f'{name}="{_number(inertia[i, j])}"' for name, (i, j) in names.items()) + " "


def with_products_of_inertia(params: wip_pin.WipParameters, rotation_vector) -> str:
    """The URDF of ``params`` with the body's principal axes turned by ``rotation_vector``."""
    text = wip_pin.build_urdf(params)
    R = rotation_matrix(rotation_vector)
    inertia = R @ np.diag(params.body_inertia) @ R.T
    m = _body_inertial(text)
    return text[: m.start(4)] + inertia_attributes(inertia) + text[m.end(4) :]


def with_com_offset(params: wip_pin.WipParameters, dx: float, dy: float) -> str:
    """The URDF of ``params`` with the body COM moved by (dx, dy) [m] off the body z axis."""
    text = wip_pin.build_urdf(params)
    m = _body_inertial(text)
    origin = f"{_number(dx)} {_number(dy)} {_number(params.com_distance)}"
    return text[: m.start(2)] + origin + text[m.end(2) :]


def with_unequal_wheels(params: wip_pin.WipParameters, mass_factor: float, inertia_factor: float) -> str:
    """The URDF of ``params`` with the left wheel's mass and inertias scaled."""
    text = wip_pin.build_urdf(params)
    match = re.search(r'<link name="left_wheel">.*?</link>', text, re.S)
    assert match is not None
    link = match.group(0)
    link = link.replace(
        f'<mass value="{_number(params.wheel_mass)}"/>', f'<mass value="{_number(params.wheel_mass * mass_factor)}"/>'
    )
    diametral, axial = params.wheel_inertia_diametral, params.wheel_inertia_axial
    inertia = np.diag([diametral, axial, diametral]) * inertia_factor
    link = re.sub(r"<inertia [^/]*/>", f"<inertia {inertia_attributes(inertia)}/>", link)
    return text.replace(match.group(0), link)
