"""Every paper entry's expected verdicts, worked by hand (the reasons are written next to them)."""

from __future__ import annotations

from itertools import product

from wip_pin.paper import ALL_READINGS, Reading


def readings(track="*", wheels="*", torque="*"):
    """The set of readings matching a pattern ("*" for any value; tuples allowed)."""

    def values(pattern, options):
        if pattern == "*":
            return options
        return pattern if isinstance(pattern, tuple) else (pattern,)

    return {
        Reading(t, w, q)
        for t, w, q in product(
            values(track, ("full", "half")),
            values(wheels, ("absolute", "relative")),
            values(torque, ("zero", "random", "random-no-reaction")),
        )
    }


ALL = set(ALL_READINGS)


NONE: set = set()


FULL = readings(track="full")  # d is the track width


HALF = readings(track="half")  # d is half the track


ABS = readings(wheels="absolute")  # the paper's equations use absolute wheel angles


ZERO = readings(torque="zero")  # printed forms without inputs hold only without torque


EXPECTED = {
    # contact points at +-d/2 across the heading: d is the full track; no velocities involved
    "wheel_constraint.contact_points": FULL,
    # rolling at r phi_dot: phi is the angle about the axle, absolute
    "wheel_constraint.left": ABS,
    "wheel_constraint.right": ABS,
    "wheel_constraint.lateral": ALL,
    # the axle midpoint moves at the mean wheel speed: the printed factor is twice too large
    "constraint_eqn1": NONE,
    "constraint_eqn2": NONE,
    # theta_dot = r (phi2_dot - phi1_dot) / track; alpha_dot cancels in the difference
    "constraint_eqn3": FULL,
    # printed A has the sign of s_dot + A r_dot = 0 (all rows), x, y also missing 1/2
    "constraint_matrix.x": NONE,
    "constraint_matrix.y": NONE,
    "constraint_matrix.theta": NONE,
    "ehresmann_connection.x": NONE,
    "ehresmann_connection.y": NONE,
    "ehresmann_connection.theta": FULL,
    # 2 m_W d^2: the wheel masses sit at track/2 -> d read as half-track; wheel spin needs absolute angles
    "lagrangian": HALF & ABS,
    "I_theta": HALF,
    "L_c.definition": NONE,
    "L_c": NONE,  # a_2 is wrong in every reading
    # r^2/(4 d^2) I_theta: with the track, theta_dot = r (...)/track gives r^2/track^2
    "L_c.a1": HALF,
    "L_c.a2": NONE,  # units differ
    "L_c.a3": HALF,
    # c = m_b b^2 + I_Byy: with relative angles pitching also spins the wheels
    "L_c.c": ABS,
    # general form without input: holds when the generalized force on alpha vanishes:
    # zero torque; absolute angles without reaction; relative angles with reaction (motor torques
    # act on the relative joint only)
    "eq:2:1": ZERO
    | readings(wheels="absolute", torque="random-no-reaction")
    | readings(wheels="relative", torque="random"),
    # the force on phi_i is tau_i in every reading with torque
    "eq:2:2": ZERO,
    "eq:2:3": ZERO,
    "curvature.formula": ALL,  # an identity of the bracket of the horizontal lifts
    # with relative angles the lift of d/dalpha moves the axle: B_alpha_phi != 0
    "curvature.zero": ABS,
    "curvature.phi1phi2": NONE,  # evaluated with the printed A (twice too large)
    "curvature.phi2phi1": NONE,
    "euler_lagrange.alpha": NONE,
    "euler_lagrange.phi1": NONE,
    "euler_lagrange.phi2": NONE,
    "case1.invariance": ALL,
    "case2.invariance": ALL,
    "case2.tangent_lift": NONE,  # cos(theta) for cos(theta_bar)
    "X1.case1": NONE,  # -sin(theta) d/dy
    "X2.case1": ABS,
    "X3.case1": NONE,  # signs swapped
    "D_q.case1": NONE,
    "S_q.case1": ALL,
    "reconstruction.case1": NONE,
    "case2.phi_sum": NONE,
    "case2.phi_mean": ABS,
    "case2.yaw_difference": NONE,
    "new_constraint.x": ABS,
    "new_constraint.y": ABS,
    "X1.case2": NONE,
    "X2.case2": ABS,
    "X3.case2": ALL,  # d/dtheta with phi fixed: the same vector in both conventions
    "S_q.case2": ALL,
    "generators.case2": ALL,
    "xi_Q.case2": ALL,
    "xi.case2": ALL,
    "body_velocity": ALL,
    "body_velocity.constraint": ABS,
    # f(alpha) mixes d as half-track (I_theta) and full track (wheel spin): no reading fits
    "lagrangian2": NONE,
    "L_c.case2": NONE,
    "momentum_1.covector": NONE,
    "momentum_1": ABS,  # uses phi_dot
    "momentum_2": NONE,
    "h": ALL,
    "f_alpha": NONE,
    # momentum rates without input: zero torque; only p2_rate uses phi_dot
    "p1_rate.expression": ZERO,
    "p1_rate": ZERO,
    "p2_rate.expression": ZERO,
    "p2_rate": ZERO & ABS,
    "momentum_dyn1": NONE,
    "momentum_dyn2": NONE,
    "theorem2.l_c": NONE,
    "theorem2.l": NONE,
    "theorem2.momenta": NONE,
    "claim1.momentum": NONE,
    "claim1.A": NONE,
    "claim1.Gamma": NONE,
    "nonholo_connection": NONE,
    "eqn:5": NONE,
    "theorem1.p1": NONE,
    "theorem1.sigma": NONE,
    "shape_dynamics_eqn": NONE,
    "eqn:8": NONE,
    "theorem1.l_Omega": NONE,
    "theorem1.constraint_space": ALL,
    "theorem1.l_c_Omega": NONE,
    "theorem1.l_c_p": NONE,
    "eqn:3.ad_star": NONE,
    "eqn:3.dl_dxi": NONE,
    "eqn:3.dA": ALL,
    "eqn:3": NONE,
    "eqn:6": NONE,
    "eqn:7": NONE,
    # with zero torque both sides of u = ... vanish
    "u1": ZERO,
    "u2": ZERO,
    "momentum_formula1": ALL,
    "general_moment": ZERO,
    "shape_dynamics": NONE,
    # (gh, q) read as printed is a point of G x Q whose configuration is q: Phi(g, Phi(h, q)) = q is false
    "appendix.action": NONE,
}
