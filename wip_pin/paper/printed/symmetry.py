r"""Entries of section 3 about the symmetry groups.

actions, invariance, generators of D, the orbit directions in D (Case I: SE(2); Case II: SE(2) x
S^1).
"""

from __future__ import annotations

import numpy as np

from wip_pin.paper.printed.calculus import COMPLEX_STEP
from wip_pin.paper.printed.entry import entry, shared_expression, true
from wip_pin.paper.printed.section2_kinematics import printed_connection
from wip_pin.paper.printed.symbols import cos_theta, sin_theta

cos, sin = np.cos, np.sin

C1 = "3 Case I: SE(2)"
C2 = "3 Case II: SE(2) x S^1"

_ROWS = ("left", "right", "lateral")


# -- group actions ---------------------------------------------------------------------------


def printed_action(x, y, theta, phi1, phi2, group, with_phi: bool):
    """The paper's action of (x_bar, y_bar, theta_bar[, phi_bar]) on (x, y, theta, alpha, phi1, phi2).

    Case II acts on phi = (phi1 + phi2)/2 by phi + phi_bar: both wheels turn by phi_bar.
    """
    xb, yb, tb, pb = group[:, 0], group[:, 1], group[:, 2], group[:, 3]
    shift = pb if with_phi else 0.0
    cos_tb, sin_tb = cos(tb), sin(tb)
    return (
        x * cos_tb - y * sin_tb + xb,
        x * sin_tb + y * cos_tb + yb,
        theta + tb,
        phi1 + shift,
        phi2 + shift,
    )


def _invariance(c, with_phi: bool):
    kinetic, potential, rows = c.moved_by_g2 if with_phi else c.moved_by_g1
    out = {"lagrangian": [true(kinetic - potential), true(-c.true_lagrangian_free)]}
    for row, terms in zip(_ROWS, rows, strict=True):
        out[f"distribution.{row}"] = [true(term) for term in terms]
    return out


_INVARIANCE_DIMS = {"lagrangian": "kg m^2 s^-2", **{f"distribution.{r}": "m s^-1" for r in _ROWS}}


@entry(
    "case1.invariance",
    depends_on=(),
    section=C1,
    title="L and D invariant under the SE(2) action",
    printed=r"(x,y,\theta, \alpha, \phi_{1}, \phi_{2}) \longmapsto (x \cos \bar{\theta} - y \sin \bar{\theta} +"
    r" \bar{x}, "
    r"x \sin \bar{\theta} + y \cos \bar{\theta} + \bar{y}, \theta + \bar{\theta}, \alpha, \phi_{1}, \phi_{2})",
    dims=_INVARIANCE_DIMS,
    diagnosis="holds: Pinocchio's L and D are unchanged by the printed action",
    explicit=False,
    notes="States moved by the printed action (velocities by its exact derivative); Pinocchio evaluates T, V and "
    "the rolling constraints there.",
)
def _case1_invariance(c, corrected):
    return _invariance(c, with_phi=False)


@entry(
    "case2.invariance",
    depends_on=(),
    section=C2,
    title="L and D invariant under the SE(2) x S^1 action",
    printed=r"\Phi:(x,y,\theta, \alpha, \phi) \longmapsto (x \cos \bar{\theta} - y \sin \bar{\theta} + \bar{x}, "
    r"x \sin \bar{\theta} + y \cos \bar{\theta} + \bar{y}, \theta + \bar{\theta}, \alpha, \phi + \bar{\phi})",
    dims=_INVARIANCE_DIMS,
    diagnosis="holds",
    explicit=False,
    notes="phi + phi_bar turns both wheels by phi_bar.",
)
def _case2_invariance(c, corrected):
    return _invariance(c, with_phi=True)


@entry(
    "case2.tangent_lift",
    depends_on=("wheel_angles",),
    section=C2,
    title="tangent lift of the SE(2) x S^1 action",
    printed=r"(\dot{x}\cos \bar{\theta} - \dot{y}\sin \bar{\theta}, \dot{x}\sin \bar{\theta} + \dot{y}\cos \theta, "
    r"\dot{\theta},\dot{\alpha},\dot{\phi})",
    corrected=r"(\dot{x}\cos \bar{\theta} - \dot{y}\sin \bar{\theta}, \dot{x}\sin \bar{\theta} + \dot{y}\cos "
    r"\bar{\theta}, \dot{\theta},\dot{\alpha},\dot{\phi})",
    dims={"x_dot": "m s^-1", "y_dot": "m s^-1", "theta_dot": "s^-1", "alpha_dot": "s^-1", "phi_dot": "s^-1"},
    diagnosis="typo: cos(theta) for cos(theta_bar) in the y component",
    explicit=False,
    notes="Truth: the exact derivative (complex step) of the printed action.",
)
def _tangent_lift(c, corrected):
    group = c.group
    tb = group[:, 2]
    h = COMPLEX_STEP
    stepped = printed_action(
        c.x + 1j * h * c.xdot,
        c.y + 1j * h * c.ydot,
        c.theta + 1j * h * c.thetadot,
        c.phi1 + 1j * h * c.phi1dot,
        c.phi2 + 1j * h * c.phi2dot,
        group,
        True,
    )
    rates = [np.imag(s) / h for s in stepped]
    y_term = c.ydot * cos(tb) if corrected else c.ydot * cos_theta(c)
    return {
        "x_dot": [c.xdot * cos(tb) - c.ydot * sin(tb), true(-rates[0])],
        "y_dot": [c.xdot * sin(tb) + y_term, true(-rates[1])],
        "theta_dot": [c.thetadot, true(-rates[2])],
        "alpha_dot": [c.alphadot, true(-c.alphadot)],
        "phi_dot": [c.phidot, true(-0.5 * (rates[3] + rates[4]))],
    }


# -- vector fields spanning D ---------------------------------------------------------------


def _membership(c, field, unit):
    """Rolling-constraint residual of a vector field (6 paper-coordinate components) times a unit rate."""
    forms = c.true_constraint_forms
    out = {}
    for i, row in enumerate(_ROWS):
        out[row] = [forms[:, i, j] * field[j] * unit for j in range(6)]
    return out


def _field_membership(c, corrected, which: str):
    """:func:`_membership` of X1 (with a unit speed), X2 or X3 (with a unit rate), case1 (X1-X3.case1, D_q.case1)."""
    return {"X1": _x1_membership, "X2": _x2_membership, "X3": _x3_membership}[which](c, corrected)


@shared_expression("wheel_angles")
def _x1_membership(c, corrected):
    return _membership(c, _x1_case1(c, corrected), c.speed_unit)


@shared_expression("wheel_angles")
def _x2_membership(c, corrected):
    return _membership(c, _x2(c, corrected), c.rate_unit)


@shared_expression("track", "wheel_angles")
def _x3_membership(c, corrected):
    return _membership(c, _x3_case1(c, corrected), c.rate_unit)


def _x1_case1(c, corrected):
    sign = 1.0 if corrected else -1.0
    one = 1.0 + 0.0 * c.theta
    return [cos_theta(c), sign * sin_theta(c), 0.0 * one, 0.0 * one, one / c.r, one / c.r]


def _x3_case1(c, corrected):
    one = 1.0 + 0.0 * c.theta
    k = -c.d / (2.0 * c.r) if corrected else c.d / c.r
    return [0.0 * one, 0.0 * one, one, 0.0 * one, k * one, -k * one]


def _x2(c, corrected):
    one = 1.0 + 0.0 * c.theta
    return [0.0 * one, 0.0 * one, 0.0 * one, one, 0.0 * one, 0.0 * one]


_MEMBER_DIMS = dict.fromkeys(_ROWS, "m s^-1")


@entry(
    "X1.case1",
    depends_on=("wheel_angles",),
    section=C1,
    title="X1 lies in D",
    printed=r"X_{1} = \cos \theta \frac{\partial}{\partial x} - \sin \theta \frac{\partial}{\partial y} + \frac{1}{r} "
    r"\frac{\partial}{\partial \phi_{1}} + \frac{1}{r} \frac{\partial}{\partial \phi_{2}}",
    corrected=r"X_{1} = \cos \theta \frac{\partial}{\partial x} + \sin \theta \frac{\partial}{\partial y} +"
    r" \frac{1}{r} "
    r"\frac{\partial}{\partial \phi_{1}} + \frac{1}{r} \frac{\partial}{\partial \phi_{2}}",
    dims=_MEMBER_DIMS,
    diagnosis="sign of the d/dy component: moving along the heading is cos(theta) d/dx + sin(theta) d/dy",
    notes="Tested against Pinocchio's rolling constraint one-forms; X1 is scaled by a unit speed.",
)
def _x1(c, corrected):
    return _field_membership(c, corrected, "X1")


@entry(
    "X2.case1",
    depends_on=("wheel_angles",),
    section=C1,
    title="X2 lies in D",
    printed=r"X_{2} = \frac{\partial}{\partial \alpha}",
    dims=_MEMBER_DIMS,
    diagnosis="holds with absolute wheel angles (pitching with the wheels held relative to the body rolls the robot)",
)
def _x2_entry(c, corrected):
    return _field_membership(c, corrected, "X2")


@entry(
    "X3.case1",
    depends_on=("track", "wheel_angles"),
    section=C1,
    title="X3 lies in D",
    printed=r"X_{3} = \frac{\partial}{\partial \theta} + \frac{d}{r} \frac{\partial}{\partial \phi_{1}} - \frac{d}{r} "
    r"\frac{\partial}{\partial \phi_{2}}",
    corrected=r"X_{3} = \frac{\partial}{\partial \theta} - \frac{d}{2r} \frac{\partial}{\partial \phi_{1}} +"
    r" \frac{d}{2r} "
    r"\frac{\partial}{\partial \phi_{2}}",
    dims=_MEMBER_DIMS,
    diagnosis="turning in place counter-clockwise rolls the left wheel back: the signs are swapped, and the "
    "magnitude is d/(2r) with the full track",
)
def _x3(c, corrected):
    return _field_membership(c, corrected, "X3")


@entry(
    "D_q.case1",
    depends_on=("track", "wheel_angles"),
    section=C1,
    title="D = span{X1, X2, X3}",
    printed=r"\mathcal{D}_{q} = \mbox{span} \lbrace X_{1}, X_{2}, X_{3} \rbrace",
    corrected=r"\mathcal{D}_{q} = \mbox{span} \lbrace X_{1}, X_{2}, X_{3} \rbrace\ \text{with the corrected } X_1, X_3",
    dims={f"X{k}.{row}": "m s^-1" for k in (1, 2, 3) for row in _ROWS},
    diagnosis="X1 and X3 are not in D (see X1.case1, X3.case1); the three fields are independent",
)
def _dq_case1(c, corrected):
    out = {}
    for k in (1, 2, 3):  # X1 with the speed unit, X2 and X3 with the rate unit, as in X1-X3.case1
        for row, terms in _field_membership(c, corrected, f"X{k}").items():
            out[f"X{k}.{row}"] = terms
    return out


@entry(
    "S_q.case1",
    depends_on=("wheel_angles",),
    section=C1,
    title="D meets the SE(2) orbit directions only in 0",
    printed=r"\mathcal{S}_{q}=\mathcal{D}_{q} \cap T_{q}\mbox{Orb}(q) = \lbrace 0 \rbrace",
    dims="1",
    diagnosis="holds: dim(D n T Orb) = 0",
    explicit=False,
    notes="Residual: the dimension of the intersection computed from Pinocchio's D, minus the printed one.",
)
def _sq_case1(c, corrected):
    dimension = c.true_orbit_intersection_case1
    return [true(dimension), 0.0 * dimension]


@entry(
    "reconstruction.case1",
    depends_on=("track", "wheel_angles"),
    section=C1,
    title="reconstruction s_dot = -A r_dot",
    printed=r"\dot{s} = - A(s,r)\dot{r}",
    corrected=r"\dot{s} = - A(s,r)\dot{r}\ \text{with the corrected } A \text{ (ehresmann\_connection)}",
    dims={"x": "m s^-1", "y": "m s^-1", "theta": "s^-1"},
    diagnosis="with the printed A the x, y rates are twice too large (missing 1/2)",
)
def _reconstruction_case1(c, corrected):
    A = printed_connection(c, corrected)
    rates = (c.alphadot, c.phi1dot, c.phi2dot)
    out = {}
    for row, (name, sdot) in enumerate((("x", c.xdot), ("y", c.ydot), ("theta", c.thetadot))):
        out[name] = [sdot] + [A[row][k] * rates[k] for k in range(3)]
    return out


# -- Case II coordinates -------------------------------------------------------------------------


@entry(
    "case2.phi_sum",
    depends_on=("wheel_angles",),
    section=C2,
    title="phi = phi1 + phi2 gives the forward distance r phi",
    printed=r"q=(x,y,\theta, \alpha, \phi = \phi_{1} + \phi_{2}),\ \text{forward distance } r \phi",
    corrected=r"\phi = \frac{\phi_{1} + \phi_{2}}{2},\ \text{forward distance } r \phi",
    dims="m s^-1",
    diagnosis="phi is defined twice: as phi1 + phi2 here and as (phi1 + phi2)/2 two lines later; only the mean "
    "gives the distance r phi",
)
def _phi_sum(c, corrected):
    k = 0.5 if corrected else 1.0
    return [true(c.xi1), -c.r * k * (c.phi1dot + c.phi2dot)]


@entry(
    "case2.phi_mean",
    depends_on=("wheel_angles",),
    section=C2,
    title="phi_dot = (phi1_dot + phi2_dot)/2 gives the forward velocity r phi_dot",
    printed=r"\dot{\phi} = \left( \frac{\dot{\phi}_{1} + \dot{\phi}_{2}}{2} \right),\ \text{forward velocity } r"
    r" \dot{\phi}",
    dims="m s^-1",
    diagnosis="holds with absolute wheel angles",
)
def _phi_mean(c, corrected):
    return [true(c.xi1), -c.r * c.phidot]


@entry(
    "case2.yaw_difference",
    depends_on=("track", "wheel_angles"),
    section=C2,
    title="the wheel-angle difference represents the yaw",
    printed=r"\alpha = \phi_{1} - \phi_{2}\ \text{(the yaw angle)}",
    corrected=r"\theta = \frac{r}{d}(\phi_{2} - \phi_{1}) + \text{const}",
    dims="s^-1",
    diagnosis="the symbol alpha (the pitch) is reused, and the yaw is (r/d)(phi2 - phi1), not phi1 - phi2",
    notes="Read as theta = phi1 - phi2 (its rate form is tested).",
)
def _yaw_difference(c, corrected):
    if corrected:
        return [c.thetadot, -c.r / c.d * (c.phi2dot - c.phi1dot)]
    return [c.thetadot, -(c.phi1dot - c.phi2dot)]


@entry(
    "new_constraint.x",
    depends_on=("wheel_angles",),
    section=C2,
    label="new_constraint",
    title="Case II rolling constraint, x",
    printed=r"\dot{x} - r \cos \theta \dot{\phi} =0",
    dims="m s^-1",
    diagnosis="holds with phi the mean absolute wheel angle",
)
def _new_constraint_x(c, corrected):
    return [c.xdot, -c.r * cos_theta(c) * c.phidot]


@entry(
    "new_constraint.y",
    depends_on=("wheel_angles",),
    section=C2,
    label="new_constraint",
    title="Case II rolling constraint, y",
    printed=r"\dot{y} - r \sin \theta \dot{\phi} =0",
    dims="m s^-1",
    diagnosis="holds with phi the mean absolute wheel angle",
)
def _new_constraint_y(c, corrected):
    return [c.ydot, -c.r * sin_theta(c) * c.phidot]


def _five_to_w(c, field5):
    """(x_dot, y_dot, theta_dot, alpha_dot, phi_dot) -> (alpha_dot, xi1, xi2, xi3, xi4)."""
    xd, yd, thd, ald, phd = field5
    return [ald, cos_theta(c) * xd + sin_theta(c) * yd, -sin_theta(c) * xd + cos_theta(c) * yd, thd, phd]


def _membership_case2(c, field5, unit):
    w = _five_to_w(c, field5)
    AW = c.true_case2_constraint_forms  # (3, 5)
    return {row: [AW[i, k] * w[k] * unit for k in range(5)] for i, row in enumerate(_ROWS)}


def _x1_case2(c, corrected):
    sign = 1.0 if corrected else -1.0
    one = 1.0 + 0.0 * c.theta
    return [cos_theta(c), sign * sin_theta(c), 0.0 * one, 0.0 * one, one / c.r]


@entry(
    "X1.case2",
    depends_on=("wheel_angles",),
    section=C2,
    title="X1 (Case II) lies in D",
    printed=r"X_{1} = \cos \theta \frac{\partial}{\partial x} - \sin \theta \frac{\partial}{\partial y} + \frac{1}{r} "
    r"\frac{\partial}{\partial \phi}",
    corrected=r"X_{1} = \cos \theta \frac{\partial}{\partial x} + \sin \theta \frac{\partial}{\partial y} +"
    r" \frac{1}{r} "
    r"\frac{\partial}{\partial \phi}",
    dims=_MEMBER_DIMS,
    diagnosis="sign of the d/dy component (as X1.case1)",
    notes="On the 5-D Case II space (x, y, theta, alpha, phi), embedded in Q with the yaw-wheel relation of D.",
)
def _x1_c2(c, corrected):
    return _membership_case2(c, _x1_case2(c, corrected), c.speed_unit)


@entry(
    "X2.case2",
    depends_on=("wheel_angles",),
    section=C2,
    title="X2 (Case II) lies in D",
    printed=r"X_{2} = \frac{\partial}{\partial \alpha}",
    dims=_MEMBER_DIMS,
    diagnosis="holds with absolute wheel angles",
)
def _x2_c2(c, corrected):
    one = 1.0 + 0.0 * c.theta
    return _membership_case2(c, [0 * one, 0 * one, 0 * one, one, 0 * one], c.rate_unit)


@entry(
    "X3.case2",
    depends_on=("wheel_angles",),
    section=C2,
    title="X3 (Case II) lies in D",
    printed=r"X_{3} = \frac{\partial}{\partial \theta}",
    dims=_MEMBER_DIMS,
    diagnosis="holds: with phi fixed, turning counter-rotates the wheels as D requires",
)
def _x3_c2(c, corrected):
    one = 1.0 + 0.0 * c.theta
    return _membership_case2(c, [0 * one, 0 * one, one, 0 * one, 0 * one], c.rate_unit)


@entry(
    "S_q.case2",
    depends_on=("wheel_angles",),
    section=C2,
    title="D meets the orbit directions in span{r-rolling, yaw}",
    printed=r"\mathcal{S}_{q} = \mathcal{D}_{q} \cap T_{q}\mbox{Orb}(q) = \lbrace \cos \theta"
    r" \frac{\partial}{\partial x} "
    r"+ \sin \theta \frac{\partial}{\partial y} + \frac{1}{r} \frac{\partial}{\partial \phi}, \quad \frac{\partial}"
    r"{\partial \theta } \rbrace",
    dims={**{f"rolling.{r}": "m s^-1" for r in _ROWS}, **{f"yaw.{r}": "m s^-1" for r in _ROWS}, "dimension": "1"},
    diagnosis="holds: both fields are in D and in the orbit directions, and the intersection has dimension 2",
)
def _sq_case2(c, corrected):
    one = 1.0 + 0.0 * c.theta
    rolling = _membership_case2(c, [cos_theta(c), sin_theta(c), 0 * one, 0 * one, one / c.r], c.speed_unit)
    yaw = _membership_case2(c, [0 * one, 0 * one, one, 0 * one, 0 * one], c.rate_unit)
    out = {f"rolling.{k}": v for k, v in rolling.items()}
    out.update({f"yaw.{k}": v for k, v in yaw.items()})
    dimension = c.true_case2_orbit_intersection  # on the 5-D space (orbit: every direction but alpha)
    out["dimension"] = [true(dimension + 0.0 * c.theta), -2.0 + 0.0 * c.theta]
    return out


def _generator_fields(c):
    """Printed generators (1,0,0,0)_Q ... (0,0,0,1)_Q on (x, y, theta, alpha, phi)."""
    one = 1.0 + 0.0 * c.theta
    zero = 0.0 * one
    return (
        (one, zero, zero, zero, zero),
        (zero, one, zero, zero, zero),
        (-c.y, c.x, one, zero, zero),
        (zero, zero, zero, zero, one),
    )


def _action_generators(c):
    """d/dt Phi(exp(t xi), q) at t = 0 for the four basis elements (exact, complex step)."""
    n = c.theta.shape[0]
    h = COMPLEX_STEP
    out = []
    for k in range(4):
        group = np.zeros((n, 4), dtype=complex)
        group[:, k] = 1j * h
        x, y, theta, phi1, phi2 = printed_action(c.x, c.y, c.theta, c.phi1, c.phi2, group, True)
        out.append(
            (np.imag(x) / h, np.imag(y) / h, np.imag(theta) / h, 0.0 * c.theta, np.imag(0.5 * (phi1 + phi2)) / h)
        )
    return out


_COORDS5 = ("x", "y", "theta", "alpha", "phi")


@entry(
    "generators.case2",
    depends_on=("wheel_angles",),
    section=C2,
    title="infinitesimal generators of the SE(2) x S^1 action",
    printed=r"(1,0,0,0)_{Q}=\frac{\partial}{\partial x},\ (0,1,0,0)_{Q}=\frac{\partial}{\partial y},\ (0,0,1,0)_{Q}="
    r"-y \frac{\partial}{\partial x} + x \frac{\partial}{\partial y} + \frac{\partial}{\partial \theta},\ (0,0,0,1)_{Q}"
    r"= \frac{\partial}{\partial \phi}",
    dims={
        **{f"e{k}.{q}": "1" for k in (1, 2, 4) for q in _COORDS5},
        **{f"e3.{q}": ("m" if q in ("x", "y") else "1") for q in _COORDS5},
    },
    diagnosis="holds (for the printed action, whose rotation is about the world origin)",
    explicit=False,
    notes="Truth: the exact derivative of the printed action along exp(t xi), xi the four basis elements.",
)
def _generators(c, corrected):
    printed = _generator_fields(c)
    actual = _action_generators(c)
    out = {}
    for k in range(4):
        for j, q in enumerate(_COORDS5):
            out[f"e{k + 1}.{q}"] = [printed[k][j], true(-actual[k][j])]
    return out


_XIQ_DIMS = {f"xi{i}.{q}": ("m" if (i == 1 and q in ("x", "y")) else "1") for i in (1, 2) for q in _COORDS5}


@entry(
    "xi_Q.case2",
    depends_on=("wheel_angles",),
    section=C2,
    title="the sections (xi_1)_Q, (xi_2)_Q of S_q",
    printed=r"(\xi^{q}_{1})_{Q} = r \cos \theta \frac{\partial}{\partial x} + r \sin \theta \frac{\partial}{\partial"
    r" y} "
    r"+ \frac{\partial}{\partial \phi}, \quad (\xi^{q}_{2})_{Q} = \frac{\partial}{\partial \theta}",
    dims=_XIQ_DIMS,
    diagnosis="holds: they are the rolling and yaw directions of D with the pitch held",
    notes="Truth: the generators used for p1, p2 (Pinocchio's case2 basis columns).",
)
def _xi_q(c, corrected):
    one = 1.0 + 0.0 * c.theta
    zero = 0.0 * one
    printed = ((c.r * cos_theta(c), c.r * sin_theta(c), zero, zero, one), (zero, zero, one, zero, zero))
    actual = c.true_generators_5d
    out = {}
    for i in range(2):
        for j, q in enumerate(_COORDS5):
            out[f"xi{i + 1}.{q}"] = [printed[i][j], true(-actual[i][j])]
    return out


@entry(
    "xi.case2",
    depends_on=("wheel_angles",),
    section=C2,
    title="Lie algebra elements of the sections",
    printed=r"\xi^{q}_{1} = \left( r \cos \theta, r \sin \theta,0,1 \right) \mbox{ and } \xi^{q}_{2} = ( y, -x,1, 0 )",
    dims=_XIQ_DIMS,
    diagnosis="holds: sum_k xi^k (e_k)_Q gives the two sections",
    notes="Mapped to vector fields with the printed generators (generators.case2, which hold).",
)
def _xi(c, corrected):
    one = 1.0 + 0.0 * c.theta
    zero = 0.0 * one
    elements = ((c.r * cos_theta(c), c.r * sin_theta(c), zero, one), (c.y, -c.x, one, zero))
    fields = _generator_fields(c)
    actual = c.true_generators_5d
    out = {}
    for i in range(2):
        for j, q in enumerate(_COORDS5):
            value = sum(elements[i][k] * fields[k][j] for k in range(4))
            out[f"xi{i + 1}.{q}"] = [value, true(-actual[i][j])]
    return out


@entry(
    "body_velocity",
    depends_on=(),
    section=C2,
    title="body velocity xi = g^{-1} g_dot",
    printed=r"\begin{bmatrix} \xi_{1} \\ \xi_{2} \\ \xi_{3} \\ \xi_{4} \end{bmatrix} = \begin{bmatrix} \cos \theta"
    r" \dot{x} "
    r"+ \sin \theta \dot{y} \\ - \sin \theta \dot{x} + \cos \theta \dot{y} \\ \dot{\theta} \\ \dot{\phi} \end{bmatrix}",
    dims={"xi1": "m s^-1", "xi2": "m s^-1"},
    diagnosis="holds: Pinocchio's planar joint velocity is the body-frame SE(2) velocity",
    explicit=False,
    notes="x_dot, y_dot: the axle midpoint's world velocity from Pinocchio's frame kinematics; xi from the planar "
    "joint's velocity (xi3, xi4 are identities).",
)
def _body_velocity(c, corrected):
    axle = c.true_axle_velocity
    return {
        "xi1": [cos_theta(c) * axle[:, 0] + sin_theta(c) * axle[:, 1], true(-c.xi1)],
        "xi2": [-sin_theta(c) * axle[:, 0] + cos_theta(c) * axle[:, 1], true(-c.xi2)],
    }


@entry(
    "body_velocity.constraint",
    depends_on=("wheel_angles",),
    section=C2,
    title="rolling constraint in body velocity",
    printed=r"\xi_{1} = r\xi_{4}; \quad \quad \quad \xi_{2} = 0",
    dims={"xi1": "m s^-1", "xi2": "m s^-1"},
    diagnosis="holds with absolute wheel angles",
)
def _body_constraint(c, corrected):
    return {"xi1": [true(c.xi1), -c.r * c.xi4], "xi2": [true(c.xi2)]}
