r"""Entries of section 2 (System description): the rolling constraints and the Ehresmann connection.

wheel_constraint, constraint_eqn1..3, the constraint matrix A and the connection A^a_beta.
"""

from __future__ import annotations

import numpy as np

from wip_pin.paper.printed.entry import entry, true
from wip_pin.paper.printed.symbols import cos_theta, sin_theta

cos, sin = np.cos, np.sin
S2 = "2 System description"
# -- wheel_constraint ---------------------------------------------------------------


@entry(
    "wheel_constraint.contact_points",
    depends_on=("track",),
    section=S2,
    label="wheel_constraint",
    title="positions of the wheel contact points",
    printed=r"x_{L} = x - (d/2) \sin\theta,\ y_{L} = y + (d/2) \cos\theta,\ "
    r"x_{R} = x + (d/2) \sin\theta,\ y_{R} = y - (d/2) \cos\theta",
    dims="m",
    diagnosis="holds with d the track width",
)
def _contact_points(c, corrected):
    points = c.true_contact_points
    half = c.d / 2.0
    return {
        "x_L": [c.x - half * sin_theta(c), true(-points[:, 0, 0])],
        "y_L": [c.y + half * cos_theta(c), true(-points[:, 0, 1])],
        "x_R": [c.x + half * sin_theta(c), true(-points[:, 1, 0])],
        "y_R": [c.y - half * cos_theta(c), true(-points[:, 1, 1])],
    }


def _wheel_rolling(c, wheel: int):
    velocity = c.true_wheel_velocities[:, wheel, :]
    rate = c.phi1dot if wheel == 0 else c.phi2dot
    return [velocity[:, 0] * cos_theta(c), velocity[:, 1] * sin_theta(c), -c.r * rate]


@entry(
    "wheel_constraint.left",
    depends_on=("wheel_angles",),
    section=S2,
    label="wheel_constraint",
    title="left wheel rolls without slipping",
    printed=r"\dot{x}_{L} \cos \theta + \dot{y}_{L} \sin \theta = r \dot{\phi}_{1}",
    dims="m s^-1",
    diagnosis="holds with absolute wheel angles (the rolling rate is alpha_dot + phi1_dot_rel)",
    notes="x_L_dot, y_L_dot: the left wheel centre's velocity from Pinocchio (the contact point moves with it).",
)
def _wheel_left(c, corrected):
    return _wheel_rolling(c, 0)


@entry(
    "wheel_constraint.right",
    depends_on=("wheel_angles",),
    section=S2,
    label="wheel_constraint",
    title="right wheel rolls without slipping",
    printed=r"\dot{x}_{R} \cos \theta + \dot{y}_{R} \sin \theta = r \dot{\phi}_{2}",
    dims="m s^-1",
    diagnosis="holds with absolute wheel angles",
)
def _wheel_right(c, corrected):
    return _wheel_rolling(c, 1)


@entry(
    "wheel_constraint.lateral",
    depends_on=(),
    section=S2,
    label="wheel_constraint",
    title="no sideways slip at either wheel",
    printed=r"-\dot{x}_{L/R} \sin \theta + \dot{y}_{L/R} \cos \theta =0",
    dims="m s^-1",
    diagnosis="holds",
)
def _wheel_lateral(c, corrected):
    v = c.true_wheel_velocities
    return {
        "left": [-v[:, 0, 0] * sin_theta(c), v[:, 0, 1] * cos_theta(c)],
        "right": [-v[:, 1, 0] * sin_theta(c), v[:, 1, 1] * cos_theta(c)],
    }


# -- constraint_eqn1..3 ----------------------------------------------------------------


@entry(
    "constraint_eqn1",
    depends_on=("wheel_angles",),
    section=S2,
    label="constraint_eqn1",
    title="x rate from the wheel rates",
    printed=r"\dot{x} - r \cos \theta (\dot{\phi}_{1} + \dot{\phi}_{2}) =0",
    corrected=r"\dot{x} - \frac{r}{2} \cos \theta (\dot{\phi}_{1} + \dot{\phi}_{2}) =0",
    dims="m s^-1",
    diagnosis="missing factor 1/2: the axle midpoint moves at the mean of the two wheel speeds",
)
def _constraint_eqn1(c, corrected):
    k = 0.5 if corrected else 1.0
    return [c.xdot, -k * c.r * cos_theta(c) * (c.phi1dot + c.phi2dot)]


@entry(
    "constraint_eqn2",
    depends_on=("wheel_angles",),
    section=S2,
    label="constraint_eqn2",
    title="y rate from the wheel rates",
    printed=r"\dot{y} - r \sin \theta (\dot{\phi}_{1} + \dot{\phi}_{2})=0",
    corrected=r"\dot{y} - \frac{r}{2} \sin \theta (\dot{\phi}_{1} + \dot{\phi}_{2})=0",
    dims="m s^-1",
    diagnosis="missing factor 1/2 (as constraint_eqn1)",
)
def _constraint_eqn2(c, corrected):
    k = 0.5 if corrected else 1.0
    return [c.ydot, -k * c.r * sin_theta(c) * (c.phi1dot + c.phi2dot)]


@entry(
    "constraint_eqn3",
    depends_on=("track", "wheel_angles"),
    section=S2,
    label="constraint_eqn3",
    title="yaw rate from the wheel rates",
    printed=r"\dot{\theta} - \frac{r}{d} (\dot{\phi}_{2} - \dot{\phi}_{1})=0",
    dims="s^-1",
    diagnosis="holds with d the track width (either wheel-angle convention: alpha_dot cancels)",
)
def _constraint_eqn3(c, corrected):
    return [c.thetadot, -c.r / c.d * (c.phi2dot - c.phi1dot)]


def _printed_A(c, corrected):
    """The matrix A printed after constraint_eqn3 (rows x, y, theta; columns alpha, phi1, phi2)."""
    if corrected:  # the printed signs, the factor 1/2 added (read with s_dot + A r_dot = 0)
        k = 0.5 * c.r
        return [
            [0.0, -k * cos_theta(c), -k * cos_theta(c)],
            [0.0, -k * sin_theta(c), -k * sin_theta(c)],
            [0.0, c.r / c.d, -c.r / c.d],
        ]
    return [
        [0.0, -c.r * cos_theta(c), -c.r * cos_theta(c)],
        [0.0, -c.r * sin_theta(c), -c.r * sin_theta(c)],
        [0.0, c.r / c.d, -c.r / c.d],
    ]


def _matrix_row(c, corrected, row: int, rate):
    """s_dot - A r_dot as the text states it; the correction reads s_dot + A r_dot = 0."""
    A = _printed_A(c, corrected)[row]
    sign = 1.0 if corrected else -1.0
    return [rate, sign * A[0] * c.alphadot, sign * A[1] * c.phi1dot, sign * A[2] * c.phi2dot]


_MATRIX_LATEX = (
    r"\dot{s}^{a} - A_{\beta}^{a}\dot{r}^{\beta}=0,\ A = \begin{bmatrix} 0 & - r \cos \theta & - r \cos \theta \\ "
    r"0 & - r \sin \theta & - r \sin \theta \\ 0 & \frac{r}{d} & -\frac{r}{d} \end{bmatrix}"
)
_MATRIX_CORRECTED = (
    r"\dot{s}^{a} + A_{\beta}^{a}\dot{r}^{\beta}=0,\ A = \begin{bmatrix} 0 & - \frac{r}{2} \cos \theta & "
    r"- \frac{r}{2} \cos \theta \\ 0 & - \frac{r}{2} \sin \theta & - \frac{r}{2} \sin \theta \\ 0 & \frac{r}{d} & "
    r"-\frac{r}{d} \end{bmatrix}"
)
_MATRIX_DIAGNOSIS = (
    "the text's s_dot - A r_dot = 0 has the wrong sign for the printed A: the smallest fix is s_dot + A r_dot = 0 "
    "(the convention of ehresmann_connection, which the paper writes with the same symbol A), keeping every sign "
    "of A"
)


@entry(
    "constraint_matrix.x",
    depends_on=("track", "wheel_angles"),
    section=S2,
    title="constraint matrix A, x row",
    printed=_MATRIX_LATEX,
    corrected=_MATRIX_CORRECTED,
    dims="m s^-1",
    diagnosis=_MATRIX_DIAGNOSIS + ", and the factor 1/2 in the x, y rows (as constraint_eqn1-2)",
    notes="Unlabelled matrix after constraint_eqn3, read with the stated s_dot - A r_dot = 0.",
)
def _matrix_x(c, corrected):
    return _matrix_row(c, corrected, 0, c.xdot)


@entry(
    "constraint_matrix.y",
    depends_on=("track", "wheel_angles"),
    section=S2,
    title="constraint matrix A, y row",
    printed=_MATRIX_LATEX,
    corrected=_MATRIX_CORRECTED,
    dims="m s^-1",
    diagnosis=_MATRIX_DIAGNOSIS + ", and the factor 1/2 in the x, y rows (as constraint_eqn1-2)",
)
def _matrix_y(c, corrected):
    return _matrix_row(c, corrected, 1, c.ydot)


@entry(
    "constraint_matrix.theta",
    depends_on=("track", "wheel_angles"),
    section=S2,
    title="constraint matrix A, theta row",
    printed=_MATRIX_LATEX,
    corrected=_MATRIX_CORRECTED,
    dims="s^-1",
    diagnosis=_MATRIX_DIAGNOSIS + " (the theta row itself is right)",
)
def _matrix_theta(c, corrected):
    return _matrix_row(c, corrected, 2, c.thetadot)


# -- ehresmann_connection ---------------------------------------------------------------


def printed_connection(c, corrected):
    """A^a_beta of ehresmann_connection (rows x, y, theta; columns alpha, phi1, phi2)."""
    k = 0.5 * c.r if corrected else c.r
    zero = 0.0 * c.theta
    return [
        [zero, -k * cos_theta(c), -k * cos_theta(c)],
        [zero, -k * sin_theta(c), -k * sin_theta(c)],
        [zero, zero + c.r / c.d, zero - c.r / c.d],
    ]


def _connection_row(c, corrected, row: int):
    printed = printed_connection(c, corrected)[row]
    truth = c.true_ehresmann[:, row, :]
    names = ("alpha", "phi1", "phi2")
    return {name: [printed[k], true(-truth[:, k])] for k, name in enumerate(names)}


_CONNECTION_LATEX = (
    r"A_{\alpha}^{x} =0,\ A_{\phi_{1}}^{x}= - r \cos \theta,\ A_{\phi_{2}}^{x}= -r \cos \theta,\ "
    r"A_{\alpha}^{y} =0,\ A_{\phi_{1}}^{y}= - r \sin \theta,\ A_{\phi_{2}}^{y}= -r \sin \theta,\ "
    r"A_{\alpha}^{\theta} =0,\ A_{\phi_{1}}^{\theta}= \frac{r}{d},\ A_{\phi_{2}}^{\theta}= - \frac{r}{d}"
)
_CONNECTION_CORRECTED = (
    r"A_{\alpha}^{x} =0,\ A_{\phi_{1}}^{x}= A_{\phi_{2}}^{x}= -\frac{r}{2} \cos \theta,\ "
    r"A_{\alpha}^{y} =0,\ A_{\phi_{1}}^{y}= A_{\phi_{2}}^{y}= -\frac{r}{2} \sin \theta,\ "
    r"A_{\alpha}^{\theta} =0,\ A_{\phi_{1}}^{\theta}= \frac{r}{d},\ A_{\phi_{2}}^{\theta}= - \frac{r}{d}"
)
_CONNECTION_NOTE = "Truth: s_dot = -A r_dot on D, from the horizontal lifts of Pinocchio's distribution (case1 basis)."


@entry(
    "ehresmann_connection.x",
    depends_on=("track", "wheel_angles"),
    section=S2,
    label="ehresmann_connection",
    title="Ehresmann connection, x components",
    printed=_CONNECTION_LATEX,
    corrected=_CONNECTION_CORRECTED,
    dims="m",
    diagnosis="missing factor 1/2 (inherited from constraint_eqn1)",
    notes=_CONNECTION_NOTE,
)
def _connection_x(c, corrected):
    return _connection_row(c, corrected, 0)


@entry(
    "ehresmann_connection.y",
    depends_on=("track", "wheel_angles"),
    section=S2,
    label="ehresmann_connection",
    title="Ehresmann connection, y components",
    printed=_CONNECTION_LATEX,
    corrected=_CONNECTION_CORRECTED,
    dims="m",
    diagnosis="missing factor 1/2 (inherited from constraint_eqn2)",
    notes=_CONNECTION_NOTE,
)
def _connection_y(c, corrected):
    return _connection_row(c, corrected, 1)


@entry(
    "ehresmann_connection.theta",
    depends_on=("track", "wheel_angles"),
    section=S2,
    label="ehresmann_connection",
    title="Ehresmann connection, theta components",
    printed=_CONNECTION_LATEX,
    dims="1",
    diagnosis="holds with d the track width, in either wheel-angle convention (the yaw rate depends only on the "
    "difference of the wheel rates, in which alpha_dot cancels)",
    notes=_CONNECTION_NOTE,
)
def _connection_theta(c, corrected):
    return _connection_row(c, corrected, 2)
