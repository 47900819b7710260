r"""Entries of section 3, Case II: Lagrangian, nonholonomic momenta and their equations."""

from __future__ import annotations

import numpy as np

from wip_pin.paper.printed import symbols as sym
from wip_pin.paper.printed.entry import entry, true
from wip_pin.paper.printed.symbols import cos_alpha, cos_theta, sin_alpha, sin_theta

cos, sin = np.cos, np.sin
C2 = "3 Case II: SE(2) x S^1"

_POTENTIAL_NOTE = "Lagrangians are compared up to their additive constant (both sides minus their rest value)."
_F_DIAGNOSIS = (
    "f(alpha) mixes conventions: its I_theta reads d as half-track (2 m_W d^2) while d^2/(2 r^2) I_Wyy reads d as "
    "the full track, so no single reading of d makes it right"
)
F_CORRECTED = (
    r"f(\alpha) = I_{\theta}(\alpha) + \frac{d^{2}}{2r^{2}} I_{W_{yy}},\ I_\theta \text{ with } \frac{1}{2} m_W d^2"
)


def free_five(c):
    """The Case II free velocity as (alpha_dot, xi1..xi4) and as 5-D paper rates."""
    w = c.w_free
    ald, x1, x2, x3, x4 = w.T
    xd = cos_theta(c) * x1 - sin_theta(c) * x2
    yd = sin_theta(c) * x1 + cos_theta(c) * x2
    return w, (xd, yd, x3, ald, x4)


def lagrangian2(c, xd, yd, thd, ald, phd, corrected=False):
    """lagrangian2 at the given Case II rates, minus its rest value [J]."""
    m = sym.m_total(c)
    mbb = c.m_b * c.b
    return (
        0.5 * m * (xd**2 + yd**2)
        + 0.5 * sym.f_yaw(c, corrected) * thd**2
        + 0.5 * (c.m_b * c.b**2 + c.I_Byy) * ald**2
        + 0.5 * c.I_Wyy * 2.0 * phd**2
        + mbb * sin_alpha(c) * thd * (-sin_theta(c) * xd + cos_theta(c) * yd)
        + mbb * cos_alpha(c) * ald * (cos_theta(c) * xd + sin_theta(c) * yd)
        - mbb * c.g * (cos_alpha(c) - 1.0)
    )


_L2_LATEX = (
    r"L(q,\dot{q}) = \frac{1}{2}(m_{b} + 2m_{W})(\dot{x}^{2} + \dot{y}^{2}) + \frac{1}{2}\left( I_{\theta}(\alpha) + "
    r"\frac{d^{2}}{2r^2}I_{Wyy} \right) \dot{\theta}^{2} + \frac{1}{2}(m_{b}b^{2} + I_{Byy}) \dot{\alpha}^{2} + "
    r"\frac{1}{2} I_{Wyy}2 \dot{\phi}^{2} + m_{b}b \sin \alpha \dot{\theta} (-\sin \theta \dot{x} + \cos \theta"
    r" \dot{y} )"
    r" + m_{b}b \cos \alpha \dot{\alpha} ( \cos \theta \dot{x} + \sin \theta \dot{y}) - m_{b}b g \cos \alpha"
)


@entry(
    "lagrangian2",
    depends_on=("track", "wheel_angles"),
    section=C2,
    label="lagrangian2",
    title="the Lagrangian on the Case II space (x, y, theta, alpha, phi)",
    printed=_L2_LATEX,
    corrected=_L2_LATEX + r",\ " + F_CORRECTED,
    dims="kg m^2 s^-2",
    diagnosis=_F_DIAGNOSIS,
    notes=_POTENTIAL_NOTE + " The 5-D space holds the wheel-angle difference to the yaw (holonomic part of D). "
    "Evaluated at velocities off the constraint.",
)
def _lagrangian2(c, corrected):
    _, rates = free_five(c)
    return [lagrangian2(c, *rates, corrected=corrected), true(-c.true_lagrangian_free_five)]


@entry(
    "L_c.case2",
    depends_on=("track", "wheel_angles"),
    section=C2,
    title="constrained Lagrangian, Case II",
    printed=r"L_{c} = (m_{b} + 2m_{W})r^{2} \dot{\phi}^{2} + rm_{b}b \cos \alpha \dot{\phi} \dot{\alpha} +"
    r" \frac{1}{2} \left("
    r" I_{\theta} + \frac{d^{2}}{2r^{2}} I_{Wyy} \right) \dot{\theta}^{2} + \frac{1}{2} (m_{b}b^{2} + I_{B} )"
    r" \dot{\alpha} "
    r"+ \frac{1}{2} 2I_{Wyy} \dot{\phi}^{2}",
    corrected=r"L_{c} = \frac{1}{2}(m_{b} + 2m_{W})r^{2} \dot{\phi}^{2} + rm_{b}b \cos \alpha \dot{\phi}"
    r" \dot{\alpha} + "
    r"\frac{1}{2} f(\alpha) \dot{\theta}^{2} + \frac{1}{2} (m_{b}b^{2} + I_{B} ) \dot{\alpha}^{2} + \frac{1}{2}"
    r" 2I_{Wyy} "
    r"\dot{\phi}^{2} - m_b b g \cos\alpha",
    dims="kg m^2 s^-2",
    diagnosis="missing 1/2 on (m_b + 2 m_W) r^2 phi_dot^2, alpha_dot for alpha_dot^2 (units differ), no potential "
    "term, and f(alpha) as in f_alpha",
    notes="Compared with the true L on D (with its potential), both minus their rest value; the corrected form "
    "uses the corrected f.",
)
def _lc_case2(c, corrected):
    f = sym.f_yaw(c, corrected)
    if corrected:
        printed = (
            0.5 * sym.m_total(c) * c.r**2 * c.phidot**2
            + c.r * c.m_b * c.b * cos_alpha(c) * c.phidot * c.alphadot
            + 0.5 * f * c.thetadot**2
            + 0.5 * (c.m_b * c.b**2 + c.I_Byy) * c.alphadot**2
            + 0.5 * 2.0 * c.I_Wyy * c.phidot**2
            - c.m_b * c.b * c.g * (cos_alpha(c) - 1.0)
        )
    else:
        printed = (
            sym.m_total(c) * c.r**2 * c.phidot**2
            + c.r * c.m_b * c.b * cos_alpha(c) * c.phidot * c.alphadot
            + 0.5 * f * c.thetadot**2
            + 0.5 * (c.m_b * c.b**2 + c.I_Byy) * c.alphadot
            + 0.5 * 2.0 * c.I_Wyy * c.phidot**2
        )
    return [printed, true(-c.true_lagrangian)]


# -- dL/dq_dot and the momenta ---------------------------------------------------------------------


def _dL_dqdot_printed(c, xd, yd, thd, ald, phd, corrected):
    """The five components of dL/dq_dot printed inside momentum_1 and momentum_2."""
    m = sym.m_total(c)
    mbb = c.m_b * c.b
    return (
        m * xd - mbb * sin_alpha(c) * sin_theta(c) * thd + mbb * cos_alpha(c) * cos_theta(c) * ald,
        m * yd + mbb * sin_alpha(c) * cos_theta(c) * thd + mbb * cos_alpha(c) * sin_theta(c) * ald,
        sym.f_yaw(c, corrected) * thd + mbb * sin_alpha(c) * (-sin_theta(c) * xd + cos_theta(c) * yd),
        (c.m_b * c.b**2 + c.I_Byy) * ald + mbb * cos_alpha(c) * (cos_theta(c) * xd + sin_theta(c) * yd),
        2.0 * c.I_Wyy * phd,
    )


@entry(
    "momentum_1.covector",
    depends_on=("track", "wheel_angles"),
    section=C2,
    label="momentum_1",
    title="dL/dq_dot as printed in momentum_1 and momentum_2",
    printed=r"\frac{\partial L}{\partial \dot{q}} = \left( (m_{b}+2m_{W}) \dot{x} - m_{b}b \sin \alpha \sin \theta"
    r" \dot{\theta} "
    r"+ m_{b}b \cos \alpha \cos \theta \dot{\alpha}, \ldots, (I_{\theta} + \frac{d^{2}}{2r^{2}} I_{Wyy})\dot{\theta} + "
    r"m_{b}b \sin \alpha (- \sin \theta \dot{x} + \cos \theta \dot{y}), \ldots, 2 I_{Wyy} \dot{\phi} \right)",
    corrected=r"\text{the same with } f(\alpha) \text{ corrected}",
    dims={"x": "kg m s^-1", "y": "kg m s^-1", "theta": "kg m^2 s^-1", "alpha": "kg m^2 s^-1", "phi": "kg m^2 s^-1"},
    diagnosis="only the theta component is wrong, through f(alpha)",
    notes="Evaluated at velocities off the constraint, against Pinocchio's M on the 5-D Case II space.",
)
def _covector(c, corrected):
    _, rates = free_five(c)
    printed = _dL_dqdot_printed(c, *rates, corrected)
    actual = c.true_dL_dqdot_free_five  # shared by the readings with one wheel-angle convention
    return {q: [printed[k], true(-actual[k])] for k, q in enumerate(("x", "y", "theta", "alpha", "phi"))}


@entry(
    "momentum_1",
    depends_on=("wheel_angles",),
    section=C2,
    label="momentum_1",
    title="forward nonholonomic momentum p1",
    printed=r"p_{1} = \left[ (m_{b} + 2m_{W})r^{2} + 2I_{Wyy} \right] \dot{\phi} + rm_{b}b \cos \alpha \dot{\alpha}",
    dims="kg m^2 s^-1",
    diagnosis="holds with absolute wheel angles",
)
def _momentum_1(c, corrected):
    return [sym.h_forward(c) * c.phidot + c.r * c.m_b * c.b * cos_alpha(c) * c.alphadot, true(-c.true_p[:, 0])]


@entry(
    "momentum_2",
    depends_on=("track",),
    section=C2,
    label="momentum_2",
    title="yaw nonholonomic momentum p2",
    printed=r"p_{2} = \left[ I_{\theta}(\alpha) + \frac{d^{2}}{2r^{2}}I_{W_{yy}} \right] \dot{\theta}",
    corrected=r"p_{2} = f(\alpha) \dot{\theta},\ " + F_CORRECTED,
    dims="kg m^2 s^-1",
    diagnosis=_F_DIAGNOSIS,
)
def _momentum_2(c, corrected):
    return [sym.f_yaw(c, corrected) * c.thetadot, true(-c.true_p[:, 1])]


@entry(
    "h",
    depends_on=("wheel_angles",),
    section=C2,
    title="h, the forward inertia",
    printed=r"h = \left( (m_{b} + 2 m_{w})r^{2} + 2I_{W_{yy}} \right)",
    dims="kg m^2",
    diagnosis="holds",
    notes="Truth: p1 = h phi_dot + ... : the (phi, phi) entry of the metric restricted to D (case2 basis).",
)
def _h(c, corrected):
    K, _, _ = c.true_case2_metric
    return [sym.h_forward(c), true(-K[:, 1, 1])]


@entry(
    "f_alpha",
    depends_on=("track", "wheel_angles"),
    section=C2,
    title="f(alpha), the yaw inertia on D",
    printed=r"f(\alpha) = \left( I_{\theta}(\alpha) + \frac{d^{2}}{2r^{2}} I_{W_{yy}} \right)",
    corrected=F_CORRECTED,
    dims="kg m^2",
    diagnosis=_F_DIAGNOSIS,
    notes="Truth: the (theta, theta) entry of the metric restricted to D (case2 basis).",
)
def _f(c, corrected):
    K, _, _ = c.true_case2_metric
    return [sym.f_yaw(c, corrected), true(-K[:, 2, 2])]


# -- momentum equations ----------------------------------------------------------------------------

_ZERO_TORQUE = "holds with zero torque (the printed form has no input)"


@entry(
    "p1_rate.expression",
    depends_on=("torque",),
    section=C2,
    title="d p1/dt = <dL/dq_dot, [d xi_1/dt]_Q>, expanded",
    printed=r"\frac{d}{dt} p_{1} = - \left( (m_{b} + 2m_{W})\dot{x} - m_{b}b \sin \alpha \dot{\theta}\sin \theta +"
    r" m_{b}b "
    r"\cos \alpha \dot{\alpha} \cos \theta \right)r \sin \theta \dot{\theta} + \left( (m_{b} + 2m_{W}) \dot{y} +"
    r" m_{b}b "
    r"\sin \alpha \dot{\theta} \cos \theta + m_{b}b \cos \alpha \dot{\alpha} \sin \theta \right)r \cos \theta"
    r" \dot{\theta}",
    dims="kg m^2 s^-2",
    diagnosis=_ZERO_TORQUE,
    notes="Truth: p1_dot along the motion, from Pinocchio's M, dM/dalpha and the accelerations.",
)
def _p1_rate_expression(c, corrected):
    m = sym.m_total(c)
    mbb = c.m_b * c.b
    first = m * c.xdot - mbb * sin_alpha(c) * c.thetadot * sin_theta(c) + mbb * cos_alpha(c) * c.alphadot * cos_theta(c)
    second = (
        m * c.ydot + mbb * sin_alpha(c) * c.thetadot * cos_theta(c) + mbb * cos_alpha(c) * c.alphadot * sin_theta(c)
    )
    return [
        -first * c.r * sin_theta(c) * c.thetadot,
        second * c.r * cos_theta(c) * c.thetadot,
        true(-c.true_pdot[:, 0]),
    ]


@entry(
    "p1_rate",
    depends_on=("torque",),
    section=C2,
    title="d p1/dt = m_b r b sin(alpha) theta_dot^2",
    printed=r"\frac{d}{dt} p_{1}(\xi^{q}_{1}) = m_{b} r b \sin \alpha \dot{\theta}^{2}",
    extended=r"\frac{d}{dt} p_{1}(\xi^{q}_{1}) = m_{b} r b \sin \alpha \dot{\theta}^{2} + \tau_{1} + \tau_{2}",
    dims="kg m^2 s^-2",
    diagnosis=_ZERO_TORQUE,
)
def _p1_rate(c, corrected):
    terms = [c.m_b * c.r * c.b * sin_alpha(c) * c.thetadot**2, true(-c.true_pdot[:, 0])]
    return terms + [sym.u1(c, True)] if corrected else terms


@entry(
    "p2_rate.expression",
    depends_on=("torque",),
    section=C2,
    title="d p2/dt = <dL/dq_dot, [d xi_2/dt]_Q>, expanded",
    printed=r"\frac{d}{dt} p_{2} = \left((m_{b} + 2m_{W})\dot{x} - m_{b}b \sin \alpha \dot{\theta}\sin \theta + m_{b}b "
    r"\cos \alpha \dot{\alpha} \cos \theta \right) \dot{y} - \left( (m_{b} + 2m_{W}) \dot{y} + m_{b}b \sin \alpha "
    r"\dot{\theta} \cos \theta + m_{b}b \cos \alpha \dot{\alpha} \sin \theta \right) \dot{x}",
    dims="kg m^2 s^-2",
    diagnosis=_ZERO_TORQUE,
)
def _p2_rate_expression(c, corrected):
    m = sym.m_total(c)
    mbb = c.m_b * c.b
    first = m * c.xdot - mbb * sin_alpha(c) * c.thetadot * sin_theta(c) + mbb * cos_alpha(c) * c.alphadot * cos_theta(c)
    second = (
        m * c.ydot + mbb * sin_alpha(c) * c.thetadot * cos_theta(c) + mbb * cos_alpha(c) * c.alphadot * sin_theta(c)
    )
    return [first * c.ydot, -second * c.xdot, true(-c.true_pdot[:, 1])]


@entry(
    "p2_rate",
    depends_on=("track", "wheel_angles", "torque"),
    section=C2,
    title="d p2/dt = -m_b b r sin(alpha) phi_dot theta_dot",
    printed=r"\frac{d}{dt} p_{2}(\xi^{q}_{2}) = - m_{b} b r \sin \alpha \dot{\phi} \dot{\theta}",
    extended=r"\frac{d}{dt} p_{2}(\xi^{q}_{2}) = - m_{b} b r \sin \alpha \dot{\phi} \dot{\theta} + "
    r"\frac{d(\tau_{2} - \tau_{1})}{2r}",
    dims="kg m^2 s^-2",
    diagnosis=_ZERO_TORQUE,
)
def _p2_rate(c, corrected):
    terms = [-c.m_b * c.b * c.r * sin_alpha(c) * c.phidot * c.thetadot, true(-c.true_pdot[:, 1])]
    return terms + [sym.u2(c, True)] if corrected else terms


def _p(c):
    return c.true_p[:, 0], c.true_p[:, 1]


def forward_momentum_terms(c, corrected):
    """p1_dot - m_b r b sin(alpha) p2^2 / f^2, as terms (momentum_dyn1, eqn:6)."""
    _, p2 = _p(c)
    return [true(c.true_pdot[:, 0]), -c.m_b * c.r * c.b * sin_alpha(c) / sym.f_yaw(c, corrected) ** 2 * p2**2]


def yaw_momentum_terms(c, corrected):
    """p2_dot + (m_b b r sin(alpha) p2 / (f h)) [bracket], as terms (momentum_dyn2, eqn:7).

    Printed bracket: m_b b cos(alpha) alpha_dot + p1; corrected: p1 - r m_b b cos(alpha) alpha_dot.
    """
    p1, p2 = _p(c)
    k = c.m_b * c.b * c.r * sin_alpha(c) * p2 / (sym.f_yaw(c, corrected) * sym.h_forward(c))
    if corrected:
        bracket = [p1, -c.r * c.m_b * c.b * cos_alpha(c) * c.alphadot]
    else:
        bracket = [c.m_b * c.b * cos_alpha(c) * c.alphadot, p1]
    return [true(c.true_pdot[:, 1])] + [k * t for t in bracket]


@entry(
    "momentum_dyn1",
    depends_on=("track", "torque"),
    section=C2,
    label="momentum_dyn1",
    title="p1 dynamics in the momenta",
    printed=r"\dot{p}_{1} = \frac{m_{b} r b \sin \alpha}{ [f(\alpha)]^{2}} p_{2}^{2}",
    corrected=r"\dot{p}_{1} = \frac{m_{b} r b \sin \alpha}{ [f(\alpha)]^{2}} p_{2}^{2} + \tau_1 + \tau_2,\ "
    + F_CORRECTED,
    corrected_inputs=True,
    dims="kg m^2 s^-2",
    diagnosis="right form; fails through f(alpha) (" + _F_DIAGNOSIS + ")",
    notes="p1, p2 are the state's momenta from Pinocchio.",
)
def _momentum_dyn1(c, corrected):
    terms = forward_momentum_terms(c, corrected)
    return terms + [-sym.u1(c, True)] if corrected else terms


@entry(
    "momentum_dyn2",
    depends_on=("track", "torque"),
    section=C2,
    label="momentum_dyn2",
    title="p2 dynamics in the momenta",
    printed=r"\dot{p}_{2} = - \frac{m_{b} b r \sin \alpha p_{2}}{ f(\alpha) h } \left[ m_{b} b \cos \alpha"
    r" \dot{\alpha} + "
    r"p_{1} \right]",
    corrected=r"\dot{p}_{2} = - \frac{m_{b} b r \sin \alpha p_{2}}{ f(\alpha) h } \left[ p_{1} - r m_{b} b \cos \alpha "
    r"\dot{\alpha} \right] + \frac{d(\tau_2 - \tau_1)}{2r},\ " + F_CORRECTED,
    corrected_inputs=True,
    dims="kg m^2 s^-2",
    diagnosis="eliminating phi_dot = (p1 - r m_b b cos(alpha) alpha_dot)/h: the alpha_dot term has the wrong sign "
    "and lacks r (units differ), and f(alpha) as in f_alpha",
    term_labels={"": ("(m_b b r sin α p₂ / (f h)) m_b b cos α α̇", "(m_b b r sin α p₂ / (f h)) p₁")},
)
def _momentum_dyn2(c, corrected):
    terms = yaw_momentum_terms(c, corrected)
    return terms + [-sym.u2(c, True)] if corrected else terms
