r"""The corrected Case I and Case II systems as closed-form equations of motion.

Written with numpy from the corrected entries of the errata (they work on
floats and on arrays of states alike). The tests check them against
Pinocchio's constrained dynamics; the simulator integrates the Case II
system as an independent second model, and the benchmarks use it as the
hand-written floor.

Case I (``euler_lagrange``, corrected), absolute wheel angles, nu =
(alpha_dot, phi1_dot, phi2_dot), L_c = 1/2 nu^T K nu - m_b g b cos(alpha)::

    d/dt dL_c/d alpha_dot - dL_c/d alpha = -(tau1 + tau2)
    d/dt dL_c/d phi1_dot = (r^2/d) m_b b sin(alpha) theta_dot phi2_dot + tau1
    d/dt dL_c/d phi2_dot = -(r^2/d) m_b b sin(alpha) theta_dot phi1_dot + tau2
    theta_dot = r (phi2_dot - phi1_dot) / d

Case II (eqn:5-8, corrected): state (alpha, alpha_dot, p1, p2)::

    phi_dot = (p1 - r m_b b cos(alpha) alpha_dot) / h,  theta_dot = p2 / f
    p1_dot = m_b r b sin(alpha) p2^2 / f^2 + tau1 + tau2
    p2_dot = -m_b b r sin(alpha) p2 (p1 - r m_b b cos(alpha) alpha_dot) / (f h) + d (tau2 - tau1) / (2 r)
    (c - r^2 m_b^2 b^2 cos^2/h) alpha_ddot = -r^2 m_b^2 b^2 sin(2 alpha)/(2h) alpha_dot^2
        + (h f' - r^2 m_b^2 b^2 sin(2 alpha)) / (2 h f^2) p2^2 + m_b g b sin(alpha)
        - (1 + r m_b b cos(alpha)/h) (tau1 + tau2)

with h = (m_b + 2 m_W) r^2 + 2 I_Wyy, c = m_b b^2 + I_Byy and
f(alpha) = 2 I_Wzz + I_Bzz cos^2 + m_W d^2/2 + (I_Bxx + m_b b^2) sin^2 + d^2/(2 r^2) I_Wyy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wip_pin.robot.parameters import WipParameters


@dataclass(frozen=True)
class Case2Constants:
    """The constants of the corrected Case II system for one robot (SI units)."""

    m_b: float
    b: float
    r: float
    d: float
    g: float
    h: float
    c: float
    f0: float  # f(alpha) = f0 + f_sin2 sin^2(alpha)
    f_sin2: float

    @classmethod
    def from_parameters(cls, params: WipParameters) -> Case2Constants:
        """Constants of ``params``."""
        ixx, iyy, izz = params.body_inertia
        m_b, b, r, d = params.body_mass, params.com_distance, params.wheel_radius, params.track_width
        f0 = 2 * params.wheel_inertia_diametral + izz + 0.5 * params.wheel_mass * d**2
        f0 += d**2 / (2 * r**2) * params.wheel_inertia_axial
        return cls(
            m_b=m_b,
            b=b,
            r=r,
            d=d,
            g=params.gravity,
            h=params.total_mass * r**2 + 2 * params.wheel_inertia_axial,
            c=m_b * b**2 + iyy,
            f0=f0,
            f_sin2=ixx + m_b * b**2 - izz,
        )

    def f(self, alpha):
        """The yaw inertia on D at pitch alpha [kg m^2]."""
        return self.f0 + self.f_sin2 * np.sin(alpha) ** 2

    def f_prime(self, alpha):
        """df/dalpha [kg m^2]."""
        return self.f_sin2 * np.sin(2 * alpha)


def case2_rates(k: Case2Constants, alpha, alpha_dot, p1, p2, tau1, tau2):
    """(alpha_ddot, p1_dot, p2_dot) of the corrected Case II system."""
    s, co = np.sin(alpha), np.cos(alpha)
    f = k.f(alpha)
    mrb = k.m_b * k.r * k.b
    p1_dot = mrb * s * p2**2 / f**2 + tau1 + tau2
    p2_dot = -mrb * s * p2 * (p1 - mrb * co * alpha_dot) / (f * k.h) + k.d * (tau2 - tau1) / (2 * k.r)
    coupling = mrb**2 / k.h
    inertia = k.c - coupling * co**2
    rhs = (
        -coupling * np.sin(2 * alpha) / 2 * alpha_dot**2
        + (k.h * k.f_prime(alpha) - mrb**2 * np.sin(2 * alpha)) / (2 * k.h * f**2) * p2**2
        + k.m_b * k.g * k.b * s
        - (1 + mrb * co / k.h) * (tau1 + tau2)
    )
    return rhs / inertia, p1_dot, p2_dot


def case2_velocities(k: Case2Constants, alpha, alpha_dot, p1, p2):
    """(forward speed v = r phi_dot [m/s], yaw rate [rad/s], phi_dot [rad/s]) from eqn:5 (corrected)."""
    phi_dot = (p1 - k.m_b * k.r * k.b * np.cos(alpha) * alpha_dot) / k.h
    return k.r * phi_dot, p2 / k.f(alpha), phi_dot


def case2_momenta(k: Case2Constants, alpha, alpha_dot, forward_velocity, yaw_rate):
    """(p1, p2) from the body velocity (momentum_1, momentum_2 corrected)."""
    phi_dot = forward_velocity / k.r
    return k.h * phi_dot + k.m_b * k.r * k.b * np.cos(alpha) * alpha_dot, k.f(alpha) * yaw_rate


def case1_accelerations(params: WipParameters, alpha, alpha_dot, phi1_dot, phi2_dot, tau1, tau2):
    """(alpha_ddot, phi1_ddot, phi2_ddot) of the corrected Case I system (absolute wheel angles).

    K(alpha) from the corrected a_1, a_2, a_3, c (L_c); its derivative in closed form.
    """
    ixx, iyy, izz = params.body_inertia
    m_b, b, r, d, g = params.body_mass, params.com_distance, params.wheel_radius, params.track_width, params.gravity
    m = params.total_mass
    s, co = np.sin(alpha), np.cos(alpha)
    yaw_inertia = 2 * params.wheel_inertia_diametral + izz * co**2 + 0.5 * params.wheel_mass * d**2
    yaw_inertia = yaw_inertia + (ixx + m_b * b**2) * s**2
    d_yaw_inertia = (ixx + m_b * b**2 - izz) * np.sin(2 * alpha)
    k = r**2 / d**2
    a1 = 0.25 * m * r**2 + k * yaw_inertia + params.wheel_inertia_axial
    a3 = 0.25 * m * r**2 - k * yaw_inertia
    a2 = m_b * b * r * co
    c = m_b * b**2 + iyy
    da1, da3, da2 = k * d_yaw_inertia, -k * d_yaw_inertia, -m_b * b * r * s
    nu = np.array([alpha_dot, phi1_dot, phi2_dot], dtype=float)
    K = np.array([[c, a2 / 2, a2 / 2], [a2 / 2, a1, a3], [a2 / 2, a3, a1]], dtype=float)
    dK = np.array([[0.0, da2 / 2, da2 / 2], [da2 / 2, da1, da3], [da2 / 2, da3, da1]], dtype=float)
    theta_dot = r * (phi2_dot - phi1_dot) / d
    coupling = r**2 / d * m_b * b * s * theta_dot
    rhs = (
        np.array(
            [
                -(tau1 + tau2) + 0.5 * nu @ dK @ nu - m_b * b * g * s * -1.0,
                coupling * phi2_dot + tau1,
                -coupling * phi1_dot + tau2,
            ]
        )
        - dK @ nu * alpha_dot
    )
    return tuple(np.linalg.solve(K, rhs))
