r"""Contact rows of thin rolling discs on the ground plane, and their exact drift.

For a wheel with centre c, world axle a and radius r, the contact point is

    p = c - r n_hat,   n_hat = unit(z - (z . a) a),

the lowest point of the wheel circle at any lean and steer. Its contact frame
is (z, t, l): the upward vertical z, the rolling direction t = unit(a x z)
= a x n_hat and the horizontal lateral direction l = z x t. The material
point of the wheel at p moves with

    v_m = v_c + omega x (p - c) = v_O + omega x p = J_m(q) v,

with (v_O, omega) = J_w v the wheel's world spatial velocity (v_O the
velocity of the body point at the world origin; J_w is Pinocchio's world
Jacobian ``data.J`` on the wheel's supporting joints). A row e . v_m thus
has the six coefficients (e, p x e) on J_w. Each wheel gives three rows, in
this order:

* height:       z . J_m, the velocity form of the holonomic row
  c_z - r sqrt(1 - a_z^2) = ground height (p moves over the wheel along the
  rim tangent t, which is horizontal, so z . p_dot = z . v_m);
* longitudinal: t . J_m (no slip along the rolling direction);
* lateral:      l . J_m (no slip sideways).

Drift: the part of d/dt (e . J_m v) that does not depend on v_dot, for each
row direction e, is

    e_dot . v_m + e . (a_c0 + alpha_0 x (p - c) + omega x (p_dot - c_dot)),

with a_c0, alpha_0 the classical acceleration of the centre and the angular
acceleration at v_dot = 0, and p_dot - c_dot = -r n_hat_dot, the rate of the
geometric contact point relative to the centre. It is evaluated from the
centre's velocity and classical acceleration (LOCAL_WORLD_ALIGNED), which keep
their digits far from the world origin. That last term is where a point
contact on a material point goes wrong: the material point would give
omega x (omega x (p - c)), its centripetal acceleration r omega^2 toward
the centre, which the moving contact point does not have.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from wip_pin.engine.rolling.wheels import Wheel
from wip_pin.exceptions import ConstraintError

#: Smallest |a x z| (the sine of the angle between axle and vertical) at
#: which the contact point is defined [-]: a disc lying flat touches the
#: ground along its whole rim, and n_hat divides by this sine.
FLAT_WHEEL_LIMIT = 1e-6

#: Row kinds of each wheel, in row order.
ROW_KINDS = ("height", "longitudinal", "lateral")
_ALL_KINDS = (0, 1, 2)

_Z = np.array([0.0, 0.0, 1.0])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The cross product of two 3-vectors (numpy's cross is generic over axes, and slow on 3-vectors)."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def _contact_directions(axle: np.ndarray, link: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(n_hat, t, l, s) for a world axle a, s = |a x z| = sqrt(1 - a_z^2)."""
    s = math.sqrt(max(0.0, 1.0 - axle[2] * axle[2]))
    if s < FLAT_WHEEL_LIMIT:
        axle_text = np.round(axle, 9).tolist()
        raise ConstraintError(f"wheel '{link}' lies flat (axle {axle_text} vertical): it has no contact point")
    n_hat = (_Z - axle[2] * axle) / s
    t = _cross(axle, _Z) / s
    return n_hat, t, _cross(_Z, t), s


def compute_contact_points(model: pin.Model, data: pin.Data, wheels: Sequence[Wheel], q: np.ndarray) -> np.ndarray:
    """Contact points p = c - r n_hat of every wheel (n x 3) [m], world frame."""
    pin.framesForwardKinematics(model, data, q)
    points = []
    for wheel in wheels:
        placement = data.oMf[wheel.frame_id]
        n_hat, _, _, _ = _contact_directions(placement.rotation @ wheel.axis_in_link, wheel.link)
        points.append(placement.translation - wheel.radius * n_hat)
    return np.array(points).reshape(len(wheels), 3)


def compute_contact_frames(model: pin.Model, data: pin.Data, wheels: Sequence[Wheel], q: np.ndarray) -> np.ndarray:
    """Contact frames (n x 3 x 3): rows z, t, l of each wheel (the rows' directions)."""
    pin.framesForwardKinematics(model, data, q)
    frames = []
    for wheel in wheels:
        _, t, lateral, _ = _contact_directions(data.oMf[wheel.frame_id].rotation @ wheel.axis_in_link, wheel.link)
        frames.append(np.array([_Z, t, lateral]))
    return np.array(frames).reshape(len(wheels), 3, 3)


@dataclass(frozen=True)
class ContactLayout:
    """The constant structure of a set of contact rows: which wheel, which kind, which joint columns.

    Built once per model (:func:`build_contact_layout`: reading the model's
    supports costs more than an evaluation); evaluating the rows then takes
    one product with Pinocchio's world Jacobians, masked per row.

    Attributes:
        wheels: The wheels.
        rows: (wheel index, kind index into :data:`ROW_KINDS`) of each row, in order.
        axes: Each wheel's unit axle in its frame, as Python floats.
        row_masks: (m x nv) for each row, 1 where a joint velocity moves its
            wheel (the columns of the wheel frame's supporting joints), else 0.
        runs: (wheel, frame id, radius [m], axis, kinds) of each run of
            consecutive rows of one wheel, the fields the evaluation reads.
    """

    wheels: tuple[Wheel, ...]
    rows: tuple[tuple[int, int], ...]
    axes: tuple[tuple[float, float, float], ...]
    row_masks: np.ndarray
    runs: tuple[tuple[Wheel, int, float, tuple[float, float, float], tuple[int, ...]], ...]


def build_contact_layout(model: pin.Model, wheels: Sequence[Wheel], rows: Sequence[int] | None = None) -> ContactLayout:
    """The layout of the contact rows ``rows`` (indices 3 i + kind; default all, in order) of ``wheels``."""
    wheels = tuple(wheels)
    selected = tuple(range(3 * len(wheels))) if rows is None else tuple(rows)
    masks = np.zeros((len(wheels), model.nv))
    for i, wheel in enumerate(wheels):
        for joint_id in model.supports[model.frames[wheel.frame_id].parentJoint]:
            joint = model.joints[joint_id]
            masks[i, joint.idx_v : joint.idx_v + joint.nv] = 1.0
    axes = tuple(_axis(w) for w in wheels)
    row_masks = masks[[i // 3 for i in selected]].reshape(len(selected), model.nv)
    runs: list[tuple[int, list[int]]] = []
    for i in selected:
        if runs and runs[-1][0] == i // 3:
            runs[-1][1].append(i % 3)
        else:
            runs.append((i // 3, [i % 3]))
    return ContactLayout(
        wheels,
        tuple((i // 3, i % 3) for i in selected),
        axes,
        row_masks,
        tuple((wheels[i], wheels[i].frame_id, wheels[i].radius, axes[i], tuple(kinds)) for i, kinds in runs),
    )


def _wheel_geometry(wheel: Wheel, axis: tuple[float, float, float], placement: pin.SE3) -> tuple[float, ...]:
    """(a, c, s) of one wheel, world axle and centre and s = |a x z|, as Python floats.

    Per-element numpy access costs more than the arithmetic on floats.
    """
    (r00, r01, r02, c0), (r10, r11, r12, c1), (r20, r21, r22, c2), _ = placement.homogeneous.tolist()
    x, y, z = axis
    a0, a1, a2 = r00 * x + r01 * y + r02 * z, r10 * x + r11 * y + r12 * z, r20 * x + r21 * y + r22 * z
    s = math.sqrt(max(0.0, 1.0 - a2 * a2))
    if s < FLAT_WHEEL_LIMIT:
        raise ConstraintError(
            f"wheel '{wheel.link}' lies flat (axle {[round(c, 9) for c in (a0, a1, a2)]} vertical): no contact point"
        )
    return a0, a1, a2, c0, c1, c2, s


def _coefficients_and_drift(
    kinds: tuple[int, ...],
    radius: float,
    geometry: tuple[float, ...],
    twist: Sequence[float] | None,
    acceleration: Sequence[float] | None,
    coefficients: list[float],
    drift: list[float],
) -> None:
    r"""Append one wheel's row coefficients (6 per row) and, with its motion, its drift terms.

    A row e . v_m(p) of the material point at p is, in Pinocchio's world
    spatial velocity (v_O, omega) of the wheel (v_O the velocity of the body
    point at the world origin), e . v_O + (p x e) . omega: its coefficients
    on the world Jacobian are (e, p x e). Its drift (module docstring) is

        e_dot . v_m + e . a_m,   a_m = a_c + alpha x (p - c) - r omega x n_hat_dot,

    from the wheel centre's velocity v_c and classical acceleration a_c at
    zero v_dot and the angular velocity and acceleration (the frame's
    LOCAL_WORLD_ALIGNED velocity and classical acceleration): quantities at
    the centre, not at the world origin, so that the drift keeps its digits
    far from the origin (world-origin quantities grow with |c| and cancel).

    Args:
        kinds: Row kinds to append (indices into :data:`ROW_KINDS`).
        radius: r [m].
        geometry: (a, c, s) from :func:`_wheel_geometry`.
        twist: (v_c, omega) [m/s, rad/s], or None for the rows only.
        acceleration: (a_c, alpha) at zero v_dot [m/s^2, rad/s^2], or None.
        coefficients: Output, extended by 6 floats per row.
        drift: Output, extended by one float per row.
    """
    a0, a1, a2, c0, c1, c2, s = geometry
    r = radius
    n0, n1, n2 = -a2 * a0 / s, -a2 * a1 / s, s  # n_hat = (z - a_z a) / s
    p0, p1, p2 = c0 - r * n0, c1 - r * n1, c2 - r * n2
    t0, t1 = a1 / s, -a0 / s  # t = a x z / s, horizontal
    l0, l1 = a0 / s, a1 / s  # l = z x t
    if twist is None or acceleration is None:
        for kind in kinds:
            if kind == 0:
                coefficients += (0.0, 0.0, 1.0, p1, -p0, 0.0)
            else:
                e0, e1 = (t0, t1) if kind == 1 else (l0, l1)
                coefficients += (e0, e1, 0.0, -p2 * e1, p2 * e0, p0 * e1 - p1 * e0)
        return
    v0, v1, _, w0, w1, w2 = twist
    b0, b1, b2, al0, al1, al2 = acceleration
    d0, d1, d2 = w1 * a2 - w2 * a1, w2 * a0 - w0 * a2, w0 * a1 - w1 * a0  # a_dot = omega x a
    s_rate = -a2 * d2 / s
    # n_hat_dot = (-a_z_dot a - a_z a_dot - s_dot n_hat) / s
    m0 = (-d2 * a0 - a2 * d0 - s_rate * n0) / s
    m1 = (-d2 * a1 - a2 * d1 - s_rate * n1) / s
    m2 = (-d2 * a2 - a2 * d2 - s_rate * n2) / s
    u0, u1 = (d1 - s_rate * t0) / s, (-d0 - s_rate * t1) / s  # t_dot = (a_dot x z - s_dot t) / s
    # v_m = v_c - r omega x n_hat (horizontal part); a_m = a_c - r alpha x n_hat - r omega x n_hat_dot
    vm0 = v0 - r * (w1 * n2 - w2 * n1)
    vm1 = v1 - r * (w2 * n0 - w0 * n2)
    am0 = b0 - r * (al1 * n2 - al2 * n1) - r * (w1 * m2 - w2 * m1)
    am1 = b1 - r * (al2 * n0 - al0 * n2) - r * (w2 * m0 - w0 * m2)
    am2 = b2 - r * (al0 * n1 - al1 * n0) - r * (w0 * m1 - w1 * m0)
    for kind in kinds:
        if kind == 0:
            coefficients += (0.0, 0.0, 1.0, p1, -p0, 0.0)
            drift.append(am2)
        elif kind == 1:
            coefficients += (t0, t1, 0.0, -p2 * t1, p2 * t0, p0 * t1 - p1 * t0)
            drift.append(u0 * vm0 + u1 * vm1 + t0 * am0 + t1 * am1)
        else:
            coefficients += (l0, l1, 0.0, -p2 * l1, p2 * l0, p0 * l1 - p1 * l0)
            drift.append(-u1 * vm0 + u0 * vm1 + l0 * am0 + l1 * am1)  # l_dot = z x t_dot


def rows_after_kinematics(model: pin.Model, data: pin.Data, layout: ContactLayout) -> np.ndarray:
    """The layout's rows (m x nv) from data holding joint placements and world Jacobians (``computeJointJacobians``)."""
    coefficients: list[float] = []
    for wheel, frame, radius, axis, kinds in layout.runs:
        geometry = _wheel_geometry(wheel, axis, pin.updateFramePlacement(model, data, frame))
        _coefficients_and_drift(kinds, radius, geometry, None, None, coefficients, [])
    rows = np.array(coefficients).reshape(len(layout.rows), 6).dot(data.J)  # ndarray.dot: less overhead than @
    rows *= layout.row_masks
    return rows


def rows_and_drift_after_kinematics(
    model: pin.Model, data: pin.Data, layout: ContactLayout
) -> tuple[np.ndarray, np.ndarray]:
    """The layout's rows (m x nv) and drift (m,) [m/s^2].

    data holds joint placements, world Jacobians, and joint velocities and
    accelerations at zero v_dot (``computeAllTerms``, or
    ``computeJointJacobians`` and ``forwardKinematics(q, v, 0)``): each
    wheel's centre velocity and classical acceleration are Pinocchio's
    frame velocity and classical acceleration (LOCAL_WORLD_ALIGNED).
    """
    coefficients: list[float] = []
    drift: list[float] = []
    centred = pin.LOCAL_WORLD_ALIGNED
    for wheel, frame, radius, axis, kinds in layout.runs:
        geometry = _wheel_geometry(wheel, axis, pin.updateFramePlacement(model, data, frame))
        twist = pin.getFrameVelocity(model, data, frame, centred).vector.tolist()
        acceleration = pin.getFrameClassicalAcceleration(model, data, frame, centred).vector.tolist()
        _coefficients_and_drift(kinds, radius, geometry, twist, acceleration, coefficients, drift)
    rows = np.array(coefficients).reshape(len(layout.rows), 6).dot(data.J)
    rows *= layout.row_masks
    return rows, np.array(drift)


def _axis(wheel: Wheel) -> tuple[float, float, float]:
    x, y, z = wheel.axis_in_link.tolist()
    return x, y, z


def compute_contact_rows(model: pin.Model, data: pin.Data, wheels: Sequence[Wheel], q: np.ndarray) -> np.ndarray:
    """All contact rows R(q) (3 n x nv), per wheel (height, longitudinal, lateral): R v = contact-frame v_m.

    The wheels need no :class:`ContactLayout` (building one costs more than
    a call): each wheel's world Jacobian comes from Pinocchio's frame
    Jacobian (WORLD), which is ``data.J`` on the wheel's supporting joints,
    what a layout's masks select.

    Raises:
        ConstraintError: When a wheel lies flat.
    """
    pin.computeJointJacobians(model, data, q)
    blocks = []
    for wheel in wheels:
        coefficients: list[float] = []
        geometry = _wheel_geometry(wheel, _axis(wheel), pin.updateFramePlacement(model, data, wheel.frame_id))
        _coefficients_and_drift(_ALL_KINDS, wheel.radius, geometry, None, None, coefficients, [])
        jacobian = pin.getFrameJacobian(model, data, wheel.frame_id, pin.WORLD)
        blocks.append(np.array(coefficients).reshape(3, 6).dot(jacobian))
    return np.vstack(blocks) if blocks else np.zeros((0, model.nv))


def compute_contact_rows_and_drift(
    model: pin.Model, data: pin.Data, wheels: Sequence[Wheel], q: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """R(q) (3 n x nv) and its drift b (3 n,) with d/dt (R v) = R v_dot + b [m/s^2].

    Per wheel as :func:`compute_contact_rows`, with the wheel frame's
    velocity and classical acceleration at zero v_dot (LOCAL_WORLD_ALIGNED).

    Raises:
        ConstraintError: When a wheel lies flat.
    """
    v = np.asarray(v, dtype=float)
    pin.computeJointJacobians(model, data, q)
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    blocks = []
    drift: list[float] = []
    centred = pin.LOCAL_WORLD_ALIGNED
    for wheel in wheels:
        coefficients: list[float] = []
        frame = wheel.frame_id
        geometry = _wheel_geometry(wheel, _axis(wheel), pin.updateFramePlacement(model, data, frame))
        jacobian = pin.getFrameJacobian(model, data, frame, pin.WORLD)
        twist = pin.getFrameVelocity(model, data, frame, centred).vector.tolist()
        acceleration = pin.getFrameClassicalAcceleration(model, data, frame, centred).vector.tolist()
        _coefficients_and_drift(_ALL_KINDS, wheel.radius, geometry, twist, acceleration, coefficients, drift)
        blocks.append(np.array(coefficients).reshape(3, 6).dot(jacobian))
    rows = np.vstack(blocks) if blocks else np.zeros((0, model.nv))
    return rows, np.array(drift)


def compute_contact_heights(
    model: pin.Model, data: pin.Data, wheels: Sequence[Wheel], q: np.ndarray, ground_height: float = 0.0
) -> np.ndarray:
    """Height of each contact point above the ground plane (n,) [m]: the holonomic rows' values."""
    return compute_contact_points(model, data, wheels, q)[:, 2] - ground_height


__all__ = [
    "FLAT_WHEEL_LIMIT",
    "ROW_KINDS",
    "ContactLayout",
    "build_contact_layout",
    "compute_contact_frames",
    "compute_contact_heights",
    "compute_contact_points",
    "compute_contact_rows",
    "compute_contact_rows_and_drift",
    "rows_after_kinematics",
    "rows_and_drift_after_kinematics",
]
