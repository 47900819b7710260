"""Exact derivatives of expressions: partial (``diff``) and along the motion (``dt``)."""

from __future__ import annotations

from wip_pin.equations.expr import (
    Add,
    Const,
    Expr,
    ExpressionError,
    Func,
    Mul,
    Named,
    Pow,
    Sym,
    add,
    as_expr,
    free_symbols,
    function,
    mul,
    neg,
    power,
)
from wip_pin.equations.symbols import RATE_OF, SYMBOLS


def _derivative_of_function(name: str, arg: Expr) -> Expr:
    if name == "sin":
        return function("cos", arg)
    if name == "cos":
        return neg(function("sin", arg))
    if name == "tan":
        return add(Const(1.0), power(function("tan", arg), Const(2.0)))
    if name == "exp":
        return function("exp", arg)
    if name == "log":
        return power(arg, Const(-1.0))
    if name == "sqrt":
        return mul(Const(0.5), power(function("sqrt", arg), Const(-1.0)))
    if name == "arctan":
        return power(add(Const(1.0), power(arg, Const(2.0))), Const(-1.0))
    if name == "sinh":
        return function("cosh", arg)
    if name == "cosh":
        return function("sinh", arg)
    if name == "tanh":
        return add(Const(1.0), neg(power(function("tanh", arg), Const(2.0))))
    raise ExpressionError(f"no derivative for {name}")  # pragma: no cover


def diff(expr, symbol) -> Expr:
    """The partial derivative of ``expr`` with respect to a symbol of wip_pin.equations (exact).

    Args:
        expr: An expression (or a number).
        symbol: A symbol (``alpha``, or the user's alias of it).
    """
    expr = as_expr(expr)
    if not isinstance(symbol, Sym):
        raise ExpressionError(f"diff(expr, s): s must be a symbol of wip_pin.equations, not {symbol!r}")
    return _diff(expr, symbol.canonical)


def _diff(e: Expr, name: str) -> Expr:
    if name not in free_symbols(e):
        return Const(0.0)
    if isinstance(e, Sym):
        return Const(1.0)
    if isinstance(e, Named):
        return _diff(e.expr, name)
    if isinstance(e, Add):
        return add(*(_diff(a, name) for a in e.args))
    if isinstance(e, Mul):
        parts = []
        for i, a in enumerate(e.args):
            da = _diff(a, name)
            if not (isinstance(da, Const) and da.value == 0.0):
                parts.append(mul(*e.args[:i], da, *e.args[i + 1 :]))
        return add(*parts)
    if isinstance(e, Pow):
        if name not in free_symbols(e.exponent):
            exponent = e.exponent
            return mul(exponent, power(e.base, add(exponent, Const(-1.0))), _diff(e.base, name))
        # d(b^x) = b^x (x' log b + x b'/b)
        log_base = function("log", e.base)
        return mul(
            e,
            add(
                mul(_diff(e.exponent, name), log_base), mul(e.exponent, _diff(e.base, name), power(e.base, Const(-1.0)))
            ),
        )
    if isinstance(e, Func):
        return mul(_derivative_of_function(e.name, e.arg), _diff(e.arg, name))
    raise TypeError(f"unknown node {type(e).__name__}")  # pragma: no cover


def dt(expr) -> Expr:
    """The time derivative of ``expr`` along the motion: the chain rule through every symbol's rate.

    Coordinates give their rates, rates their accelerations, the momenta
    p1, p2 their rates, v its rate v_dot; parameters are constant. The
    torques and the accelerations have no sampled rate.

    Raises:
        ExpressionError: When ``expr`` contains a torque or an acceleration.
    """
    expr = as_expr(expr)
    return _dt(expr)


def _dt(e: Expr) -> Expr:
    if isinstance(e, Named):
        inner = _dt(e.expr)
        return Named(e.name + "_dot" if not e.name.endswith("_dot") else e.name[:-4] + "_ddot", inner)
    parts = []
    for name in sorted(free_symbols(e)):
        if SYMBOLS[name].kind == "parameter":
            continue
        rate = RATE_OF.get(name)
        if rate is None:
            raise ExpressionError(
                f"dt(): {name} has no sampled rate (torques and accelerations cannot be differentiated)"
            )
        partial = _diff(e, name)
        if isinstance(partial, Const) and partial.value == 0.0:
            continue
        parts.append(mul(partial, _rate_symbol(e, name, rate)))
    return add(*parts)


def _rate_symbol(e: Expr, name: str, rate: str) -> Sym:
    """The rate symbol of ``name``, named after the user's alias of ``name`` when ``e`` has one."""
    display = None
    stack = [e]
    while stack and display is None:
        node = stack.pop()
        if isinstance(node, Sym) and node.canonical == name:
            display = node.display
        elif isinstance(node, (Add, Mul)):
            stack.extend(node.args)
        elif isinstance(node, Pow):
            stack += [node.base, node.exponent]
        elif isinstance(node, Func):
            stack.append(node.arg)
        elif isinstance(node, Named):
            stack.append(node.expr)
    if display is None or display == name:
        return Sym(rate)
    if display.endswith("_dot"):
        return Sym(rate, display[:-4] + "_ddot")
    return Sym(rate, display + "_dot")
