r"""Entries of section 2 (System description): Lagrangians, curvature and the equations of motion.

The Lagrangian, the constrained Lagrangian (Case I) and its coefficients, the reduced Euler-Lagrange
equations with curvature (eq:2:1-3), the curvature, and the explicit equations of motion.
"""

from __future__ import annotations

import numpy as np

from wip_pin.paper.printed import symbols as sym
from wip_pin.paper.printed.calculus import d_dcoordinate
from wip_pin.paper.printed.entry import entry, shared_expression, true
from wip_pin.paper.printed.section2_kinematics import S2, printed_connection
from wip_pin.paper.printed.symbols import cos_alpha, cos_theta, sin_alpha, sin_theta

cos, sin = np.cos, np.sin

_POTENTIAL_NOTE = (
    "Lagrangians are compared up to their additive constant: both sides minus their value at rest upright "
    "(the paper's -m_b b g cos(alpha) becomes -m_b b g (cos(alpha) - 1))."
)
_SYMBOL_NOTE = "I_Bz is read as I_Bzz and m_B as m_b."

# -- Lagrangian ------------------------------------------------------------------------------

_LAGRANGIAN_LATEX = (
    r"L(q,\dot{q}) = \frac{1}{2}(m_{b} + 2m_{W})\dot{x}^{2} + \frac{1}{2}(m_{b} + 2m_{W}) \dot{y}^{2} + "
    r"\frac{1}{2}I_{\theta}(\alpha) \dot{\theta}^{2} + \frac{1}{2}(m_{b}b^{2} + I_{Byy}) \dot{\alpha}^{2} + "
    r"\frac{1}{2} I_{Wyy} (\dot{\phi}_{1}^{2} + \dot{\phi}_{2}^{2}) - m_{b}b \sin \alpha \sin \theta"
    r" \dot{x}\dot{\theta} "
    r"+ m_{b}b \cos \alpha \cos \theta \dot{\alpha} \dot{x} + m_{b}b \sin \alpha \cos \theta \dot{\theta} \dot{y} + "
    r"m_{b}b \cos \alpha \sin \theta \dot{\alpha} \dot{y} - m_{b}b g \cos \alpha"
)
_I_THETA_LATEX = (
    r"I_{\theta}(\alpha) = 2 I_{Wzz} + I_{Bz} \cos^{2} \alpha + 2 m_{W}d^{2} + (I_{Bxx} + m_{B}b^{2}) \sin^{2} \alpha"
)
_I_THETA_CORRECTED = (
    r"I_{\theta}(\alpha) = 2 I_{Wzz} + I_{Bzz} \cos^{2} \alpha + \frac{1}{2} m_{W}d^{2} + (I_{Bxx} + m_{b}b^{2}) "
    r"\sin^{2} \alpha"
)
_D_HALF = "2 m_W d^2 in I_theta reads d as half the track: each wheel's mass is at d/2 from the yaw axis"


@entry(
    "lagrangian",
    depends_on=("track", "wheel_angles"),
    section=S2,
    label="lagrangian",
    title="the Lagrangian L = T - V on TQ",
    printed=_LAGRANGIAN_LATEX,
    corrected=_LAGRANGIAN_LATEX + r",\ \text{with } I_\theta \text{ corrected (see I\_theta)}",
    dims="kg m^2 s^-2",
    diagnosis=_D_HALF + " (the rest of L holds, with absolute wheel angles)",
    notes=_POTENTIAL_NOTE + " " + _SYMBOL_NOTE + " Evaluated at velocities off the constraint (L is on all of TQ).",
)
def _lagrangian(c, corrected):
    printed = sym.lagrangian(c, c.xdot_f, c.ydot_f, c.thetadot_f, c.alphadot_f, c.phi1dot_f, c.phi2dot_f, corrected)
    return [printed, true(-c.true_lagrangian_free)]


@entry(
    "I_theta",
    depends_on=("track", "wheel_angles"),
    section=S2,
    title="yaw inertia I_theta(alpha)",
    printed=_I_THETA_LATEX,
    corrected=_I_THETA_CORRECTED,
    dims="kg m^2",
    diagnosis=_D_HALF,
    notes=_SYMBOL_NOTE + " Printed twice (section 2 and section 3), identically. Truth: d^2 T / d theta_dot^2 "
    "from Pinocchio's M in the paper's coordinates.",
)
def _i_theta(c, corrected):
    return [sym.I_theta(c, corrected), true(-c.true_yaw_inertia)]


# -- constrained Lagrangian, Case I -------------------------------------------------------------

_LC_LATEX = (
    r"L_{c} = \frac{1}{2} a_{1} \dot{\phi}_{1}^{2} + \frac{1}{2}a_{1} \dot{\phi}_{2}^{2} + \frac{1}{2} c~ "
    r"\dot{\alpha}^{2} + \frac{1}{2}a_{2} \dot{\alpha} (\dot{\phi}_{1} + \dot{\phi}_{2}) + a_{3} \dot{\phi}_{1}"
    r"\dot{\phi}_{2} - m_{b}bg\cos \alpha"
)
_A1 = r"a_{1} = \left( \frac{1}{4}(m_{b} + 2m_{W})r^{2} + \frac{r^{2}}{4d^{2}} I_\theta(\alpha) + I_{Wyy} \right)"
_A2 = r"a_{2} = \left( (m_{b} + 2m_{W})r^{2} + m_{b}b \cos \alpha \right)"
_A3 = r"a_{3} = \left( \frac{1}{4}(m_{b} + 2m_{W})r^{2} - \frac{r^{2}}{4d^{2}} I_\theta(\alpha) \right)"
_I_THETA_CORRECTED_BODY = (
    r"2 I_{Wzz} + I_{Bzz} \cos^{2} \alpha + \frac{1}{2} m_{W}d^{2} + (I_{Bxx} + m_{b}b^{2}) \sin^{2} \alpha"
)
_A1_CORR = (
    r"a_{1} = \frac{1}{4}(m_{b} + 2m_{W})r^{2} + \frac{r^{2}}{d^{2}} \left(" + _I_THETA_CORRECTED_BODY + r"\right) + "
    r"I_{Wyy}"
)
_A2_CORR = r"a_{2} = m_{b} b r \cos \alpha"
_A3_CORR = (
    r"a_{3} = \frac{1}{4}(m_{b} + 2m_{W})r^{2} - \frac{r^{2}}{d^{2}} \left(" + _I_THETA_CORRECTED_BODY + r"\right)"
)
#: What the Case I coefficients depend on besides their own printed errors.
_NEEDS_I_THETA = (
    "; the correction needs the corrected I_theta as well (written out): with the printed I_theta, a_1 and a_3 "
    "are off by +-(3/2) m_W r^2"
)


def _case1_metric(c):
    K, _, _ = c.true_case1_metric
    return K


@entry(
    "L_c.definition",
    depends_on=("track", "wheel_angles"),
    section=S2,
    title="constrained Lagrangian by substitution",
    printed=r"L_{c}(\alpha, \dot{\alpha}, \dot{\phi}_{1}, \dot{\phi}_{2}) = L (\theta,\alpha, r \cos \theta"
    r" (\dot{\phi}_{1}"
    r" + \dot{\phi}_{2}), r\sin \theta (\dot{\phi}_{1} + \dot{\phi}_{2}), \frac{r}{d}(\dot{\phi}_{2} -"
    r" \dot{\phi}_{2}))",
    corrected=r"L_{c}(\alpha, \dot{\alpha}, \dot{\phi}_{1}, \dot{\phi}_{2}) = L (\theta,\alpha, \frac{r}{2} \cos"
    r" \theta "
    r"(\dot{\phi}_{1} + \dot{\phi}_{2}), \frac{r}{2}\sin \theta (\dot{\phi}_{1} + \dot{\phi}_{2}), "
    r"\frac{r}{d}(\dot{\phi}_{2} - \dot{\phi}_{1}))",
    dims="kg m^2 s^-2",
    diagnosis="typo phi2_dot - phi2_dot (= 0) for phi2_dot - phi1_dot, the 1/2 of constraint_eqn1-2 missing, and "
    "L's I_theta reads d as half-track",
    notes=_POTENTIAL_NOTE + " alpha_dot, phi1_dot, phi2_dot pass through to L unchanged.",
)
def _lc_definition(c, corrected):
    k = 0.5 if corrected else 1.0
    total = c.phi1dot + c.phi2dot
    yaw = c.r / c.d * (c.phi2dot - (c.phi1dot if corrected else c.phi2dot))
    printed = sym.lagrangian(
        c,
        k * c.r * cos_theta(c) * total,
        k * c.r * sin_theta(c) * total,
        yaw,
        c.alphadot,
        c.phi1dot,
        c.phi2dot,
        corrected,
    )
    return [printed, true(-c.true_lagrangian)]


@entry(
    "L_c",
    depends_on=("track", "wheel_angles"),
    section=S2,
    title="constrained Lagrangian (Case I) in a_1, a_2, a_3, c",
    printed=_LC_LATEX + r",\ " + _A1 + r",\ " + _A2 + r",\ " + _A3 + r",\ c = (m_{b}b^{2} + I_{Byy})",
    corrected=_LC_LATEX + r",\ " + _A1_CORR + r",\ " + _A2_CORR + r",\ " + _A3_CORR,
    dims="kg m^2 s^-2",
    diagnosis="a_2 is wrong (see L_c.a2); a_1, a_3 read d as half-track" + _NEEDS_I_THETA,
    notes=_POTENTIAL_NOTE,
)
def _lc(c, corrected):
    printed = sym.constrained_lagrangian_case1(c, c.alphadot, c.phi1dot, c.phi2dot, corrected)
    return [printed, true(-c.true_lagrangian)]


@entry(
    "L_c.a1",
    depends_on=("track", "wheel_angles"),
    section=S2,
    title="coefficient a_1 of phi_i_dot^2 / 2",
    printed=_A1,
    corrected=_A1_CORR,
    dims="kg m^2",
    diagnosis="r^2/(4 d^2) reads d as half the track (theta_dot = r (phi2_dot - phi1_dot) / d with the full track)"
    + _NEEDS_I_THETA,
    notes="Truth: the (phi1, phi1) entry of Pinocchio's metric restricted to D in the case1 basis.",
)
def _a1(c, corrected):
    return [sym.a1(c, corrected), true(-_case1_metric(c)[:, 1, 1])]


@entry(
    "L_c.a2",
    depends_on=("wheel_angles",),
    section=S2,
    title="coefficient a_2 of alpha_dot (phi1_dot + phi2_dot) / 2",
    printed=_A2,
    corrected=_A2_CORR,
    dims="kg m^2",
    diagnosis="wrong: the pitch-forward coupling is m_b b cos(alpha) x (r/2)(phi1_dot + phi2_dot); the printed "
    "(m_b + 2 m_W) r^2 term does not belong, and m_b b cos(alpha) lacks r (units differ)",
    term_labels={"": ("(m_b + 2m_W) r²", "m_b b cos α")},
)
def _a2(c, corrected):
    if corrected:
        return [sym.a2(c, True), true(-2.0 * _case1_metric(c)[:, 0, 1])]
    # the printed sum in its two parts, for their units: (m_b + 2 m_W) r^2 [kg m^2] and m_b b cos(alpha) [kg m]
    return [sym.m_total(c) * c.r**2, c.m_b * c.b * cos_alpha(c), true(-2.0 * _case1_metric(c)[:, 0, 1])]


@entry(
    "L_c.a3",
    depends_on=("track", "wheel_angles"),
    section=S2,
    title="coefficient a_3 of phi1_dot phi2_dot",
    printed=_A3,
    corrected=_A3_CORR,
    dims="kg m^2",
    diagnosis="r^2/(4 d^2) reads d as half the track" + _NEEDS_I_THETA,
)
def _a3(c, corrected):
    return [sym.a3(c, corrected), true(-_case1_metric(c)[:, 1, 2])]


@entry(
    "L_c.c",
    depends_on=("wheel_angles",),
    section=S2,
    title="coefficient c of alpha_dot^2 / 2",
    printed=r"c = (m_{b}b^{2} + I_{Byy})",
    dims="kg m^2",
    diagnosis="holds with absolute wheel angles",
)
def _c(c, corrected):
    return [sym.c_pitch(c), true(-_case1_metric(c)[:, 0, 0])]


# -- reduced Euler-Lagrange equations: general form (eq:2:1-3) -----------------------------------

_EQ21 = (
    r"\frac{d}{dt}\left( \frac{\partial L_{c}}{\partial \dot{\alpha}} \right) - \frac{\partial L_{c}}{\partial \alpha} "
    r"+ A_{\alpha}^{a}\frac{\partial L_{c}}{\partial s^{a}} = - \frac{\partial L}{\partial \dot{s}^{b}} \left( "
    r"B_{\alpha \alpha}^{b}\dot{\alpha} + B_{\alpha \phi_{1}}^{b}\dot{\phi_{1}} + B_{\alpha \phi_{2}}^{b}\dot{\phi_{2}}"
    r" \right)"
)
_EQ22 = (
    r"\frac{d}{dt}\left( \frac{\partial L_{c}}{\partial \dot{\phi_{1}}} \right) + A_{\phi_{1}}^{a}\frac{\partial L_{c}}"
    r"{\partial s^{a}} = - \frac{\partial L}{\partial \dot{s}^{b}} \left( B_{\phi_{1} \alpha}^{b}\dot{\alpha} + "
    r"B_{\phi_{1} \phi_{1}}^{b}\dot{\phi_{1}} + B_{\phi_{1} \phi_{2}}^{b}\dot{\phi_{2}}\right)"
)
_EQ23 = (
    r"\frac{d}{dt}\left( \frac{\partial L_{c}}{\partial \dot{\phi}_{2}} \right) + A_{\phi_{2}}^{a}\frac{\partial L_{c}}"
    r"{\partial s^{a}} = - \frac{\partial L}{\partial \dot{s}^{b}} \left( B_{\phi_{2} \alpha}^{b}\dot{\alpha} + "
    r"B_{\phi_{2} \phi_{1}}^{b}\dot{\phi_{1}} + B_{\phi_{2} \phi_{2}}^{b}\dot{\phi_{2}} \right)"
)
_GENERAL_NOTE = (
    "A general form: evaluated with every ingredient from Pinocchio (L_c from the metric restricted to D and its "
    "pitch derivative, A and B from the constraint one-forms, dL/ds_dot = P^-T M v, the true accelerations); it "
    "tests the form of the equation, not the paper's expressions."
)
_NO_INPUT = {
    0: "the printed form has no generalized force: it holds where the motors' generalized force on alpha vanishes: "
    "with zero torque, with absolute wheel angles when the body takes no reaction, and with relative wheel angles "
    "when it does (the motors then act on the relative joints only)",
    1: "the printed form has no generalized force: it holds with zero torque only",
    2: "the printed form has no generalized force: it holds with zero torque only",
}


def _reduced_el(c, corrected, beta: int):
    momentum_rate, dL_dr, curvature = c.true_reduced_el_pieces
    terms = [true(momentum_rate[:, beta]), true(-dL_dr[:, beta]), true(curvature[:, beta])]
    if corrected:
        terms.append(true(-c.true_case1_generalized_force[:, beta]))
    return terms


_EL_CORRECTED_SUFFIX = r" + Q_{r}\ \text{(the motor torques' generalized force in } r = (\alpha, \phi_1, \phi_2))"

for _beta, (_id, _latex) in enumerate((("eq:2:1", _EQ21), ("eq:2:2", _EQ22), ("eq:2:3", _EQ23))):

    def _make(beta):
        def fn(c, corrected):
            return _reduced_el(c, corrected, beta)

        return fn

    entry(
        _id,
        section=S2,
        label=_id,
        title=f"reduced Euler-Lagrange equation with curvature, {('alpha', 'phi1', 'phi2')[_beta]}",
        printed=_latex,
        extended=_latex + _EL_CORRECTED_SUFFIX,
        dims="kg m^2 s^-2",
        diagnosis=_NO_INPUT[_beta] + " (the general form holds in every wheel-angle convention)",
        explicit=False,
        notes=_GENERAL_NOTE,
        depends_on=("wheel_angles", "torque"),
    )(_make(_beta))


# -- curvature ------------------------------------------------------------------------------------


@entry(
    "curvature.formula",
    depends_on=("wheel_angles",),
    section=S2,
    title="curvature of the Ehresmann connection in coordinates",
    printed=r"B_{\beta \gamma}^{b} = \frac{\partial A_{\beta}^{b}}{\partial r^{\gamma}} - \frac{\partial"
    r" A_{\gamma}^{b}}"
    r"{\partial r^{\beta}} + A_{\beta}^{a} \frac{\partial A_{\gamma}^{b}}{\partial s^{a}} - A_{\gamma}^{a}"
    r"\frac{\partial A_{\beta}^{b}}{\partial s^{a}}",
    dims={"x": "m", "y": "m", "theta": "1"},
    diagnosis="holds: it is omega([hor X, hor Y]), the convention of eq:2:1-3",
    explicit=False,
    notes="Evaluated with Pinocchio's A (which depends on q only through theta) against the Lie bracket of the "
    "horizontal lifts.",
)
def _curvature_formula(c, corrected):
    formula = c.true_curvature_formula  # (3, 3, 3, N): states last
    B = c.true_curvature
    return {name: [true(np.moveaxis(formula[k], -1, 0)), true(-B[:, k])] for k, name in enumerate(("x", "y", "theta"))}


@shared_expression("track")
def _printed_connection_theta_derivative(c, corrected):
    return d_dcoordinate(lambda x: np.array(printed_connection(x, corrected), dtype=complex), c, "theta")


@entry(
    "curvature.zero",
    depends_on=("wheel_angles",),
    section=S2,
    title="vanishing curvature components",
    printed=r"B_{\alpha \alpha}^{b} = B_{\alpha \phi_{1} }^{b} = B_{\alpha \phi_{2}}^{b} = B_{\phi_{1} \alpha}^{b} = "
    r"B_{\phi_{2} \alpha}^{b} = B_{\phi_{1} \phi_{1}}^{b} = B_{\phi_{2} \phi_{2}}^{b} = 0",
    dims={"x": "m", "y": "m", "theta": "1"},
    diagnosis="holds with absolute wheel angles",
    explicit=False,
)
def _curvature_zero(c, corrected):
    B = c.true_curvature
    pairs = ((0, 0), (0, 1), (0, 2), (1, 0), (2, 0), (1, 1), (2, 2))
    out = {}
    for k, name in enumerate(("x", "y", "theta")):
        out[name] = [true(np.stack([B[:, k, i, j] for i, j in pairs], axis=1))]
    return out


@shared_expression("track")
def _printed_connection_array(c, corrected):
    """The printed (or corrected) connection as a (3, 3, N) array."""
    return np.array(printed_connection(c, corrected), dtype=float)


def _printed_curvature(c, corrected, beta: int, gamma: int):
    A = _printed_connection_array(c, corrected)
    dA = _printed_connection_theta_derivative(c, corrected)
    return [A[2][beta] * dA[b][gamma] - A[2][gamma] * dA[b][beta] for b in range(3)]


def _curvature_entry(c, corrected, beta, gamma):
    printed = _printed_curvature(c, corrected, beta, gamma)
    B = c.true_curvature
    return {
        name: [printed[k] + 0.0 * c.theta, true(-B[:, k, beta, gamma])] for k, name in enumerate(("x", "y", "theta"))
    }


@entry(
    "curvature.phi1phi2",
    depends_on=("track", "wheel_angles"),
    section=S2,
    title="curvature component B_phi1phi2",
    printed=r"B_{\phi_{1} \phi_{2}}^{b} = A_{\phi_{1}}^{\theta} \frac{\partial A_{\phi_{2}}^{b}}{\partial \theta} - "
    r"A_{\phi_{2}}^{\theta} \frac{\partial A_{\phi_{1}}^{b}}{\partial \theta}",
    corrected=r"B_{\phi_{1} \phi_{2}}^{b} = A_{\phi_{1}}^{\theta} \frac{\partial A_{\phi_{2}}^{b}}{\partial \theta} - "
    r"A_{\phi_{2}}^{\theta} \frac{\partial A_{\phi_{1}}^{b}}{\partial \theta}\ \text{with the corrected } A",
    dims={"x": "m", "y": "m", "theta": "1"},
    diagnosis="the formula is right; evaluated with the printed A it is twice too large (inherits the missing 1/2)",
    notes="Printed A (ehresmann_connection) differentiated exactly (complex step).",
)
def _curvature_12(c, corrected):
    return _curvature_entry(c, corrected, 1, 2)


@entry(
    "curvature.phi2phi1",
    depends_on=("track", "wheel_angles"),
    section=S2,
    title="curvature component B_phi2phi1",
    printed=r"B_{\phi_{2} \phi_{1}}^{b} = A_{\phi_{2}}^{\theta} \frac{\partial A_{\phi_{1}}^{b}}{\partial \theta} - "
    r"A_{\phi_{1}}^{\theta} \frac{\partial A_{\phi_{2}}^{b}}{\partial \theta}",
    corrected=r"B_{\phi_{2} \phi_{1}}^{b} = A_{\phi_{2}}^{\theta} \frac{\partial A_{\phi_{1}}^{b}}{\partial \theta} - "
    r"A_{\phi_{1}}^{\theta} \frac{\partial A_{\phi_{2}}^{b}}{\partial \theta}\ \text{with the corrected } A",
    dims={"x": "m", "y": "m", "theta": "1"},
    diagnosis="the formula is right; evaluated with the printed A it is twice too large (inherits the missing 1/2)",
)
def _curvature_21(c, corrected):
    return _curvature_entry(c, corrected, 2, 1)


# -- euler_lagrange: the explicit equations of motion -------------------------------------------------


def lc_metric(c, corrected):
    """The printed L_c as 1/2 nu^T K nu - V, nu = (alpha_dot, phi1_dot, phi2_dot): K from a_1, a_2, a_3, c."""
    a1, a2, a3, cc = sym.a1(c, corrected), sym.a2(c, corrected), sym.a3(c, corrected), sym.c_pitch(c)
    half = 0.5 * a2
    cc = cc + 0.0 * a1
    return np.stack([np.stack([cc, half, half], -1), np.stack([half, a1, a3], -1), np.stack([half, a3, a1], -1)], -2)


@shared_expression("track")
def _lc_derivatives(c, corrected):
    """(K, dK/dalpha, dV/dalpha) of the printed L_c, the derivatives exact (complex step)."""
    K = lc_metric(c, corrected)
    dK = d_dcoordinate(lambda x: lc_metric(x, corrected), c, "alpha")
    dV = c.m_b * c.b * c.g * (-sin_alpha(c))  # V = m_b b g cos(alpha)
    return K, dK, dV


@shared_expression("track", "wheel_angles")
def _lc_metric_rate(c, corrected, index: int):
    """(dK/dalpha nu)_index alpha_dot, the part of :func:`_lc_momentum_rate` the accelerations do not enter."""
    _, dK, _ = _lc_derivatives(c, corrected)
    nu = np.column_stack([c.alphadot, c.phi1dot, c.phi2dot])
    return np.einsum("nj,nj->n", dK[:, index, :], nu) * c.alphadot


def _lc_momentum_rate(c, corrected, index: int):
    """d/dt (dL_c/dnu_index) along the true motion, for the printed (or corrected) L_c."""
    K, _, _ = _lc_derivatives(c, corrected)
    nu_dot = np.column_stack([c.alphaddot, c.phi1ddot, c.phi2ddot])
    return _lc_metric_rate(c, corrected, index) + np.einsum("nj,nj->n", K[:, index, :], nu_dot)


@shared_expression("track", "wheel_angles")
def _lc_pitch_derivative(c, corrected):
    """dL_c/dalpha of the printed (or corrected) L_c."""
    _, dK, dV = _lc_derivatives(c, corrected)
    nu = np.column_stack([c.alphadot, c.phi1dot, c.phi2dot])
    return 0.5 * np.einsum("ni,nij,nj->n", nu, dK, nu) - dV


_EL_NOTE = (
    "Explicit equations: L_c is the paper's own (L_c with a_1, a_2, a_3, c as printed, or corrected), "
    "written as 1/2 nu^T K nu - m_b b g cos(alpha) and differentiated exactly; the state and its accelerations are "
    "Pinocchio's."
)


@entry(
    "euler_lagrange.alpha",
    depends_on=("track", "wheel_angles", "torque"),
    section=S2,
    label="euler_lagrange",
    title="equation of motion in alpha (Case I)",
    printed=r"\frac{d}{dt}\left( \frac{\partial L_{c}}{\partial \dot{\alpha}} \right) - \frac{\partial L_{c}}"
    r"{\partial \alpha} = 0",
    corrected=r"\frac{d}{dt}\left( \frac{\partial L_{c}}{\partial \dot{\alpha}} \right) - \frac{\partial L_{c}}"
    r"{\partial \alpha} = -(\tau_{1} + \tau_{2})\ \text{with the corrected } L_c",
    dims="kg m^2 s^-2",
    corrected_inputs=True,
    diagnosis="fails through L_c (a_2 wrong, d half-track in a_1, a_3); the motors' reaction -(tau1 + tau2) on the "
    "body is missing too",
    notes=_EL_NOTE,
)
def _el_alpha(c, corrected):
    terms = [_lc_momentum_rate(c, corrected, 0), -_lc_pitch_derivative(c, corrected)]
    if corrected:
        terms.append(c.tau1 + c.tau2)
    return terms


def _el_wheel(c, corrected, wheel: int):
    other = c.phi2dot if wheel == 0 else c.phi1dot
    tau = c.tau1 if wheel == 0 else c.tau2
    sign = -1.0 if wheel == 0 else 1.0  # printed: -2 ... phi2_dot for phi1, +2 ... phi1_dot for phi2
    yaw = c.r / c.d * (c.phi2dot - c.phi1dot)
    if corrected:
        coupling = -sign * c.r**2 / c.d * c.m_b * c.b * sin_alpha(c) * yaw * other
    else:
        coupling = sign * 2.0 * c.m_b * c.b * c.r**2 / c.d * sin_alpha(c) * yaw * other
    return [_lc_momentum_rate(c, corrected, 1 + wheel), -coupling, -tau]


@entry(
    "euler_lagrange.phi1",
    depends_on=("track", "wheel_angles", "torque"),
    section=S2,
    label="euler_lagrange",
    title="equation of motion in phi1 (Case I)",
    printed=r"\frac{d}{dt} \left( \frac{\partial L_{c}}{\partial \dot{\phi}_{1}} \right) = - 2 m_{b}b \frac{r^{2}}{d} "
    r"\sin \alpha \left( \frac{r}{d} (\dot{\phi}_{2} - \dot{\phi}_{1}) \right) \dot{\phi}_{2} + \tau_{1}",
    corrected=r"\frac{d}{dt} \left( \frac{\partial L_{c}}{\partial \dot{\phi}_{1}} \right) = m_{b}b \frac{r^{2}}{d} "
    r"\sin \alpha \left( \frac{r}{d} (\dot{\phi}_{2} - \dot{\phi}_{1}) \right) \dot{\phi}_{2} + \tau_{1}\ "
    r"\text{with the corrected } L_c",
    dims="kg m^2 s^-2",
    has_inputs=True,
    diagnosis="the curvature term is exactly minus what the paper's own eq:2:2-3 give with its printed A and B "
    "(a sign slip), and twice too large (the printed A misses 1/2); and L_c is wrong",
    notes=_EL_NOTE,
)
def _el_phi1(c, corrected):
    return _el_wheel(c, corrected, 0)


@entry(
    "euler_lagrange.phi2",
    depends_on=("track", "wheel_angles", "torque"),
    section=S2,
    label="euler_lagrange",
    title="equation of motion in phi2 (Case I)",
    printed=r"\frac{d}{dt} \left( \frac{\partial L_{c}}{\partial \dot{\phi}_{2}} \right) = 2 m_{b}b \frac{r^{2}}{d} "
    r"\sin \alpha \left( \frac{r}{d} (\dot{\phi}_{2} - \dot{\phi}_{1}) \right) \dot{\phi}_{1} + \tau_{2}",
    corrected=r"\frac{d}{dt} \left( \frac{\partial L_{c}}{\partial \dot{\phi}_{2}} \right) = - m_{b}b \frac{r^{2}}{d} "
    r"\sin \alpha \left( \frac{r}{d} (\dot{\phi}_{2} - \dot{\phi}_{1}) \right) \dot{\phi}_{1} + \tau_{2}\ "
    r"\text{with the corrected } L_c",
    dims="kg m^2 s^-2",
    has_inputs=True,
    diagnosis="the curvature term is exactly minus what the paper's own eq:2:2-3 give with its printed A and B "
    "(a sign slip), and twice too large (the printed A misses 1/2); and L_c is wrong",
    notes=_EL_NOTE,
)
def _el_phi2(c, corrected):
    return _el_wheel(c, corrected, 1)
