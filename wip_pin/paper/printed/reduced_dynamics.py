r"""Entries of section 3, Case II reduced dynamics: Theorem 1, the shape equation and the inputs.

The momentum equations with rho_pp, sigma, the shape (pitch) dynamics (shape_dynamics_eqn, eqn:8),
the reduced Lagrangians in Omega and p, eqn:3 and its ingredients, eqn:6-7 and the inputs u1, u2.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from wip_pin.paper.printed import symbols as sym
from wip_pin.paper.printed.calculus import d_dcoordinate
from wip_pin.paper.printed.entry import entry, true
from wip_pin.paper.printed.momentum import F_CORRECTED, forward_momentum_terms, free_five, yaw_momentum_terms
from wip_pin.paper.printed.reduced_connection import POTENTIAL_NOTE, R2
from wip_pin.paper.printed.symbols import cos_alpha, sin_alpha

cos, sin = np.cos, np.sin

# -- Theorem 1 -----------------------------------------------------------------------------------


@entry(
    "theorem1.p1",
    depends_on=("track", "torque"),
    section=R2,
    label="thm1",
    title="p1 momentum equation with rho_pp",
    printed=r"\dot{p}_{1} = p_{2} \rho_{pp}(\alpha) p_{2},\ \rho_{pp}= (m_{b}rb \sin \alpha)/f^{2}(\alpha)",
    corrected=r"\dot{p}_{1} = p_{2} \rho_{pp}(\alpha) p_{2} + u_1,\ \rho_{pp}= (m_{b}rb \sin \alpha)/f^{2}(\alpha),\ "
    r"u_1 = \tau_1 + \tau_2,\ " + F_CORRECTED,
    corrected_inputs=True,
    dims="kg m^2 s^-2",
    diagnosis="right form; fails through f(alpha)",
)
def _theorem1_p1(c, corrected):
    p2 = c.true_p[:, 1]
    rho = c.m_b * c.r * c.b * sin_alpha(c) / sym.f_yaw(c, corrected) ** 2
    terms = [true(c.true_pdot[:, 0]), -p2 * rho * p2]
    return terms + [-sym.u1(c, True)] if corrected else terms


@entry(
    "theorem1.sigma",
    depends_on=("track", "torque"),
    section=R2,
    label="thm1",
    title="p2 momentum equation with sigma_alphadot_p, sigma_pp",
    printed=r"\dot{p}_{1} = \sigma_{\dot{\alpha}p}(\alpha) \dot{\alpha}p_{2} + \sigma_{pp}p_{1}p_{2},\ "
    r"\sigma_{\dot{\alpha}p} = (m_{b}^{2}b^{2}r \sin 2 \alpha )/2f(\alpha)h,\ (m_{b}br \sin \alpha )/2f(\alpha)h",
    corrected_inputs=True,
    corrected=r"\dot{p}_{2} = \sigma_{\dot{\alpha}p}(\alpha) \dot{\alpha}p_{2} + \sigma_{pp}p_{1}p_{2} + u_2,\ "
    r"\sigma_{\dot{\alpha}p} = \frac{m_{b}^{2}b^{2}r^{2} \sin 2 \alpha}{2f(\alpha)h},\ \sigma_{pp} = -\frac{m_{b}br "
    r"\sin \alpha}{f(\alpha)h},\ u_2 = \frac{d(\tau_2 - \tau_1)}{2r}",
    dims="kg m^2 s^-2",
    diagnosis="left side printed as p1_dot (meant p2_dot); sigma_alphadot_p lacks an r (units differ); sigma_pp "
    "(unnamed in print) has the wrong sign and a spurious 1/2; f(alpha) as in f_alpha",
    notes="Literal reading: the left side is p1_dot as printed; the unnamed last coefficient is sigma_pp.",
    term_labels={"": ("−σ_α̇p α̇ p₂", "−σ_pp p₁ p₂")},
)
def _theorem1_sigma(c, corrected):
    p1, p2 = c.true_p[:, 0], c.true_p[:, 1]
    f, h = sym.f_yaw(c, corrected), sym.h_forward(c)
    if corrected:
        sigma_ap = c.m_b**2 * c.b**2 * c.r**2 * sin(2 * c.alpha) / (2 * f * h)
        sigma_pp = -c.m_b * c.b * c.r * sin_alpha(c) / (f * h)
        lhs = c.true_pdot[:, 1]
    else:
        sigma_ap = c.m_b**2 * c.b**2 * c.r * sin(2 * c.alpha) / (2 * f * h)
        sigma_pp = c.m_b * c.b * c.r * sin_alpha(c) / (2 * f * h)
        lhs = c.true_pdot[:, 0]
    terms = [true(lhs), -sigma_ap * c.alphadot * p2, -sigma_pp * p1 * p2]
    return terms + [-sym.u2(c, True)] if corrected else terms


def _shape_terms(c, corrected):
    f, h = sym.f_yaw(c, corrected), sym.h_forward(c)
    f_prime = sym.f_yaw_prime(c, corrected)
    p2 = c.true_p[:, 1]
    mb, b, r = c.m_b, c.b, c.r
    inertia = sym.reduced_pitch_inertia(c, corrected)
    if corrected:
        velocity = r**2 * mb**2 * b**2 * sin(2 * c.alpha) / (2 * h) * c.alphadot**2
        yaw = 0.5 * (h * f_prime - r**2 * mb**2 * b**2 * sin(2 * c.alpha)) / (h * f**2) * p2**2
        gravity = mb * c.g * b * sin_alpha(c)
        torque = -(1.0 + r * mb * b * cos_alpha(c) / h) * (c.tau1 + c.tau2)
        return [inertia * c.alphaddot, velocity, -yaw, -gravity, -torque]
    velocity = mb * b * sin(2 * c.alpha) / (2 * h) * c.alphadot**2
    yaw = 0.5 * (mb**2 * b**2 * r * sin(2 * c.alpha) - h * f_prime) / (h * f**2) * p2**2
    gravity = -mb * c.g * b * sin_alpha(c)
    coupling = mb**2 * b**2 * cos_alpha(c) ** 2 / h  # the printed inertia's last part, kept apart for its units
    return [(inertia + coupling) * c.alphaddot, -coupling * c.alphaddot, velocity, -yaw, -gravity]


_SHAPE = (
    r"\left( m_{b}b^{2} + I_{B} - \frac{m_{b}^{2}b^{2}\cos^{2} \alpha}{h} \right) \ddot{\alpha} = - \frac{m_{b} b"
    r" \sin 2 "
    r"\alpha}{2h} \dot{\alpha}^{2} + \frac{1}{2} \frac{\left(m_{b}^{2}b^{2} r\sin 2 \alpha - h f^{\prime}(\alpha)"
    r" \right)}"
    r"{h f(\alpha)^{2}}p_{2}^{2} - m_{b}gb \sin \alpha"
)
_SHAPE_CORRECTED = (
    r"\left( m_{b}b^{2} + I_{B} - \frac{r^{2} m_{b}^{2}b^{2}\cos^{2} \alpha}{h} \right) \ddot{\alpha} = - \frac{r^{2} "
    r"m_{b}^{2} b^{2} \sin 2 \alpha}{2h} \dot{\alpha}^{2} + \frac{1}{2} \frac{\left(h f^{\prime}(\alpha) - r^{2} "
    r"m_{b}^{2}b^{2} \sin 2 \alpha \right)}{h f(\alpha)^{2}}p_{2}^{2} + m_{b}gb \sin \alpha - \left(1 + \frac{r m_b b "
    r"\cos\alpha}{h}\right)(\tau_1 + \tau_2),\ " + F_CORRECTED
)
_SHAPE_DIAGNOSIS = (
    "r^2 missing in the reduced pitch inertia and in the alpha_dot^2 term (which also lacks an m_b b: units "
    "differ), the p2^2 term has the wrong sign and r for r^2, and the gravity term has the wrong sign (in every "
    "unit system); f(alpha) as in f_alpha. The printed reduced pitch inertia adds kg m^2 to kg, so its value, its "
    "sign and whether the printed equation makes upright stable depend on the unit system (figures below)"
)
_SHAPE_NOTE = (
    "alpha, alpha_dot, alpha_ddot and p2 from Pinocchio; f'(alpha) differentiated exactly from the printed f. The "
    "corrected form adds the motors' torque, which the printed one lacks (zero at the primary reading)."
)


_SHAPE_ENTRY: dict[str, Any] = dict(
    section=R2,
    printed=_SHAPE,
    corrected=_SHAPE_CORRECTED,
    corrected_inputs=True,
    dims="kg m^2 s^-2",
    diagnosis=_SHAPE_DIAGNOSIS,
    notes=_SHAPE_NOTE,
    depends_on=("track", "torque"),
    term_labels={
        "": (
            r"(m_b b² + I_B) α̈",
            r"−(m_b² b² cos² α / h) α̈",
            r"(m_b b sin 2α / 2h) α̇²",
            r"−½ (m_b² b² r sin 2α − h f′(α)) p₂² / (h f(α)²)",
            r"m_b g b sin α",
        )
    },
)
# The same equation, printed twice: in Theorem 1 and in the summary.
entry("shape_dynamics_eqn", label="shape_dynamics_eqn", title="shape (pitch) dynamics in Theorem 1", **_SHAPE_ENTRY)(
    _shape_terms
)
entry("eqn:8", label="eqn:8", title="shape (pitch) dynamics, summary", **_SHAPE_ENTRY)(_shape_terms)


@entry(
    "theorem1.l_Omega",
    depends_on=("track", "wheel_angles"),
    section=R2,
    title="reduced Lagrangian in (alpha, alpha_dot, Omega) (proof of Theorem 1)",
    printed=r"l(\alpha, \dot{\alpha},\Omega) = \frac{1}{2}(m_{b} + 2m_{W})[\Omega_{1}^{2} + A_{1}^{2}"
    r" \dot{\alpha}^{2} - "
    r"2A_{1} \Omega_{1}\dot{\alpha} +\Omega^{2}_{2}] + \frac{1}{2} f(\alpha) \Omega^{2}_{3} + \frac{1}{2}(m_{b}b^{2} + "
    r"I_{B}) \dot{\alpha}^{2} + \frac{1}{2}I_{Wyy}2[\Omega^{2}_{4} + A_{2}^{2}\dot{\alpha}^{2} - 2A_{2}\Omega_{4}"
    r"\dot{\alpha}] + m_{b}b\sin \alpha \Omega_{3} \Omega_{2} + m_{b}b \cos \alpha \dot{\alpha} \Omega_{1} - m_{b}b"
    r" \cos "
    r"\alpha A_{1} \dot{\alpha}^{2} - m_{b}gb \cos \alpha",
    corrected=r"\text{the same, with } f(\alpha) \text{ corrected},\ " + F_CORRECTED,
    dims="kg m^2 s^-2",
    diagnosis="fails through f(alpha) only: the expansion is an identity for any A1, A2 (l at xi = (-A1 alpha_dot + "
    "Omega1, Omega2, Omega3, -A2 alpha_dot + Omega4)), with the + sign that theorem2.l lacks; the printed A1, A2 "
    "lack a factor r (claim1.A), which makes the terms mix units but not the identity fail",
    notes=POTENTIAL_NOTE + " Evaluated with A1, A2 as printed and Omega free; the truth is Pinocchio's L at that xi.",
)
def _l_omega(c, corrected):
    w, _ = free_five(c)
    ald, o1, o2, o3, o4 = w.T
    h = sym.h_forward(c)
    A1 = c.r * c.m_b * c.b * cos_alpha(c) / h  # as printed, in the printed and the corrected form
    A2 = c.m_b * c.b * cos_alpha(c) / h
    m = sym.m_total(c)
    f = sym.f_yaw(c, corrected)
    printed = (
        0.5 * m * (o1**2 + A1**2 * ald**2 - 2 * A1 * o1 * ald + o2**2)
        + 0.5 * f * o3**2
        + 0.5 * sym.c_pitch(c) * ald**2
        + 0.5 * c.I_Wyy * 2 * (o4**2 + A2**2 * ald**2 - 2 * A2 * o4 * ald)
        + c.m_b * c.b * sin_alpha(c) * o3 * o2
        + c.m_b * c.b * cos_alpha(c) * ald * o1
        - c.m_b * c.b * cos_alpha(c) * A1 * ald**2
        - c.m_b * c.g * c.b * (cos_alpha(c) - 1.0)
    )
    xi_w = np.column_stack([ald, -A1 * ald + o1, o2, o3, -A2 * ald + o4])
    return [printed, true(-c.true_lagrangian_five(xi_w))]


@entry(
    "theorem1.constraint_space",
    depends_on=("wheel_angles",),
    section=R2,
    title="the constraint space b^S",
    printed=r"\mathfrak{b}^{\mathfrak{S}} = \{ \Omega_{1} = r\Omega_{4} \quad \mbox{and} \quad \Omega_{2}=0 \}",
    dims={"Omega1": "m s^-1", "Omega2": "m s^-1"},
    diagnosis="holds for Omega = Gamma p",
    notes="Omega = Gamma p with Pinocchio's Gamma and p.",
)
def _constraint_space(c, corrected):
    omega = c.true_omega
    return {"Omega1": [true(omega[:, 0]), true(-c.r * omega[:, 3])], "Omega2": [true(omega[:, 1])]}


@entry(
    "theorem1.l_c_Omega",
    depends_on=("track", "wheel_angles"),
    section=R2,
    title="constrained reduced Lagrangian in Omega",
    printed=r"l_{c}(\alpha, \dot{\alpha}, \Omega) = \frac{1}{2}h \Omega_{4}^{2} + \frac{1}{2} f(\alpha)"
    r" \Omega^{2}_{3} + "
    r"\frac{1}{2}(m_{b}b^{2} + I_{B} - \frac{rm_{b}^{2}b^{2} \cos^{2} \alpha}{h}) \dot{\alpha}^{2} - m_{b}gb \cos"
    r" \alpha",
    corrected=r"l_{c}(\alpha, \dot{\alpha}, \Omega) = \frac{1}{2}h \Omega_{4}^{2} + \frac{1}{2} f(\alpha)"
    r" \Omega^{2}_{3} "
    r"+ \frac{1}{2}(m_{b}b^{2} + I_{B} - \frac{r^{2}m_{b}^{2}b^{2} \cos^{2} \alpha}{h}) \dot{\alpha}^{2} - m_{b}gb"
    r" \cos "
    r"\alpha,\ " + F_CORRECTED,
    dims="kg m^2 s^-2",
    diagnosis="r for r^2 in the reduced pitch inertia (units differ), and f(alpha)",
    notes=POTENTIAL_NOTE + " Omega = Gamma p from Pinocchio.",
    term_labels={
        "": ("½ h Ω₄²", "½ f(α) Ω₃²", "½ (m_b b² + I_B) α̇²", "−½ (r m_b² b² cos² α / h) α̇²", "−m_b g b cos α")
    },
)
def _lc_omega(c, corrected):
    omega = c.true_omega
    rr = c.r**2 if corrected else c.r
    coupling = rr * c.m_b**2 * c.b**2 * cos_alpha(c) ** 2 / sym.h_forward(c)
    printed = [  # term by term, for their units (the coupling part of the pitch inertia apart)
        0.5 * sym.h_forward(c) * omega[:, 3] ** 2,
        0.5 * sym.f_yaw(c, corrected) * omega[:, 2] ** 2,
        0.5 * sym.c_pitch(c) * c.alphadot**2,
        -0.5 * coupling * c.alphadot**2,
        -c.m_b * c.g * c.b * (cos_alpha(c) - 1.0),
    ]
    return [*printed, true(-c.true_lagrangian)]


@entry(
    "theorem1.l_c_p",
    depends_on=("track",),
    section=R2,
    title="constrained reduced Lagrangian in p",
    printed=r"l_{c} = \frac{1}{2} \left( \frac{p_{1}^{2}}{h} + \frac{p_{2}^{2}}{f(\alpha)} \right) +"
    r" \frac{1}{2}(m_{b}b^{2} "
    r"+ I_{B} - \frac{m_{b}^{2}b^{2} \cos^{2} \alpha}{h}) \dot{\alpha}^{2} -m_{b}gb \cos \alpha",
    corrected=r"l_{c} = \frac{1}{2} \left( \frac{p_{1}^{2}}{h} + \frac{p_{2}^{2}}{f(\alpha)} \right) +"
    r" \frac{1}{2}(m_{b}b^{2}"
    r" + I_{B} - \frac{r^{2} m_{b}^{2}b^{2} \cos^{2} \alpha}{h}) \dot{\alpha}^{2} -m_{b}gb \cos \alpha,\ "
    + F_CORRECTED,
    dims="kg m^2 s^-2",
    diagnosis="r^2 missing in the reduced pitch inertia (units differ), and f(alpha)",
    notes=POTENTIAL_NOTE,
    term_labels={
        "": ("½ p₁² / h", "½ p₂² / f(α)", "½ (m_b b² + I_B) α̇²", "−½ (m_b² b² cos² α / h) α̇²", "−m_b g b cos α")
    },
)
def _lc_p(c, corrected):
    p1, p2 = c.true_p[:, 0], c.true_p[:, 1]
    inertia = sym.reduced_pitch_inertia(c, corrected)
    coupling = sym.c_pitch(c) - inertia  # the part of the pitch inertia that lacks r^2 as printed
    printed = [  # term by term, for their units
        0.5 * p1**2 / sym.h_forward(c),
        0.5 * p2**2 / sym.f_yaw(c, corrected),
        0.5 * sym.c_pitch(c) * c.alphadot**2,
        -0.5 * coupling * c.alphadot**2,
        -c.m_b * c.g * c.b * (cos_alpha(c) - 1.0),
    ]
    return [*printed, true(-c.true_lagrangian)]


# -- eqn:3 and its ingredients ------------------------------------------------------------------


@entry(
    "eqn:3.ad_star",
    depends_on=("wheel_angles",),
    section=R2,
    label="eqn:3",
    title="coadjoint action ad*_xi dl/dxi on se(2) x R",
    printed=r"\mbox{ad}^{\ast}_{\xi}\frac{\partial l}{\partial \xi} = \begin{bmatrix} - \frac{\partial l}{\partial"
    r" \xi_{2}} "
    r"\xi_{3} \\ \frac{\partial l}{\partial \xi_{1}} \xi_{3} \\ \xi_{2} \frac{\partial l}{\partial \xi_{3}} - \xi_{1} "
    r"\frac{\partial l}{\partial \xi_{3}} \\ 0 \end{bmatrix}",
    corrected=r"\mbox{ad}^{\ast}_{\xi}\frac{\partial l}{\partial \xi} = \begin{bmatrix} - \frac{\partial l}{\partial "
    r"\xi_{2}} \xi_{3} \\ \frac{\partial l}{\partial \xi_{1}} \xi_{3} \\ \xi_{1} \frac{\partial l}{\partial \xi_{2}} - "
    r"\xi_{2} \frac{\partial l}{\partial \xi_{1}} \\ 0 \end{bmatrix}",
    dims={"e1": "kg m s^-2", "e2": "kg m s^-2", "e3": "kg m^2 s^-2", "e4": "kg m^2 s^-2"},
    diagnosis="third component garbled: it is xi_1 dl/dxi_2 - xi_2 dl/dxi_1, not (xi_2 - xi_1) dl/dxi_3 (units differ)",
    explicit=False,
    notes="dl/dxi from Pinocchio (at the state in D), ad from Pinocchio's motion cross product, with ad* = -ad^T.",
)
def _ad_star(c, corrected):
    mu = c.true_dl_dxi
    xi = c.true_xi
    truth = c.true_coadjoint_dl_dxi
    third = (xi[:, 0] * mu[:, 1] - xi[:, 1] * mu[:, 0]) if corrected else (xi[:, 1] * mu[:, 2] - xi[:, 0] * mu[:, 2])
    printed = (-mu[:, 1] * xi[:, 2], mu[:, 0] * xi[:, 2], third, 0.0 * xi[:, 0])
    return {f"e{k + 1}": [printed[k], true(-truth[:, k])] for k in range(4)}


@entry(
    "eqn:3.dl_dxi",
    depends_on=("track", "wheel_angles"),
    section=R2,
    label="eqn:3",
    title="dl/dxi in the proof of Theorem 1",
    printed=r"\frac{\partial l}{\partial \xi} = \begin{bmatrix} (m_{b} + 2m_{W})\xi_{1} - m_{b}b \cos \alpha"
    r" \dot{\alpha} \\ "
    r"- m_{b}b \sin \alpha \xi_{3} + (m_{b} + 2m_{W}) \xi_{2} \\ -m_{b}b \sin \alpha \xi_{2} + f(\alpha) \xi_{3} \\ "
    r"I_{Wyy}\frac{2}{r^{2}} \xi_{4} \end{bmatrix}",
    corrected=r"\frac{\partial l}{\partial \xi} = \begin{bmatrix} (m_{b} + 2m_{W})\xi_{1} + m_{b}b \cos \alpha"
    r" \dot{\alpha} "
    r"\\ m_{b}b \sin \alpha \xi_{3} + (m_{b} + 2m_{W}) \xi_{2} \\ m_{b}b \sin \alpha \xi_{2} + f(\alpha) \xi_{3} \\ "
    r"2 I_{Wyy} \xi_{4} \end{bmatrix},\ " + F_CORRECTED,
    dims={"xi1": "kg m s^-1", "xi2": "kg m s^-1", "xi3": "kg m^2 s^-1", "xi4": "kg m^2 s^-1"},
    diagnosis="the three m_b b couplings have the wrong sign, 2 I_Wyy / r^2 for 2 I_Wyy (units differ), and f(alpha)",
    notes="Derivative of Pinocchio's reduced Lagrangian at velocities off the constraint.",
)
def _dl_dxi(c, corrected):
    w, _ = free_five(c)
    ald, x1, x2, x3, x4 = w.T
    m = sym.m_total(c)
    mbb = c.m_b * c.b
    s = 1.0 if corrected else -1.0
    f = sym.f_yaw(c, corrected)
    wheel = 2.0 * c.I_Wyy * x4 if corrected else c.I_Wyy * 2.0 / c.r**2 * x4
    printed = (
        m * x1 + s * mbb * cos_alpha(c) * ald,
        s * mbb * sin_alpha(c) * x3 + m * x2,
        s * mbb * sin_alpha(c) * x2 + f * x3,
        wheel,
    )
    actual = c.true_dl_dw_free[:, 1:5]  # W^T M W w at w = w_free
    return {f"xi{k + 1}": [printed[k], true(-actual[:, k])] for k in range(4)}


@entry(
    "eqn:3.dA",
    depends_on=(),
    section=R2,
    label="eqn:3",
    title="dA(alpha_dot, .) = 0",
    printed=r"\mbox{d}A(\dot{\alpha}, \cdot) = \frac{\partial A}{\partial \alpha}\dot{\alpha} - \frac{\partial A "
    r"\dot{\alpha}}{\partial \alpha} = 0",
    dims={"e1": "m s^-1", "e2": "m s^-1", "e3": "s^-1", "e4": "s^-1"},
    diagnosis="holds (a one-form on the one-dimensional shape space is closed); the printed A itself has the wrong "
    "units (claim1.A)",
    notes="Evaluated with the printed Acal, differentiated exactly.",
)
def _dA(c, corrected):
    out = {}
    for k in range(4):

        def component(x, k=k):
            return sym.connection_local_form(x)[k] + 0.0 * x.alpha

        first = d_dcoordinate(component, c, "alpha") * c.alphadot
        second = d_dcoordinate(lambda x, k=k: component(x, k) * c.alphadot, c, "alpha")
        out[f"e{k + 1}"] = [first, -second]
    return out


def shape_equation_terms(c, corrected, literal_product: bool):
    """The terms of the general shape equation (eqn:3, shape_dynamics) from Pinocchio's l_c(alpha, alpha_dot, p).

    ``literal_product``: the appendix's <dl/dxi, dA(.) d(Gamma p)/dr>, which vanishes with dA = 0.
    """
    inertia, d_inertia, d_kinetic_p, coadjoint, gamma_term, inv = c.true_shape_terms
    lhs = [
        true(inertia * c.alphaddot),
        true(0.5 * d_inertia * c.alphadot**2),
        true(-d_kinetic_p),
        true(c.true_dV_dq[:, 3]),
    ]
    if corrected:
        return lhs + [true(-coadjoint), true(gamma_term), true(-c.true_case2_reduced_force)]
    if literal_product:
        return lhs + [true(-coadjoint)]  # <dl/dxi, dA(.) dGamma p / dr> with dA = 0
    return lhs + [true(-coadjoint), true(-gamma_term)]


_EQN3 = (
    r"\frac{d}{dt} \frac{\partial l_{c}}{\partial \dot{\alpha}} - \frac{\partial l_{c}}{\partial \alpha} ="
    r" \langle\mbox{ad}"
    r"^{\ast}_{\xi} \frac{\partial l}{\partial \xi}, A(\cdot) \rangle + \langle \frac{\partial l}{\partial \xi},"
    r" \left( "
    r"\mbox{d}A(\dot{\alpha}, \cdot) + \frac{\partial \Gamma(\alpha)p}{\partial \alpha} \right) \rangle"
)
_EQN3_CORRECTED = (
    r"\frac{d}{dt} \frac{\partial l_{c}}{\partial \dot{\alpha}} - \frac{\partial l_{c}}{\partial \alpha} ="
    r" \langle\mbox{ad}"
    r"^{\ast}_{\xi} \frac{\partial l}{\partial \xi}, A(\cdot) \rangle - \langle \frac{\partial l}{\partial \xi}, "
    r"\frac{\partial \Gamma(\alpha)p}{\partial \alpha} \rangle + \tilde{Q}_\alpha,\ \tilde{Q}_\alpha = Q_\alpha - "
    r"K_{\alpha g} K_{gg}^{-1} Q_g"
)
_EQN3_NOTE = (
    "A general form: l_c(alpha, alpha_dot, p) = 1/2 p^T K_gg^-1 p + 1/2 (K_aa - K_ag K_gg^-1 K_ga) alpha_dot^2 - V "
    "from Pinocchio's metric restricted to D (case2 basis) at fixed p, Acal and Gamma from the same metric, "
    "dl/dxi and xi from Pinocchio, ad* = -ad^T from Pinocchio's motion cross product."
)


@entry(
    "eqn:3",
    depends_on=("wheel_angles", "torque"),
    section=R2,
    label="eqn:3",
    title="shape dynamics, general form",
    printed=_EQN3,
    corrected=_EQN3_CORRECTED,
    corrected_inputs=True,
    dims="kg m^2 s^-2",
    diagnosis="the <dl/dxi, d(Gamma p)/dalpha> term has the wrong sign (with the ad* convention of eqn:3.ad_star)",
    explicit=False,
    notes=_EQN3_NOTE,
)
def _eqn3_entry(c, corrected):
    return shape_equation_terms(c, corrected, literal_product=False)


# -- eqn:6, eqn:7 and the inputs -------------------------------------------------------------------


@entry(
    "eqn:6",
    depends_on=("track", "torque"),
    section=R2,
    label="eqn:6",
    title="controlled forward momentum equation",
    printed=r"\dot{p}_{1} = \frac{m_{b} r b \sin \alpha}{ [f(\alpha)]^{2}} p_{2}^{2} + u_{1},\ u_{1} ="
    r" \frac{r(\tau_{1} + "
    r"\tau_{2})}{2}",
    corrected=r"\dot{p}_{1} = \frac{m_{b} r b \sin \alpha}{ [f(\alpha)]^{2}} p_{2}^{2} + u_{1},\ u_{1} = \tau_{1} +"
    r" \tau_{2}"
    r",\ " + F_CORRECTED,
    dims="kg m^2 s^-2",
    has_inputs=True,
    diagnosis="u_1 = r (tau1 + tau2)/2 has units N m^2: the rolling generator turns each wheel by 1 rad per unit, so "
    "u_1 = tau1 + tau2; and f(alpha) as in f_alpha",
    term_labels={"": ("−m_b r b sin α p₂² / f(α)²", "−u₁ = −r (τ₁ + τ₂) / 2")},
)
def _eqn6(c, corrected):
    return forward_momentum_terms(c, corrected) + [-sym.u1(c, corrected)]


@entry(
    "eqn:7",
    depends_on=("track", "torque"),
    section=R2,
    label="eqn:7",
    title="controlled yaw momentum equation",
    printed=r"\dot{p}_{2} = - \frac{m_{b} b r \sin \alpha p_{2}}{ f(\alpha) h } \left[ m_{b} b \cos \alpha"
    r" \dot{\alpha} + "
    r"p_{1} \right] + u_{2},\ u_{2}=\frac{r(\tau_{2}-\tau_{1})}{d}",
    corrected=r"\dot{p}_{2} = - \frac{m_{b} b r \sin \alpha p_{2}}{ f(\alpha) h } \left[ p_{1} - r m_{b} b \cos \alpha "
    r"\dot{\alpha} \right] + u_{2},\ u_{2}=\frac{d(\tau_{2}-\tau_{1})}{2r},\ " + F_CORRECTED,
    dims="kg m^2 s^-2",
    has_inputs=True,
    diagnosis="as momentum_dyn2, and the input map is inverted: u_2 = d (tau2 - tau1)/(2 r), not r (tau2 - tau1)/d",
    term_labels={
        "": ("(m_b b r sin α p₂ / (f h)) m_b b cos α α̇", "(m_b b r sin α p₂ / (f h)) p₁", "−u₂ = −r (τ₂ − τ₁) / d")
    },
)
def _eqn7(c, corrected):
    return yaw_momentum_terms(c, corrected) + [-sym.u2(c, corrected)]


@entry(
    "u1",
    depends_on=("torque",),
    section=R2,
    title="forward input u_1",
    printed=r"u_{1} = \frac{r(\tau_{1} + \tau_{2})}{2}",
    corrected=r"u_{1} = \tau_{1} + \tau_{2}",
    dims="kg m^2 s^-2",
    has_inputs=True,
    diagnosis="units N m^2: the generalized force along (xi_1)_Q is tau1 + tau2 (it holds only with zero torque, "
    "where both sides vanish)",
    vacuous_without_torque=True,
    notes="Truth: the motors' generalized force paired with (xi_1)_Q.",
    term_labels={"": ("r (τ₁ + τ₂) / 2",)},
)
def _u1(c, corrected):
    return [sym.u1(c, corrected), true(-c.true_generator_forces[0])]


@entry(
    "u2",
    depends_on=("track", "torque"),
    section=R2,
    title="yaw input u_2",
    printed=r"u_{2}=\frac{r(\tau_{2}-\tau_{1})}{d}",
    corrected=r"u_{2}=\frac{d(\tau_{2}-\tau_{1})}{2r}",
    dims="kg m^2 s^-2",
    has_inputs=True,
    diagnosis="input map inverted: turning by 1 rad turns the wheels by -+ d/(2r), so u_2 = d (tau2 - tau1)/(2 r) "
    "(it holds only with zero torque, where both sides vanish)",
    vacuous_without_torque=True,
    notes="Truth: the motors' generalized force paired with (xi_2)_Q.",
)
def _u2(c, corrected):
    return [sym.u2(c, corrected), true(-c.true_generator_forces[1])]
