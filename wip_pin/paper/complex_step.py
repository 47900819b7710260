"""The complex step of every exact derivative in the paper check.

df/dx = Im f(x + i h) / h, exact to rounding for analytic expressions
(``np.sin``, ``np.cos``, arithmetic). The printed side differentiates the
paper's expressions with it; the truth side the velocities of states moved by
the group action.
"""

#: Complex step [same unit as the variable]: far below rounding of any term.
COMPLEX_STEP = 1e-30
