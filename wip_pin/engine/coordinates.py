r"""Maps between Pinocchio's coordinates and the paper's q = (x, y, theta, alpha, phi1, phi2).

Pinocchio configuration ``q`` (nq = 9 for continuous wheel joints)::

    q[0:2]  x, y          axle midpoint on the ground plane, world frame [m]
    q[2:4]  cos, sin      of the heading theta (counter-clockwise seen from above)
    q[4]    alpha         pitch about the axle [rad], > 0 tilts the COM forward
    wheels  cos, sin      of each wheel angle *relative to the body* (continuous
                          joint; a bounded ``revolute`` joint stores the angle)

Pinocchio velocity ``v`` (nv = 6)::

    v[0]    v             forward speed of the axle midpoint along the heading [m/s]
    v[1]    lateral speed of the axle midpoint [m/s] (0 on the constraint)
    v[2]    theta_dot     yaw rate [rad/s]
    v[3]    alpha_dot     pitch rate [rad/s]
    wheels  phi_dot_rel   wheel rates relative to the body [rad/s]

(v[0], v[1], v[2]) is the left-trivialised SE(2) body velocity xi = g^{-1} g_dot
of the paper's Case II: xi_1 = cos(theta) x_dot + sin(theta) y_dot,
xi_2 = -sin(theta) x_dot + cos(theta) y_dot, xi_3 = theta_dot.

Paper coordinates: wheel 1 is the left wheel (at +d/2 on the body's lateral
axis), wheel 2 the right. Wheel angles come in two conventions:

* ``relative``: measured from the body, what the URDF joints measure and
  what the paper's text says;
* ``absolute``: measured about the axle from the heading frame, which is
  what the paper's equations use: phi_abs = alpha + phi_rel.

Angles read back from ``q`` are wrapped to (-pi, pi].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wip_pin.exceptions import ChoiceError, StateError

#: Wheel-angle conventions understood everywhere an angle or rate of a wheel
#: is read or written.
WHEEL_ANGLE_CONVENTIONS = ("relative", "absolute")

#: Indices of the root joint in Pinocchio's q and v.
Q_X, Q_Y, Q_COS_THETA, Q_SIN_THETA, Q_ALPHA = 0, 1, 2, 3, 4
V_FORWARD, V_LATERAL, V_YAW, V_PITCH = 0, 1, 2, 3


@dataclass(frozen=True)
class CoordinateLayout:
    """Where each wheel lives in Pinocchio's q and v.

    Attributes:
        nq: Size of the configuration vector.
        nv: Size of the velocity vector (6).
        wheel_q: Index in q of the left and right wheel joints.
        wheel_nq: 2 for a continuous joint (cos, sin), 1 for a revolute one.
        wheel_v: Index in v of the left and right wheel joints.
    """

    nq: int
    nv: int
    wheel_q: tuple[int, int]
    wheel_nq: tuple[int, int]
    wheel_v: tuple[int, int]


def check_wheel_angles(wheel_angles: str) -> None:
    """Raise :class:`ChoiceError` unless ``wheel_angles`` is a known convention."""
    if wheel_angles not in WHEEL_ANGLE_CONVENTIONS:
        raise ChoiceError("wheel-angle convention", wheel_angles, WHEEL_ANGLE_CONVENTIONS)


def absolute_wheel_angle(alpha: float, phi_relative: float) -> float:
    """Wheel angle about the axle from the heading frame: alpha + phi_rel [rad]."""
    return alpha + phi_relative


def relative_wheel_angle(alpha: float, phi_absolute: float) -> float:
    """Wheel angle measured from the body: phi_abs - alpha [rad]."""
    return phi_absolute - alpha


def _check_coordinates(**values: float) -> None:
    """Raise :class:`StateError` naming the first coordinate that is not a finite real number."""
    for name, value in values.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise StateError(name, value, "a real number [m or rad]")
        if not math.isfinite(float(value)):
            raise StateError(name, value, "a finite number [m or rad]")


def build_configurations(
    layout: CoordinateLayout, coordinates: np.ndarray, wheel_angles: str = "relative"
) -> np.ndarray:
    """Pinocchio configurations from the paper's coordinates, one state per row.

    Args:
        layout: The model's coordinate layout.
        coordinates: (N, 6) rows (x [m], y [m], theta, alpha, phi1, phi2 [rad]);
            phi1 is the left wheel. Angles are any real numbers.
        wheel_angles: ``relative`` or ``absolute`` (see module docstring).

    Returns:
        q (N, nq), with every cos/sin pair on the unit circle (numpy's cos
        and sin, which equal ``math.cos``/``math.sin`` to the last bit).

    Raises:
        ChoiceError: For an unknown ``wheel_angles`` convention.
    """
    check_wheel_angles(wheel_angles)
    coordinates = np.asarray(coordinates, dtype=float).reshape(-1, 6)
    alpha = coordinates[:, 3]
    q = np.empty((coordinates.shape[0], layout.nq))
    q[:, Q_X], q[:, Q_Y] = coordinates[:, 0], coordinates[:, 1]
    q[:, Q_COS_THETA], q[:, Q_SIN_THETA] = np.cos(coordinates[:, 2]), np.sin(coordinates[:, 2])
    q[:, Q_ALPHA] = alpha
    for k, (index, size) in enumerate(zip(layout.wheel_q, layout.wheel_nq, strict=True)):
        angle = coordinates[:, 4 + k]
        relative = angle - alpha if wheel_angles == "absolute" else angle  # relative_wheel_angle, row-wise
        if size == 2:
            q[:, index], q[:, index + 1] = np.cos(relative), np.sin(relative)
        else:
            q[:, index] = relative
    return q


def build_configuration(
    layout: CoordinateLayout,
    x: float = 0.0,
    y: float = 0.0,
    theta: float = 0.0,
    alpha: float = 0.0,
    phi_left: float = 0.0,
    phi_right: float = 0.0,
    wheel_angles: str = "relative",
) -> np.ndarray:
    """Pinocchio configuration from the paper's coordinates: :func:`build_configurations` of one state.

    Args:
        layout: The model's coordinate layout.
        x: Axle midpoint x [m].
        y: Axle midpoint y [m].
        theta: Heading [rad].
        alpha: Pitch [rad].
        phi_left: Left wheel angle (paper's phi1) [rad].
        phi_right: Right wheel angle (paper's phi2) [rad].
        wheel_angles: ``relative`` or ``absolute`` (see module docstring).

    Returns:
        q (nq,), with every cos/sin pair on the unit circle.

    Raises:
        StateError: When a coordinate is not a finite real number.
        ChoiceError: For an unknown ``wheel_angles`` convention.
    """
    try:
        finite = math.isfinite(x + y + theta + alpha + phi_left + phi_right)
    except TypeError:
        finite = False
    if not finite:
        _check_coordinates(x=x, y=y, theta=theta, alpha=alpha, phi_left=phi_left, phi_right=phi_right)
    return build_configurations(layout, np.array([[x, y, theta, alpha, phi_left, phi_right]]), wheel_angles)[0]


def paper_configurations(layout: CoordinateLayout, q: np.ndarray, wheel_angles: str = "relative") -> np.ndarray:
    """The paper's (x, y, theta, alpha, phi1, phi2) of every row of q (N, nq) -> (N, 6).

    Angles (theta and the wheel angles) are wrapped to (-pi, pi]. The angles
    come from ``math.atan2`` mapped over the columns: numpy's vectorised
    arctan2 differs from it in the last bit for some inputs, and a trajectory
    file's q_paper is read back against this map.
    """
    check_wheel_angles(wheel_angles)
    atan2, sin, cos = math.atan2, math.sin, math.cos
    q = np.asarray(q, dtype=float).reshape(-1, layout.nq)
    columns = q.T.tolist()
    out = np.empty((q.shape[0], 6))
    out[:, 0], out[:, 1], out[:, 3] = q[:, Q_X], q[:, Q_Y], q[:, Q_ALPHA]
    out[:, 2] = list(map(atan2, columns[Q_SIN_THETA], columns[Q_COS_THETA]))
    alpha = columns[Q_ALPHA]
    for k, (index, size) in enumerate(zip(layout.wheel_q, layout.wheel_nq, strict=True)):
        relative = list(map(atan2, columns[index + 1], columns[index])) if size == 2 else columns[index]
        if wheel_angles == "absolute":
            relative = list(map(absolute_wheel_angle, alpha, relative))
        out[:, 4 + k] = list(map(atan2, map(sin, relative), map(cos, relative)))
    return out


def paper_configuration(layout: CoordinateLayout, q: np.ndarray, wheel_angles: str = "relative") -> np.ndarray:
    """The paper's (x, y, theta, alpha, phi1, phi2) from a Pinocchio q: :func:`paper_configurations` of one row.

    Angles (theta and the wheel angles) are wrapped to (-pi, pi].
    """
    return paper_configurations(layout, q, wheel_angles)[0]


def rates_matrix(layout: CoordinateLayout, q: np.ndarray, wheel_angles: str = "relative") -> np.ndarray:
    r"""The matrix P(q) with paper rates q_dot = P(q) v.

    Rows (x_dot, y_dot, theta_dot, alpha_dot, phi1_dot, phi2_dot); columns
    Pinocchio's velocity. P is invertible; covectors map with P^{-T}, so the
    paper's dL/dq_dot = P^{-T} M v.
    """
    check_wheel_angles(wheel_angles)
    c, s = float(q[Q_COS_THETA]), float(q[Q_SIN_THETA])
    norm = math.hypot(c, s)
    c, s = c / norm, s / norm
    P = np.zeros((6, layout.nv))
    P[0, V_FORWARD], P[0, V_LATERAL] = c, -s
    P[1, V_FORWARD], P[1, V_LATERAL] = s, c
    P[2, V_YAW] = 1.0
    P[3, V_PITCH] = 1.0
    for k, index in enumerate(layout.wheel_v):
        P[4 + k, index] = 1.0
        if wheel_angles == "absolute":
            P[4 + k, V_PITCH] = 1.0
    return P


def rates_from_velocity(
    layout: CoordinateLayout, q: np.ndarray, v: np.ndarray, wheel_angles: str = "relative"
) -> np.ndarray:
    """Paper rates (x_dot, y_dot, theta_dot, alpha_dot, phi1_dot, phi2_dot) from v."""
    return rates_matrix(layout, q, wheel_angles) @ np.asarray(v, dtype=float)


def velocity_from_rates(
    layout: CoordinateLayout, q: np.ndarray, rates: np.ndarray, wheel_angles: str = "relative"
) -> np.ndarray:
    """Pinocchio velocity v from the paper rates (inverse of :func:`rates_from_velocity`)."""
    return np.linalg.solve(rates_matrix(layout, q, wheel_angles), np.asarray(rates, dtype=float))
