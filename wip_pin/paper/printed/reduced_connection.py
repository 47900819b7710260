r"""Entries of section 3, Case II reduced dynamics: Theorem 2 and Claim 1.

The constrained reduced Lagrangian, the reduced Lagrangian, the momenta as its derivatives, and the
nonholonomic connection (Acal, Gamma) with the equation it gives (nonholo_connection, eqn:5).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from wip_pin.paper.printed import symbols as sym
from wip_pin.paper.printed.calculus import d_dvelocity
from wip_pin.paper.printed.entry import entry, true
from wip_pin.paper.printed.momentum import F_CORRECTED, free_five
from wip_pin.paper.printed.symbols import cos_alpha

cos, sin = np.cos, np.sin
R2 = "3 Case II: reduced dynamics"
POTENTIAL_NOTE = "Lagrangians are compared up to their additive constant (both sides minus their rest value)."
_XI_DIMS = {"xi1": "m s^-1", "xi2": "m s^-1", "xi3": "s^-1", "xi4": "s^-1"}

# -- Theorem 2 --------------------------------------------------------------------------------

_LC2 = (
    r"l_{c}(\alpha, \dot{\alpha},\xi) = \frac{1}{2} \left((m_{b} + 2m_{w})r^{2} + 2 I_{Wyy} \right) \xi^{2}_{4} +"
    r" rm_{b}b "
    r"\cos \alpha \dot{\alpha} \xi_{4} + \frac{1}{2}(I_{\theta} + \frac{d^{2}}{2r^{2}} I_{Wyy}) \xi^{2}_{3} + "
    r"\frac{1}{2}(m_{b}b^{2} + I_{B}) \dot{\alpha}^{2} - m_{b}gb \cos \alpha"
)


@entry(
    "theorem2.l_c",
    depends_on=("track", "wheel_angles"),
    section=R2,
    label="thm2",
    title="constrained reduced Lagrangian l_c(alpha, alpha_dot, xi)",
    printed=_LC2,
    corrected=_LC2 + r",\ " + F_CORRECTED,
    dims="kg m^2 s^-2",
    diagnosis="right form; fails through f(alpha)",
    notes=POTENTIAL_NOTE,
)
def _theorem2_lc(c, corrected):
    printed = sym.constrained_reduced_lagrangian(c, c.alphadot, c.xi3, c.xi4, corrected)
    return [printed, true(-c.true_lagrangian)]


_L_REDUCED = (
    r"l(\alpha,\dot{\alpha},\xi) = \frac{1}{2} (m_{b} + 2m_{w}) \xi^{2}_{1} - m_{b}b \sin \alpha \dot{\theta}"
    r" \xi_{2} + "
    r"m_{b}b \cos \alpha \dot{\alpha} \xi_{1} + \frac{1}{2} (m_{b} + 2m_{W}) \xi^{2}_{2} + \frac{1}{2}(I_{\theta} + "
    r"\frac{d^{2}}{2r^{2}} I_{Wyy}) \xi^{2}_{3} + \frac{1}{2}(m_{b}b^{2} + I_{B}) \dot{\alpha}^{2} + \frac{1}{2} (2"
    r" I_{Wyy})"
    r" \xi^{2}_{4} - m_{b}gb \cos \alpha"
)


@entry(
    "theorem2.l",
    depends_on=("track", "wheel_angles"),
    section=R2,
    title="reduced Lagrangian l(alpha, alpha_dot, xi) (proof of Theorem 2)",
    printed=_L_REDUCED,
    corrected=_L_REDUCED.replace(
        r"- m_{b}b \sin \alpha \dot{\theta} \xi_{2}", r"+ m_{b}b \sin \alpha \dot{\theta} \xi_{2}"
    )
    + r",\ "
    + F_CORRECTED,
    dims="kg m^2 s^-2",
    diagnosis="sign of m_b b sin(alpha) theta_dot xi_2 (lagrangian2 has +), and f(alpha)",
    notes=POTENTIAL_NOTE + " Evaluated off the constraint (xi_2 != 0, xi_1 != r xi_4), theta_dot = xi_3.",
)
def _theorem2_l(c, corrected):
    w, _ = free_five(c)
    ald, x1, x2, x3, x4 = w.T
    return [sym.reduced_lagrangian(c, ald, x1, x2, x3, x4, corrected), true(-c.true_lagrangian_free_five)]


def _lc2_fn(corrected):
    return lambda x: sym.constrained_reduced_lagrangian(x, x.alphadot, x.xi3, x.xi4, corrected)


@entry(
    "theorem2.momenta",
    depends_on=("track", "wheel_angles"),
    section=R2,
    title="p1 = dl_c/dphi_dot, p2 = dl_c/dtheta_dot",
    printed=r"p_{1} = \frac{\partial l_{c}}{\partial \dot{\phi}} \quad \quad \mbox{and} \quad p_{2} = \frac{\partial"
    r" l_{c}}"
    r"{\partial \dot{\theta}}",
    corrected=r"\text{the same with the corrected } l_c",
    dims={"p1": "kg m^2 s^-1", "p2": "kg m^2 s^-1"},
    diagnosis="p1 holds; p2 fails through f(alpha) in l_c",
    notes="Derivatives of the paper's l_c (Theorem 2) in xi_4 = phi_dot and xi_3 = theta_dot, exact.",
)
def _theorem2_momenta(c, corrected):
    lagrangian = _lc2_fn(corrected)
    return {
        "p1": [d_dvelocity(lagrangian, c, "xi4", c.rate_unit), true(-c.true_p[:, 0])],
        "p2": [d_dvelocity(lagrangian, c, "xi3", c.rate_unit), true(-c.true_p[:, 1])],
    }


# -- Claim 1: the nonholonomic connection -------------------------------------------------------


@entry(
    "claim1.momentum",
    depends_on=("track", "wheel_angles"),
    section=R2,
    label="claim1",
    title="momenta in the proof of Claim 1",
    printed=r"p_{1} = h \dot{\phi} + m_{b}b r \cos \alpha \dot{\alpha}, \quad p_{2} = f(\alpha) \dot{\theta}",
    corrected=r"p_{1} = h \dot{\phi} + m_{b}b r \cos \alpha \dot{\alpha}, \quad p_{2} = f(\alpha) \dot{\theta},\ "
    + F_CORRECTED,
    dims={"p1": "kg m^2 s^-1", "p2": "kg m^2 s^-1"},
    diagnosis="p1 holds; p2 fails through f(alpha)",
)
def _claim1_momentum(c, corrected):
    return {
        "p1": [sym.h_forward(c) * c.phidot + c.m_b * c.b * c.r * cos_alpha(c) * c.alphadot, true(-c.true_p[:, 0])],
        "p2": [sym.f_yaw(c, corrected) * c.thetadot, true(-c.true_p[:, 1])],
    }


@entry(
    "claim1.A",
    depends_on=("wheel_angles",),
    section=R2,
    label="claim1",
    title="local form of the nonholonomic connection",
    printed=r"\mathcal{A}(\alpha) = r \left( \frac{m_{b}b}{h} \cos \alpha \right) \mbox{d} \alpha e_{1} + \left( "
    r"\frac{m_{b}b}{h} \cos \alpha \right) \mbox{d}\alpha e_{4}",
    corrected=r"\mathcal{A}(\alpha) = r^{2} \frac{m_{b}b}{h} \cos \alpha \, \mbox{d} \alpha e_{1} + r \frac{m_{b}b}{h} "
    r"\cos \alpha \, \mbox{d}\alpha e_{4}",
    dims={"e1": "m", "e2": "m", "e3": "1", "e4": "1"},
    diagnosis="a factor r missing in both components: phi_dot = (p1 - r m_b b cos(alpha) alpha_dot)/h and "
    "xi_1 = r phi_dot (units differ)",
    notes="Truth: xi + Acal alpha_dot = Gamma p solved from Pinocchio's metric restricted to D.",
    term_labels={"e1": ("r (m_b b / h) cos α",), "e2": ("0",), "e3": ("0",), "e4": ("(m_b b / h) cos α",)},
)
def _claim1_A(c, corrected):
    printed = sym.connection_local_form(c, corrected)
    Acal, _ = c.true_connection
    return {f"e{k + 1}": [printed[k] + 0.0 * c.alpha, true(-Acal[:, k])] for k in range(4)}


@entry(
    "claim1.Gamma",
    depends_on=("track", "wheel_angles"),
    section=R2,
    label="claim1",
    title="Gamma(alpha), the inverse locked inertia on S",
    printed=r"\Gamma(\alpha) = \frac{r}{h} e_{1} + \frac{1}{f(\alpha)} e_{3} + \frac{1}{h}e_{4}",
    corrected=r"\Gamma(\alpha) = \frac{r}{h} e_{1} + \frac{1}{f(\alpha)} e_{3} + \frac{1}{h}e_{4},\ " + F_CORRECTED,
    dims={"e1": "kg^-1 m^-1", "e2": "kg^-1 m^-1", "e3": "kg^-1 m^-2", "e4": "kg^-1 m^-2"},
    diagnosis="right form (with e1, e4 acting on p1 and e3 on p2); fails through f(alpha)",
    notes="As a map p -> xi: the 4 x 2 matrix printed with A^{nhc}(q) q_dot = Gamma p.",
)
def _claim1_gamma(c, corrected):
    printed = sym.connection_gamma(c, corrected)
    _, Gamma = c.true_connection
    return {
        f"e{k + 1}": [np.stack([printed[k][j] + 0.0 * c.alpha for j in range(2)], axis=1), true(-Gamma[:, k, :])]
        for k in range(4)
    }


def _connection_equation(c, corrected):
    Acal = sym.connection_local_form(c, corrected)
    Gamma = sym.connection_gamma(c, corrected)
    p1, p2 = c.true_p[:, 0], c.true_p[:, 1]
    xi = (c.xi1, c.xi2, c.xi3, c.xi4)
    out = {}
    for k in range(4):
        out[f"xi{k + 1}"] = [true(xi[k]), Acal[k] * c.alphadot, -Gamma[k][0] * p1, -Gamma[k][1] * p2]
    return out


_CONNECTION_EQ = r"g^{-1}\dot{g} + \mathcal{A}(\alpha)\dot{\alpha} = \Gamma(\alpha)p"
_CONNECTION_NOTE = "With Acal and Gamma as printed in Claim 1; xi and p from Pinocchio."


_CONNECTION_ENTRY: dict[str, Any] = dict(
    section=R2,
    printed=_CONNECTION_EQ,
    corrected=_CONNECTION_EQ + r"\ \text{with the corrected } \mathcal{A}, \Gamma",
    dims=_XI_DIMS,
    notes=_CONNECTION_NOTE,
    depends_on=("track", "wheel_angles"),
    term_labels={f"xi{k}": (f"𝒜{k} α̇", f"−Γ{k}₁ p₁", f"−Γ{k}₂ p₂") for k in range(1, 5)},
)
# The same equation, printed twice: in Claim 1 and in the summary.
entry(
    "nonholo_connection",
    label="nonholo_connection",
    title="the constraints through the nonholonomic connection",
    diagnosis="Acal misses a factor r in both components (claim1.A); Gamma fails through f(alpha)",
    **_CONNECTION_ENTRY,
)(_connection_equation)
entry(
    "eqn:5",
    label="eqn:5",
    title="reconstruction through the nonholonomic connection (summary)",
    diagnosis="as nonholo_connection",
    **_CONNECTION_ENTRY,
)(_connection_equation)
