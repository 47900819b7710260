"""The mechanical model of the NXTway-GS (Y. Yamamoto, "NXTway-GS Model-Based Design", 2008), motor inertia zero.

In its own symbols: m wheel mass, R wheel radius, J_w wheel axial inertia, M
body mass, L axle-to-COM distance, J_psi body pitch inertia about the COM,
J_phi body yaw inertia, W track width; theta the mean wheel angle, psi the
body pitch, phi the yaw. The generalized forces are the motor torques
(tau1 on the left wheel): F_theta = tau1 + tau2, F_psi = -(tau1 + tau2) (the
body takes the reaction), F_phi = W (tau2 - tau1) / (2 R).

The equations are the model's linearization about upright, so they are
declared with linearized(). Whether theta is measured from the vertical
(absolute) or from the body (relative) is left open: the check finds it.
"""

from wip_pin.equations import define, dt, inverse, linear_model, linearized, phi1, phi2, symbols, tau1, tau2

m, R, J_w, M, L, J_psi, J_phi, W, g = symbols(
    m="m_W", R="r", J_w="I_Wyy", M="m_b", L="b", J_psi="I_Byy", J_phi="I_Bzz", W="d", g="g"
)
psi, phi = symbols(psi="alpha", phi="theta")
theta = define("theta", (phi1 + phi2) / 2)  # the mean wheel angle, absolute or relative as the reading says

F_theta = define("F_theta", tau1 + tau2)
F_psi = define("F_psi", -(tau1 + tau2))
F_phi = define("F_phi", W / (2 * R) * (tau2 - tau1))

linearized(((2 * m + M) * R**2 + 2 * J_w) * dt(dt(theta)) + M * L * R * dt(dt(psi)), F_theta, name="theta equation")
linearized(M * L * R * dt(dt(theta)) + (M * L**2 + J_psi) * dt(dt(psi)) - M * g * L * psi, F_psi, name="psi equation")
linearized((m * W**2 / 2 + J_phi + J_w * W**2 / (2 * R**2)) * dt(dt(phi)), F_phi, name="phi equation")

# The state-space model the NXTway-GS document derives from them (here with torque inputs): the pitch and
# forward part, state (theta, psi, theta_dot, psi_dot), and the yaw part, state (phi, phi_dot).
E = [[(2 * m + M) * R**2 + 2 * J_w, M * L * R], [M * L * R, M * L**2 + J_psi]]  # the mass matrix of (theta, psi)
E_inv = inverse(E)
gravity = M * g * L  # the psi equation's stiffness: E [theta_ddot, psi_ddot] = [0, M g L psi] + [F_theta, F_psi]
drive = [E_inv[0][0] - E_inv[0][1], E_inv[1][0] - E_inv[1][1]]  # F_theta = tau1 + tau2 = -F_psi
linear_model(
    A=[[0, 0, 1, 0], [0, 0, 0, 1], [0, E_inv[0][1] * gravity, 0, 0], [0, E_inv[1][1] * gravity, 0, 0]],
    B=[[0, 0], [0, 0], [drive[0], drive[0]], [drive[1], drive[1]]],
    state=[theta, psi, dt(theta), dt(psi)],
    name="state space (theta, psi)",
)
I_yaw = m * W**2 / 2 + J_phi + J_w * W**2 / (2 * R**2)
linear_model(
    A=[[0, 1], [0, 0]],
    B=[[0, 0], [-W / (2 * R * I_yaw), W / (2 * R * I_yaw)]],
    state=[phi, dt(phi)],
    name="state space (phi)",
)
