r"""The paper's symbols under a reading: parameters, coordinates, their true rates, the torques.

The rates and accelerations are the true motion through the sampled state
(Pinocchio's v and the projected accelerations) mapped to the paper's
coordinates, q_dot = P v. Rows x, y, theta and alpha of P involve no wheel
column, so their values are the same in both wheel-angle conventions: they
are computed once, with the absolute convention's P.
"""

from __future__ import annotations

import numpy as np

from wip_pin.engine.coordinates import V_FORWARD, V_LATERAL, V_YAW
from wip_pin.paper.truth.quantity import quantity
from wip_pin.paper.truth.rates import rates_inverse, rates_matrices

#: The convention the wheel-angle-free rows of P are computed in (any gives the same values).
_ANY_WHEEL_ANGLES = "absolute"


def _parameter(name: str, read):
    """Register the robot symbol ``name`` (absent, as an AttributeError, for a robot without WipParameters)."""

    def value(ctx):
        params = ctx.truth.wip.params
        if params is None:
            raise AttributeError(f"this robot has no paper symbol {name!r}", name=name)
        return read(params)

    value.__name__ = name
    value.__doc__ = f"The paper's {name} (robot parameter)."
    quantity()(value)


for _name, _read in (
    ("m_b", lambda p: p.body_mass),
    ("m_W", lambda p: p.wheel_mass),
    ("b", lambda p: p.com_distance),
    ("I_Bxx", lambda p: p.body_inertia[0]),
    ("I_Byy", lambda p: p.body_inertia[1]),
    ("I_Bzz", lambda p: p.body_inertia[2]),
    ("I_Wyy", lambda p: p.wheel_inertia_axial),
    ("I_Wzz", lambda p: p.wheel_inertia_diametral),
    ("g", lambda p: p.gravity),
    ("m_total", lambda p: p.total_mass),
):
    _parameter(_name, _read)


@quantity()
def r(ctx):
    """Wheel radius r [m]."""
    return ctx.truth.wip.wheel_radius


@quantity("track")
def d(ctx):
    """The paper's d [m]: the track width (``full``) or half of it (``half``)."""
    track = ctx.truth.wip.track_width
    return track if ctx.reading.track == "full" else track / 2.0


@quantity()
def rate_unit(ctx):
    """A unit rate [1/s] in the sample's units (a difference step)."""
    _, _, time_unit = ctx.truth.sample.units
    return 1.0 / time_unit


@quantity()
def speed_unit(ctx):
    """A unit speed [m/s] in the sample's units."""
    _, length_unit, time_unit = ctx.truth.sample.units
    return length_unit / time_unit


# -- coordinates ------------------------------------------------------------------------------------


@quantity()
def x(ctx):
    """X [m] of the axle midpoint."""
    return ctx.truth.sample.x


@quantity()
def y(ctx):
    """Y [m] of the axle midpoint."""
    return ctx.truth.sample.y


@quantity()
def theta(ctx):
    """Heading theta [rad]."""
    return ctx.truth.sample.theta


@quantity()
def alpha(ctx):
    """Pitch alpha [rad]."""
    return ctx.truth.sample.alpha


def _wheel_angles(sample, convention: str):
    phi_l, phi_r = sample.phi_left, sample.phi_right
    if convention == "absolute":
        phi_l, phi_r = sample.alpha + phi_l, sample.alpha + phi_r
    return phi_l, phi_r


@quantity("wheel_angles")
def phi1(ctx):
    """Left wheel angle [rad] in this reading's convention."""
    return _wheel_angles(ctx.truth.sample, ctx.reading.wheel_angles)[0]


@quantity("wheel_angles")
def phi2(ctx):
    """Right wheel angle [rad] in this reading's convention."""
    return _wheel_angles(ctx.truth.sample, ctx.reading.wheel_angles)[1]


@quantity("wheel_angles")
def phi(ctx):
    """Phi = (phi1 + phi2)/2 [rad]."""
    return 0.5 * (ctx.phi1 + ctx.phi2)


@quantity()
def group(ctx):
    """A group element per state (x_bar [m], y_bar [m], theta_bar [rad], phi_bar [rad]) (N, 4)."""
    return ctx.truth.sample.group


@quantity()
def w_free(ctx):
    """A velocity of the 5-D Case II space (alpha_dot, xi1, xi2, xi3, xi4) (N, 5), off the constraint."""
    return ctx.truth.sample.w_free


# -- rates ------------------------------------------------------------------------------------------


@quantity("wheel_angles")
def rates_matrices_pair(ctx):
    """(P, dP/dtheta) (N, 6, 6) with paper rates q_dot = P v."""
    return rates_matrices(ctx.theta, ctx.reading.wheel_angles, ctx.truth.wip.layout)


@quantity()
def _heading_rates_matrices(ctx):
    """(P, dP/dtheta) in one convention, for the rows and products that involve no wheel column."""
    return rates_matrices(ctx.theta, _ANY_WHEEL_ANGLES, ctx.truth.wip.layout)


@quantity("wheel_angles")
def P(ctx):
    """P (N, 6, 6): paper rates q_dot = P v."""
    return ctx.rates_matrices_pair[0]


@quantity("wheel_angles")
def dP(ctx):
    """dP/dtheta (N, 6, 6)."""
    return ctx.rates_matrices_pair[1]


@quantity("wheel_angles")
def P_inv(ctx):
    """P^{-1} (N, 6, 6)."""
    return rates_inverse(ctx.theta, ctx.reading.wheel_angles, ctx.truth.wip.layout)


def _apply(P, v):
    return np.matmul(P, v[..., None])[..., 0]


@quantity("wheel_angles")
def qdot(ctx):
    """Paper rates (N, 6) of the sampled state in D."""
    return _apply(ctx.P, ctx.truth.v)


@quantity()
def _heading_rates(ctx):
    return _apply(ctx._heading_rates_matrices[0], ctx.truth.v)


@quantity("wheel_angles")
def qdot_f(ctx):
    """Paper rates (N, 6) of the sample's velocity off the constraint."""
    return _apply(ctx.P, ctx.truth.sample.v_free)


@quantity()
def _heading_free_rates(ctx):
    return _apply(ctx._heading_rates_matrices[0], ctx.truth.sample.v_free)


@quantity()
def _rates_drift(ctx):
    """theta_dot dP/dtheta v (N, 6): the same for every reading (dP has no wheel-angle entries)."""
    v = ctx.truth.v
    theta_dot = v[:, V_YAW]
    return theta_dot[:, None] * _apply(ctx._heading_rates_matrices[1], v)


@quantity("torque")
def true_accelerations(ctx):
    """Pinocchio's accelerations (N, 6) under this torque reading (the projection onto D)."""
    return ctx.truth.accelerations(ctx.reading.torque)


@quantity("wheel_angles", "torque")
def qddot(ctx):
    """Paper accelerations (N, 6): d/dt (P v) = P a + theta_dot dP/dtheta v."""
    return _apply(ctx.P, ctx.true_accelerations) + ctx._rates_drift


@quantity("torque")
def _heading_accelerations(ctx):
    return _apply(ctx._heading_rates_matrices[0], ctx.true_accelerations) + ctx._rates_drift


def _column(source: str, column: int, doc: str):
    def value(ctx):
        return getattr(ctx, source)[:, column]

    value.__doc__ = doc
    return value


for _names, _source, _depends in (
    (("xdot", "ydot", "thetadot", "alphadot"), "_heading_rates", ()),
    (("xdot_f", "ydot_f", "thetadot_f", "alphadot_f"), "_heading_free_rates", ()),
    (("xddot", "yddot", "thetaddot", "alphaddot"), "_heading_accelerations", ("torque",)),
    ((None, None, None, None, "phi1dot", "phi2dot"), "qdot", ("wheel_angles",)),
    ((None, None, None, None, "phi1dot_f", "phi2dot_f"), "qdot_f", ("wheel_angles",)),
    ((None, None, None, None, "phi1ddot", "phi2ddot"), "qddot", ("wheel_angles", "torque")),
):
    for _column_index, _symbol in enumerate(_names):
        if _symbol is not None:
            _fn = _column(_source, _column_index, doc=f"{_symbol} (N,): column {_column_index} of {_source}.")
            _fn.__name__ = _symbol
            quantity(*_depends)(_fn)


@quantity("wheel_angles")
def phidot(ctx):
    """phi_dot = (phi1_dot + phi2_dot)/2 [1/s]."""
    return 0.5 * (ctx.phi1dot + ctx.phi2dot)


@quantity("wheel_angles", "torque")
def phiddot(ctx):
    """phi_ddot [1/s^2]."""
    return 0.5 * (ctx.phi1ddot + ctx.phi2ddot)


@quantity()
def xi1(ctx):
    """Body forward velocity xi_1 [m/s] (Pinocchio's planar joint)."""
    return ctx.truth.v[:, V_FORWARD]


@quantity()
def xi2(ctx):
    """Body lateral velocity xi_2 [m/s]."""
    return ctx.truth.v[:, V_LATERAL]


@quantity()
def xi3(ctx):
    """Yaw rate xi_3 [1/s]."""
    return ctx.truth.v[:, V_YAW]


@quantity("wheel_angles")
def xi4(ctx):
    """xi_4 = phi_dot [1/s]."""
    return ctx.phidot


@quantity("torque")
def tau1(ctx):
    """Left motor torque [N m] under this torque reading."""
    return ctx.truth.torques(ctx.reading.torque)[:, 0]


@quantity("torque")
def tau2(ctx):
    """Right motor torque [N m] under this torque reading."""
    return ctx.truth.torques(ctx.reading.torque)[:, 1]
