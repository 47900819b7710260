"""A deliberately broken equation file: every kind of error the check reports, each at its line.

`wip-pin check --equations examples/equations/broken.py` checks what it can
and reports the rest (exit status 1). See docs/equations/broken.md.
"""

import math

from wip_pin.equations import (
    alpha,
    alpha_ddot,
    alpha_dot,
    b,
    conventions,
    cos,
    define,
    dt,
    g,
    identity,
    kinetic_energy,
    m_b,
    mass_matrix,
    momenta,
    phi1,
    phi2,
    psi,  # unknown symbol: wip_pin calls the pitch alpha (map it with symbols(psi="alpha"))
    r,
    sin,
    sqrt,
    theta_dot,
    v,
)

conventions(wheel_angles="absolute", pitch="up")  # a convention value that does not exist

phi = define("phi", (phi1 + phi2) / 2)

# a syntax error: this statement is skipped, the next ones still run
h = (m_b + 2 * ) * r**2

# an exception raised by the file's own code (shown with the file's frames only)
def yaw_inertia(tilt):
    return m_b * b**2 * math.sin(tilt) ** 2  # math.sin cannot take an expression: numpy's or ours can


f = yaw_inertia(alpha)

# a plain Python error: an index out of range
rows = [[1, 0], [0, 1]]
k = rows[2][0]

# uses a name whose definition failed above
momenta(p2=f * theta_dot)

# a misspelt symbol
identity(v, r * dt(phi) + 0 * alpha_dto)

# wrong shape: a mass matrix in three speeds must be 3 x 3
mass_matrix([[1, 0, 0], [0, 1, 0]], speeds=[alpha_dot, v, theta_dot])

# NaN: the square root of a negative number at every state
identity(v, sqrt(-1 - alpha**2) * r)

# an acceleration in a statement about velocities off the constraints
kinetic_energy(m_b * alpha_ddot * b**2, on="TQ")

# speeds that do not parametrize D (v and r phi_dot are the same speed on D)
mass_matrix([[1, 0, 0], [0, 1, 0], [0, 0, 1]], speeds=[alpha_dot, v, r * dt(phi)], name="dependent speeds")

# statements that are checked and fail, with their diagnosis
identity(v, 2 * r * dt(phi), name="rolling, doubled")
identity(m_b * b * cos(alpha) * dt(alpha_dot), m_b * g * b * alpha, name="pendulum, not an identity")

# holds on this robot (g = 9.81), but the number stands for a parameter: its units give it away
identity(m_b * b * 9.81 * sin(alpha), m_b * g * b * sin(alpha), name="gravity as a number")
