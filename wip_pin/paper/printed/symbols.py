r"""The paper's named expressions, as printed and as corrected.

Each function takes a context (the paper's symbols by name; see
:mod:`wip_pin.paper.truth.context`) and is written with numpy functions only,
so it accepts the complex step of :mod:`wip_pin.paper.printed.calculus`. Symbol readings: the paper writes I_Bz for
I_Bzz, I_B for I_Byy, m_B for m_b and m_w for m_W; they are read so.
"""

from __future__ import annotations

import numpy as np

from wip_pin.paper.printed.calculus import d_dcoordinate
from wip_pin.paper.printed.entry import shared_expression

cos, sin = np.cos, np.sin


@shared_expression()
def cos_alpha(c):
    """cos(alpha) (the formulas take it thousands of times: once per batch of states)."""
    return cos(c.alpha)


@shared_expression()
def sin_alpha(c):
    """sin(alpha)."""
    return sin(c.alpha)


@shared_expression()
def cos_theta(c):
    """cos(theta)."""
    return cos(c.theta)


@shared_expression()
def sin_theta(c):
    """sin(theta)."""
    return sin(c.theta)


def m_total(c):
    """m_b + 2 m_W [kg]."""
    return c.m_b + 2.0 * c.m_W


# -- yaw inertia, Case I coefficients ------------------------------------------


@shared_expression("track")
def I_theta(c, corrected: bool = False):
    r"""Yaw inertia of the whole robot at pitch alpha, I_theta [kg m^2].

    Printed: 2 I_Wzz + I_Bz cos^2 + 2 m_W d^2 + (I_Bxx + m_B b^2) sin^2.
    Corrected: the wheels' masses sit at d/2 from the yaw axis: m_W d^2 / 2.
    """
    wheel_masses = 0.5 * c.m_W * c.d**2 if corrected else 2.0 * c.m_W * c.d**2
    return 2.0 * c.I_Wzz + c.I_Bzz * cos_alpha(c) ** 2 + wheel_masses + (c.I_Bxx + c.m_b * c.b**2) * sin_alpha(c) ** 2


@shared_expression("track")
def a1(c, corrected: bool = False):
    """a_1 [kg m^2]: printed (r^2 / (4 d^2)) I_theta; corrected (r^2 / d^2) I_theta."""
    yaw = c.r**2 / c.d**2 if corrected else c.r**2 / (4.0 * c.d**2)
    return 0.25 * m_total(c) * c.r**2 + yaw * I_theta(c, corrected) + c.I_Wyy


@shared_expression()
def a2(c, corrected: bool = False):
    """a_2 [kg m^2]: printed (m_b + 2 m_W) r^2 + m_b b cos(alpha); corrected m_b b r cos(alpha)."""
    if corrected:
        return c.m_b * c.b * c.r * cos_alpha(c)
    return m_total(c) * c.r**2 + c.m_b * c.b * cos_alpha(c)


@shared_expression("track")
def a3(c, corrected: bool = False):
    """a_3 [kg m^2]: printed with r^2 / (4 d^2), corrected with r^2 / d^2."""
    yaw = c.r**2 / c.d**2 if corrected else c.r**2 / (4.0 * c.d**2)
    return 0.25 * m_total(c) * c.r**2 - yaw * I_theta(c, corrected)


def c_pitch(c, corrected: bool = False):
    """C = m_b b^2 + I_Byy [kg m^2] (as printed; correct)."""
    return c.m_b * c.b**2 + c.I_Byy


# -- Case II ---------------------------------------------------------------------


@shared_expression()
def h_forward(c, corrected: bool = False):
    """H = (m_b + 2 m_w) r^2 + 2 I_Wyy [kg m^2] (as printed; correct)."""
    return m_total(c) * c.r**2 + 2.0 * c.I_Wyy


@shared_expression("track")
def f_yaw(c, corrected: bool = False):
    """f(alpha) = I_theta(alpha) + d^2/(2 r^2) I_Wyy [kg m^2] (I_theta printed or corrected)."""
    return I_theta(c, corrected) + c.d**2 / (2.0 * c.r**2) * c.I_Wyy


@shared_expression("track")
def f_yaw_prime(c, corrected: bool = False):
    """f'(alpha) = d f / d alpha [kg m^2], exact (complex step of :func:`f_yaw`)."""
    return d_dcoordinate(lambda x: f_yaw(x, corrected), c, "alpha")


@shared_expression()
def reduced_pitch_inertia(c, corrected: bool = False):
    """m_b b^2 + I_B - m_b^2 b^2 cos^2 / h (printed) or with r^2 (corrected) [kg m^2]."""
    rr = c.r**2 if corrected else 1.0
    return c_pitch(c) - rr * c.m_b**2 * c.b**2 * cos_alpha(c) ** 2 / h_forward(c)


def u1(c, corrected: bool = False):
    """u_1: printed r (tau1 + tau2) / 2 [N m^2]; corrected tau1 + tau2 [N m]."""
    if corrected:
        return c.tau1 + c.tau2
    return c.r * (c.tau1 + c.tau2) / 2.0


def u2(c, corrected: bool = False):
    """u_2: printed r (tau2 - tau1) / d [N m]; corrected d (tau2 - tau1) / (2 r) [N m]."""
    if corrected:
        return c.d * (c.tau2 - c.tau1) / (2.0 * c.r)
    return c.r * (c.tau2 - c.tau1) / c.d


# -- Lagrangians -----------------------------------------------------------------


def lagrangian(c, xd, yd, thd, ald, p1d, p2d, corrected: bool = False):
    """The Lagrangian (lagrangian) at the rates given, minus its upright rest value [J]."""
    m = m_total(c)
    mbb = c.m_b * c.b
    return (
        0.5 * m * xd**2
        + 0.5 * m * yd**2
        + 0.5 * I_theta(c, corrected) * thd**2
        + 0.5 * (c.m_b * c.b**2 + c.I_Byy) * ald**2
        + 0.5 * c.I_Wyy * (p1d**2 + p2d**2)
        - mbb * sin_alpha(c) * sin_theta(c) * xd * thd
        + mbb * cos_alpha(c) * cos_theta(c) * ald * xd
        + mbb * sin_alpha(c) * cos_theta(c) * thd * yd
        + mbb * cos_alpha(c) * sin_theta(c) * ald * yd
        - mbb * c.g * (cos_alpha(c) - 1.0)
    )


def constrained_lagrangian_case1(c, ald, p1d, p2d, corrected: bool = False):
    """L_c(alpha, alpha_dot, phi1_dot, phi2_dot) with a_1..a_3, c, minus its rest value [J]."""
    return (
        0.5 * a1(c, corrected) * p1d**2
        + 0.5 * a1(c, corrected) * p2d**2
        + 0.5 * c_pitch(c) * ald**2
        + 0.5 * a2(c, corrected) * ald * (p1d + p2d)
        + a3(c, corrected) * p1d * p2d
        - c.m_b * c.b * c.g * (cos_alpha(c) - 1.0)
    )


def reduced_lagrangian(c, ald, x1, x2, x3, x4, corrected: bool = False):
    r"""l(alpha, alpha_dot, xi) of Theorem 2's proof, minus its rest value [J].

    Printed with - m_b b sin(alpha) theta_dot xi_2 (theta_dot = xi_3); the
    Lagrangian (lagrangian2) has + m_b b sin(alpha) theta_dot xi_2.
    """
    m = m_total(c)
    sign = 1.0 if corrected else -1.0
    return (
        0.5 * m * x1**2
        + sign * c.m_b * c.b * sin_alpha(c) * x3 * x2
        + c.m_b * c.b * cos_alpha(c) * ald * x1
        + 0.5 * m * x2**2
        + 0.5 * f_yaw(c, corrected) * x3**2
        + 0.5 * c_pitch(c) * ald**2
        + 0.5 * (2.0 * c.I_Wyy) * x4**2
        - c.m_b * c.g * c.b * (cos_alpha(c) - 1.0)
    )


def constrained_reduced_lagrangian(c, ald, x3, x4, corrected: bool = False):
    """l_c(alpha, alpha_dot, xi) of Theorem 2, minus its rest value [J]."""
    return (
        0.5 * h_forward(c) * x4**2
        + c.r * c.m_b * c.b * cos_alpha(c) * ald * x4
        + 0.5 * f_yaw(c, corrected) * x3**2
        + 0.5 * c_pitch(c) * ald**2
        - c.m_b * c.g * c.b * (cos_alpha(c) - 1.0)
    )


def connection_local_form(c, corrected: bool = False):
    r"""Acal(alpha) components on (e1, e2, e3, e4) (coefficients of d alpha).

    Printed: r (m_b b / h) cos e1 + (m_b b / h) cos e4 [m, 1]; corrected
    r^2 m_b b cos / h and r m_b b cos / h.
    """
    k = c.m_b * c.b * cos_alpha(c) / h_forward(c)
    rr = c.r if corrected else 1.0
    zero = 0.0 * k
    return (c.r * rr * k, zero, zero, rr * k)


def connection_gamma(c, corrected: bool = False):
    """Gamma(alpha) (4 x 2 entries as nested tuples): (r/h) e1 + (1/f) e3 + (1/h) e4."""
    h = h_forward(c)
    f = f_yaw(c, corrected)
    zero = 0.0 * f
    return ((c.r / h + zero, zero), (zero, zero), (zero, 1.0 / f), (1.0 / h + zero, zero))
