"""The symbols and functions an equation file imports (re-exported by :mod:`wip_pin.equations`)."""

from __future__ import annotations

from wip_pin.equations.declarations import DeclarationError, define
from wip_pin.equations.expr import Expr, Sym, as_expr, function

# parameters (floats for the robot checked)
m_b, b, r, d, m_W = Sym("m_b"), Sym("b"), Sym("r"), Sym("d"), Sym("m_W")
I_Bxx, I_Byy, I_Bzz, I_Wyy, I_Wzz, g = Sym("I_Bxx"), Sym("I_Byy"), Sym("I_Bzz"), Sym("I_Wyy"), Sym("I_Wzz"), Sym("g")
# coordinates, rates, accelerations
x, y, theta, alpha, phi1, phi2 = Sym("x"), Sym("y"), Sym("theta"), Sym("alpha"), Sym("phi1"), Sym("phi2")
x_dot, y_dot, theta_dot, alpha_dot = Sym("x_dot"), Sym("y_dot"), Sym("theta_dot"), Sym("alpha_dot")
phi1_dot, phi2_dot = Sym("phi1_dot"), Sym("phi2_dot")
x_ddot, y_ddot, theta_ddot, alpha_ddot = Sym("x_ddot"), Sym("y_ddot"), Sym("theta_ddot"), Sym("alpha_ddot")
phi1_ddot, phi2_ddot = Sym("phi1_ddot"), Sym("phi2_ddot")
v, v_dot = Sym("v"), Sym("v_dot")
# inputs and momenta
tau1, tau2 = Sym("tau1"), Sym("tau2")
p1, p2, p1_dot, p2_dot = Sym("p1"), Sym("p2"), Sym("p1_dot"), Sym("p2_dot")


def sin(value):
    """Sin of an expression."""
    return function("sin", value)


def cos(value):
    """Cos of an expression."""
    return function("cos", value)


def tan(value):
    """Tan of an expression."""
    return function("tan", value)


def sqrt(value):
    """Square root of an expression."""
    return function("sqrt", value)


def exp(value):
    """Exponential of an expression."""
    return function("exp", value)


def log(value):
    """Natural logarithm of an expression."""
    return function("log", value)


def arctan(value):
    """Arctan of an expression."""
    return function("arctan", value)


#: Largest matrix inverse() writes out by cofactors (the expressions grow as n!).
MAX_INVERSE_SIZE = 4


def _determinant(rows: list[list]) -> Expr:
    n = len(rows)
    if n == 1:
        return as_expr(rows[0][0])
    total: Expr = as_expr(0)
    for j in range(n):
        minor = [row[:j] + row[j + 1 :] for row in rows[1:]]
        term = as_expr(rows[0][j]) * _determinant(minor)
        total = total + term if j % 2 == 0 else total - term
    return total


def inverse(matrix) -> list[list[Expr]]:
    """The inverse of a small square matrix of expressions (n <= 4), by cofactors: exact, as expressions.

    For deriving a state-space model from a mass matrix, e.g. ``inverse(M)`` in
    x_ddot = M^-1 (F - K x); ``numpy.linalg.inv`` cannot invert expressions.
    """
    rows = [list(row) for row in matrix]
    n = len(rows)
    if n == 0 or n > MAX_INVERSE_SIZE or any(len(row) != n for row in rows):
        raise DeclarationError(f"inverse(): a square matrix of size 1 to {MAX_INVERSE_SIZE} is expected")
    det = define("det", _determinant(rows)) if n > 1 else as_expr(rows[0][0])
    if n == 1:
        return [[1 / det]]
    out: list[list[Expr]] = [[as_expr(0)] * n for _ in range(n)]
    for i in range(n):
        for j in range(n):
            minor = [row[:j] + row[j + 1 :] for k, row in enumerate(rows) if k != i]
            cofactor = _determinant(minor) if (i + j) % 2 == 0 else -_determinant(minor)
            out[j][i] = cofactor / det
    return out
