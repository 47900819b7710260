"""The paper's Case II (SE(2) x S^1) equations, as corrected in docs/errata.md, written as a user's file.

Gajbhiye, Banavar & Delgado, "Symmetries in the wheeled inverted pendulum
mechanism": the reduced state (alpha, alpha_dot, p1, p2), the momenta, the
reconstruction, the momentum and shape equations (eqn:5-8), the constrained
and full Lagrangians, the rolling constraints and the linearization about
upright. Everything here holds: `wip-pin check --equations
examples/equations/paper_case2.py`.
"""

from wip_pin.equations import (
    I_Bxx,
    I_Byy,
    I_Bzz,
    I_Wyy,
    I_Wzz,
    accelerations,
    alpha,
    alpha_dot,
    b,
    constraints,
    conventions,
    cos,
    d,
    define,
    diff,
    dt,
    g,
    identity,
    kinetic_energy,
    lagrangian,
    linear_model,
    m_b,
    m_W,
    mass_matrix,
    momenta,
    p1,
    p2,
    phi1,
    phi2,
    r,
    sin,
    tau1,
    tau2,
    theta,
    theta_dot,
    v,
    x_dot,
    y_dot,
)

# The paper's conventions, as the errata found them: d is the track width, the wheel angles are absolute
# (measured about the axle from the heading frame), and the body takes the motors' reaction.
conventions(track="full", wheel_angles="absolute", torque="reaction", pitch="forward", wheel1="left")

phi = define("phi", (phi1 + phi2) / 2)  # mean wheel angle
h = define("h", (m_b + 2 * m_W) * r**2 + 2 * I_Wyy)
c = define("c", m_b * b**2 + I_Byy)
f = define("f", 2 * I_Wzz + I_Bzz * cos(alpha) ** 2 + m_W * d**2 / 2 + (I_Bxx + m_b * b**2) * sin(alpha) ** 2
           + d**2 / (2 * r**2) * I_Wyy)  # fmt: skip
f_prime = diff(f, alpha)
coupling = r * m_b * b * cos(alpha)

# momentum_1, momentum_2 (corrected) and the reconstruction eqn:5 (corrected)
momenta(p1=h * dt(phi) + coupling * alpha_dot, p2=f * theta_dot, name="momenta")
identity(dt(phi), (p1 - coupling * alpha_dot) / h, name="eqn:5.phi_dot")
identity(theta_dot, p2 / f, name="eqn:5.theta_dot")
identity(v, r * dt(phi), name="rolling")

# eqn:6, eqn:7: the momentum equations with the inputs u1 = tau1 + tau2, u2 = d (tau2 - tau1) / (2 r)
identity(dt(p1), m_b * r * b * sin(alpha) * p2**2 / f**2 + tau1 + tau2, name="eqn:6")
identity(
    dt(p2),
    -m_b * b * r * sin(alpha) * p2 * (p1 - coupling * alpha_dot) / (f * h) + d * (tau2 - tau1) / (2 * r),
    name="eqn:7",
)

# eqn:8, the shape (pitch) dynamics, solved for alpha_ddot
accelerations(
    alpha_ddot=(
        -(r**2) * m_b**2 * b**2 * sin(2 * alpha) / (2 * h) * alpha_dot**2
        + (h * f_prime - r**2 * m_b**2 * b**2 * sin(2 * alpha)) / (2 * h * f**2) * p2**2
        + m_b * g * b * sin(alpha)
        - (1 + coupling / h) * (tau1 + tau2)
    )
    / (c - r**2 * m_b**2 * b**2 * cos(alpha) ** 2 / h),
    name="eqn:8",
)

# the constrained kinetic energy l_c (Theorem 2) and its mass matrix in (alpha_dot, phi_dot, theta_dot)
kinetic_energy(
    h * dt(phi) ** 2 / 2 + coupling * alpha_dot * dt(phi) + f * theta_dot**2 / 2 + c * alpha_dot**2 / 2,
    on="D",
    name="theorem2.l_c",
)
mass_matrix([[c, coupling, 0], [coupling, h, 0], [0, 0, f]], speeds=[alpha_dot, dt(phi), theta_dot], name="K")

# the full Lagrangian (lagrangian, corrected: I_theta with m_W d^2 / 2)
I_theta = 2 * I_Wzz + I_Bzz * cos(alpha) ** 2 + m_W * d**2 / 2 + (I_Bxx + m_b * b**2) * sin(alpha) ** 2
m = m_b + 2 * m_W
lagrangian(
    m * x_dot**2 / 2 + m * y_dot**2 / 2 + I_theta * theta_dot**2 / 2 + c * alpha_dot**2 / 2
    + I_Wyy * (dt(phi1) ** 2 + dt(phi2) ** 2) / 2
    - m_b * b * sin(alpha) * sin(theta) * x_dot * theta_dot
    + m_b * b * cos(alpha) * cos(theta) * alpha_dot * x_dot
    + m_b * b * sin(alpha) * cos(theta) * theta_dot * y_dot
    + m_b * b * cos(alpha) * sin(theta) * alpha_dot * y_dot
    - m_b * g * b * cos(alpha),
    on="TQ",
    name="lagrangian",
)  # fmt: skip

# the rolling constraints (constraint_eqn1-3, corrected)
constraints(
    x_dot * cos(theta) + y_dot * sin(theta) - r * dt(phi),
    -x_dot * sin(theta) + y_dot * cos(theta),
    theta_dot - r * (dt(phi2) - dt(phi1)) / d,
    name="rolling_constraints",
)

# the linearization about upright: state (alpha, alpha_dot, phi_dot, theta_dot)
k0 = c - r**2 * m_b**2 * b**2 / h
a_gravity = m_b * g * b / k0
b_alpha = -(1 + r * m_b * b / h) / k0
f0 = 2 * I_Wzz + I_Bzz + m_W * d**2 / 2 + d**2 / (2 * r**2) * I_Wyy
linear_model(
    A=[[0, 1, 0, 0], [a_gravity, 0, 0, 0], [-r * m_b * b * a_gravity / h, 0, 0, 0], [0, 0, 0, 0]],
    B=[
        [0, 0],
        [b_alpha, b_alpha],
        [(1 - r * m_b * b * b_alpha) / h, (1 - r * m_b * b * b_alpha) / h],
        [-d / (2 * r * f0), d / (2 * r * f0)],
    ],
    state=[alpha, alpha_dot, dt(phi), theta_dot],
    name="linearization",
)
