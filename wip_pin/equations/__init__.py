"""Check your own equations: a hand-derived WIP model, checked against Pinocchio like the paper's.

An equation file is a Python module of the user's that imports this
package: the symbols (numpy-vectorised over the sampled states, see
:mod:`wip_pin.equations.symbols`), functions, and the declarations of what
it claims. ``wip-pin check --equations FILE`` executes it (it is run as
Python: only check files you trust) and checks every statement. See
docs/equations.md.
"""

from wip_pin.equations.api import (
    I_Bxx,
    I_Byy,
    I_Bzz,
    I_Wyy,
    I_Wzz,
    alpha,
    alpha_ddot,
    alpha_dot,
    arctan,
    b,
    cos,
    d,
    exp,
    g,
    inverse,
    log,
    m_b,
    m_W,
    p1,
    p1_dot,
    p2,
    p2_dot,
    phi1,
    phi1_ddot,
    phi1_dot,
    phi2,
    phi2_ddot,
    phi2_dot,
    r,
    sin,
    sqrt,
    tan,
    tau1,
    tau2,
    theta,
    theta_ddot,
    theta_dot,
    v,
    v_dot,
    x,
    x_ddot,
    x_dot,
    y,
    y_ddot,
    y_dot,
)
from wip_pin.equations.declarations import (
    DeclarationError,
    accelerations,
    constraints,
    conventions,
    define,
    identity,
    kinetic_energy,
    lagrangian,
    linear_model,
    linearized,
    mass_matrix,
    momenta,
    symbols,
)
from wip_pin.equations.expr import Expr, ExpressionError, diff, dt
from wip_pin.equations.symbols import unknown_symbol_message


class UnknownSymbolError(ImportError):
    """``from wip_pin.equations import name`` for a name that is not one of its symbols."""


def __getattr__(name: str):
    # An ImportError, not an AttributeError: for ``from wip_pin.equations import psi`` Python replaces an
    # AttributeError by its own "cannot import name", and the user would lose the closest names.
    if name.startswith("_"):
        raise AttributeError(name)  # probes of private and special names behave as usual
    raise UnknownSymbolError(unknown_symbol_message(name), name=name)


__all__ = [
    "DeclarationError",
    "Expr",
    "ExpressionError",
    "I_Bxx",
    "I_Byy",
    "I_Bzz",
    "I_Wyy",
    "I_Wzz",
    "UnknownSymbolError",
    "accelerations",
    "alpha",
    "alpha_ddot",
    "alpha_dot",
    "arctan",
    "b",
    "constraints",
    "conventions",
    "cos",
    "d",
    "define",
    "diff",
    "dt",
    "exp",
    "g",
    "identity",
    "inverse",
    "kinetic_energy",
    "lagrangian",
    "linear_model",
    "linearized",
    "log",
    "m_W",
    "m_b",
    "mass_matrix",
    "momenta",
    "p1",
    "p1_dot",
    "p2",
    "p2_dot",
    "phi1",
    "phi1_ddot",
    "phi1_dot",
    "phi2",
    "phi2_ddot",
    "phi2_dot",
    "r",
    "sin",
    "sqrt",
    "symbols",
    "tan",
    "tau1",
    "tau2",
    "theta",
    "theta_ddot",
    "theta_dot",
    "v",
    "v_dot",
    "x",
    "x_ddot",
    "x_dot",
    "y",
    "y_ddot",
    "y_dot",
]
