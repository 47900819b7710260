"""Linearization about steady rolling: the rolling disc against sympy and the closed form, two methods.

sympy's ``test_linearize_rolling_disc_kane`` (sympy/physics/mechanics/tests/
test_linearize.py) linearizes the disc with Kane's method in its own
coordinates (yaw, lean, spin, contact position; three independent speeds):
an 8-state system. Ours is in Pinocchio's free-flyer coordinates restricted
to the contact manifold, also 8 states: the two are similar matrices, so
the traces of their powers (the coefficients of the characteristic
polynomial) must agree. Eigenvalues are not compared one by one: six of them
are zero in Jordan chains, where rounding of 1e-16 moves them by 1e-6.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from helpers.rolling_states import disc_state
from scipy.optimize import brentq

from wip_pin.engine.rolling import load_rolling_model
from wip_pin.engine.rolling.linearize import linearize
from wip_pin.exceptions import ChoiceError, ConstraintError

ROBOTS = Path(__file__).parent / "robots"
#: Agreement with the closed form, sympy and between methods [-].
LINEAR_AGREEMENT = 1e-9
#: Spin rates (in units of the critical spin) of the checks: stable and unstable.
SPIN_RATIOS = (0.3, 0.8, 1.5, 3.0)


@pytest.fixture(scope="module")
def disc():
    return load_rolling_model(ROBOTS / "rolling_disc.urdf")


def lean_lambda_squared(rm, spin: float, method: str = "richardson") -> float:
    """lambda^2 of the lean mode: with the other six eigenvalues zero, e2 = -lambda^2 = -tr(A^2)/2."""
    q0, v0 = disc_state(rm, 0.0, spin)
    A = linearize(rm, q0, v0, method=method).reduced_A
    return 0.5 * float(np.trace(A @ A))


def test_lean_dynamics_match_the_closed_form(disc):
    g, r = disc.gravity, disc.wheels[0].radius
    critical = math.sqrt(g / (3.0 * r))
    for ratio in SPIN_RATIOS:
        spin = ratio * critical
        expected = (4.0 * g / r - 12.0 * spin**2) / 5.0
        assert abs(lean_lambda_squared(disc, spin) - expected) <= LINEAR_AGREEMENT * 4.0 * g / r / 5.0


def test_critical_spin_is_sqrt_g_over_3r(disc):
    g, r = disc.gravity, disc.wheels[0].radius
    expected = math.sqrt(g / (3.0 * r))
    found = brentq(lambda spin: lean_lambda_squared(disc, spin), 0.5 * expected, 2.0 * expected, xtol=1e-14)
    assert abs(found - expected) <= LINEAR_AGREEMENT * expected


def test_the_two_methods_agree(disc):
    q0, v0 = disc_state(disc, 0.0, 2.0)
    richardson = linearize(disc, q0, v0, method="richardson")
    polynomial = linearize(disc, q0, v0, method="polynomial")
    assert np.max(np.abs(richardson.A - polynomial.A)) <= LINEAR_AGREEMENT * np.max(np.abs(richardson.A))
    assert np.max(np.abs(richardson.B - polynomial.B)) <= LINEAR_AGREEMENT * np.max(np.abs(richardson.B))


def test_the_manifold_tangent_is_invariant(disc):
    q0, v0 = disc_state(disc, 0.0, 2.0)
    lin = linearize(disc, q0, v0)
    T = lin.basis
    assert T.shape == (12, 8)  # 6 + 6 minus the height row (position) and the three velocity rows
    assert np.max(np.abs(lin.A @ T - T @ lin.reduced_A)) <= LINEAR_AGREEMENT * np.max(np.abs(lin.A))


def test_a_motion_that_is_not_steady_is_refused(disc):
    q0, v0 = disc_state(disc, 0.2, 2.0)  # leaning but not turning: it falls
    with pytest.raises(ConstraintError, match="not a steady motion"):
        linearize(disc, q0, v0)
    with pytest.raises(ChoiceError):
        linearize(disc, *disc_state(disc, 0.0, 2.0), method="euler")


def sympy_rolling_disc_matrices(spins: tuple[float, ...]) -> list[np.ndarray]:
    """sympy's rolling disc (the construction of test_linearize_rolling_disc_kane), A at m = r = g = 1.

    One symbolic linearization (the spin rate q3' stays a symbol), evaluated at each spin rate.
    """
    from sympy import Matrix, cos, sin, solve, symbols
    from sympy.physics.mechanics import (
        KanesMethod,
        Point,
        ReferenceFrame,
        RigidBody,
        cross,
        dot,
        dynamicsymbols,
        inertia,
    )

    t, r, m, g = symbols("t r m g")
    q1, q2, q3, q4, q5, q6 = q = dynamicsymbols("q1:7")
    q1d, q2d, q3d, q4d, q5d, q6d = qd = [qi.diff(t) for qi in q]
    u1, u2, u3, u4, u5, u6 = dynamicsymbols("u1:7")
    u1d, u2d, u3d, u4d, u5d, u6d = [ui.diff(t) for ui in (u1, u2, u3, u4, u5, u6)]
    N = ReferenceFrame("N")
    NO = Point("NO")
    A = N.orientnew("A", "Axis", [q1, N.z])
    B = A.orientnew("B", "Axis", [q2, A.x])
    C = B.orientnew("C", "Axis", [q3, B.y])
    CO = NO.locatenew("CO", q4 * N.x + q5 * N.y + q6 * N.z)
    w_c_n_qd = C.ang_vel_in(N)
    w_b_n_qd = B.ang_vel_in(N)
    C.set_ang_vel(N, u1 * B.x + u2 * B.y + u3 * B.z)
    v_co_n_qd = CO.pos_from(NO).dt(N)
    CO.set_vel(N, u4 * C.x + u5 * C.y + u6 * C.z)
    P = CO.locatenew("P", r * B.z)
    P.v2pt_theory(CO, N, C)
    f_c = Matrix([q6 - dot(CO.pos_from(P), N.z)])
    f_v = Matrix([dot(P.vel(N), uv) for uv in C])
    kindiffs = Matrix([dot(w_c_n_qd - C.ang_vel_in(N), uv) for uv in B] + [dot(v_co_n_qd - CO.vel(N), uv) for uv in N])
    qdots = solve(kindiffs, qd)
    B.set_ang_vel(N, w_b_n_qd.subs(qdots))
    C.set_ang_acc(N, C.ang_vel_in(N).dt(B) + cross(B.ang_vel_in(N), C.ang_vel_in(N)))
    I_C_CO = inertia(C, m * r**2 / 4, m * r**2 / 2, m * r**2 / 4)
    disc_body = RigidBody("Disc", CO, C, m, (I_C_CO, CO))
    KM = KanesMethod(
        N,
        [q1, q2, q3, q4, q5],
        [u1, u2, u3],
        kd_eqs=kindiffs,
        q_dependent=[q6],
        configuration_constraints=f_c,
        u_dependent=[u4, u5, u6],
        velocity_constraints=f_v,
    )
    KM.kanes_equations([disc_body], [(CO, m * g * A.z)])
    linearizer = KM.to_linearizer()
    q_op = {q6: -r * cos(q2)}
    u_op = {
        u1: 0,
        u2: sin(q2) * q1d + q3d,
        u3: cos(q2) * q1d,
        u4: -r * (sin(q2) * q1d + q3d) * cos(q3),
        u5: 0,
        u6: -r * (sin(q2) * q1d + q3d) * sin(q3),
    }
    qd_op = {q2d: 0, q4d: -r * (sin(q2) * q1d + q3d) * cos(q1), q5d: -r * (sin(q2) * q1d + q3d) * sin(q1), q6d: 0}
    ud_op = {
        u1d: 4 * g * sin(q2) / (5 * r) + sin(2 * q2) * q1d**2 / 2 + 6 * cos(q2) * q1d * q3d / 5,
        u2d: 0,
        u3d: 0,
        u4d: r * (sin(q2) * sin(q3) * q1d * q3d + sin(q3) * q3d**2),
        u5d: r * (4 * g * sin(q2) / (5 * r) + sin(2 * q2) * q1d**2 / 2 + 6 * cos(q2) * q1d * q3d / 5),
        u6d: -r * (sin(q2) * cos(q3) * q1d * q3d + cos(q3) * q3d**2),
    }
    A_matrix, _ = linearizer.linearize(op_point=[q_op, u_op, qd_op, ud_op], A_and_B=True)
    spin_rate = symbols("spin_rate")  # q3' as a plain symbol: substituting q3 = 0 must leave it alone
    upright = A_matrix.subs(q3d, spin_rate).subs({q1d: 0, q2: 0, m: 1, r: 1, g: 1, q1: 0, q3: 0})
    return [np.array(upright.subs(spin_rate, spin).evalf(), dtype=float) for spin in spins]


@pytest.mark.slow
def test_the_unit_disc_matches_sympy_kane_linearization():
    unit = load_rolling_model(ROBOTS / "unit_disc.urdf", gravity=1.0)
    spins = (0.3, 1.2)  # below and above the critical spin 1/sqrt(3)
    for spin, theirs in zip(spins, sympy_rolling_disc_matrices(spins), strict=True):
        q0, v0 = disc_state(unit, 0.0, spin)
        ours = linearize(unit, q0, v0).reduced_A
        assert ours.shape == theirs.shape == (8, 8)
        for k in range(1, 9):
            a, b = np.trace(np.linalg.matrix_power(ours, k)), np.trace(np.linalg.matrix_power(theirs, k))
            scale = max(1.0, float(np.max(np.abs(np.linalg.eigvals(theirs)))) ** k)
            assert abs(a - b) <= LINEAR_AGREEMENT * scale


def test_analytic_derivatives_agree_with_richardson(disc):
    """Pinocchio's RNEA derivatives through the KKT system (implicit function theorem) against differences."""
    q0, v0 = disc_state(disc, 0.0, 2.0)
    richardson = linearize(disc, q0, v0, method="richardson")
    analytic = linearize(disc, q0, v0, method="analytic")
    assert np.max(np.abs(richardson.A - analytic.A)) <= LINEAR_AGREEMENT * np.max(np.abs(richardson.A))
    assert np.max(np.abs(richardson.B - analytic.B)) <= LINEAR_AGREEMENT * np.max(np.abs(richardson.B))


def test_a_cart_rolling_straight_on_a_planar_root_is_neutral():
    """A differential-drive cart at 1 m/s: a steady motion whose linear system has only zero eigenvalues."""
    cart = load_rolling_model(ROBOTS / "cart.urdf", root="planar")
    model = cart.model
    q0 = pin.neutral(model)
    v0 = np.zeros(model.nv)
    v0[0] = 1.0  # forward [m/s]
    for wheel in cart.wheels:
        v0[model.joints[wheel.joint_id].idx_v] = 1.0 / wheel.radius  # axles along +y: rolling forward
    systems = [linearize(cart, q0, v0, method=method) for method in ("richardson", "polynomial", "analytic")]
    for other in systems[1:]:
        assert np.max(np.abs(other.A - systems[0].A)) <= LINEAR_AGREEMENT * max(1.0, np.max(np.abs(systems[0].A)))
    assert systems[0].basis.shape[1] == 2 * model.nv - cart.rank  # no height rows on a planar root
    assert np.max(np.abs(systems[0].eigenvalues())) < 1e-6  # a Jordan block at zero: rounding moves it by ~sqrt(eps)
