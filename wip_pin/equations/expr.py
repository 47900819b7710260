r"""Expressions of the equation files: numpy-vectorised values, kept as a tree.

A user's file builds its equations from the symbols of
:mod:`wip_pin.equations` with Python's operators and the functions ``sin``,
``cos``... (numpy's ufuncs work too). Each operation returns an
:class:`Expr`, a small tree that the check evaluates over the sampled states
under every reading (so one file is executed once, whatever the number of
readings), differentiates exactly (``dt``, ``diff``, here), splits into its additive
terms (:mod:`wip_pin.equations.terms`: for the residual, the units and the
diagnosis) and evaluates (:mod:`wip_pin.equations.numeric`: numpy arrays,
real or complex, as the linear check takes the complex step).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from fractions import Fraction

import numpy as np

from wip_pin.equations.symbols import RATE_OF, SYMBOLS

#: Functions of one argument an expression may contain: numpy ufunc and derivative.
FUNCTIONS: dict[str, Callable] = {
    "sin": np.sin,
    "cos": np.cos,
    "tan": np.tan,
    "exp": np.exp,
    "log": np.log,
    "sqrt": np.sqrt,
    "arctan": np.arctan,
    "sinh": np.sinh,
    "cosh": np.cosh,
    "tanh": np.tanh,
}

#: numpy ufuncs of two arguments mapped onto the operators.
_BINARY_UFUNCS = {
    np.add: lambda a, b: a + b,
    np.subtract: lambda a, b: a - b,
    np.multiply: lambda a, b: a * b,
    np.divide: lambda a, b: a / b,
    np.true_divide: lambda a, b: a / b,
    np.power: lambda a, b: a**b,
}
_UNARY_UFUNCS = {getattr(np, name): name for name in FUNCTIONS}
_UNARY_UFUNCS[np.negative] = "neg"
_UNARY_UFUNCS[np.positive] = "pos"
_UNARY_UFUNCS[np.square] = "square"


class ExpressionError(TypeError):
    """An operation an expression does not support (a Python ``if`` on it, ``math.sin``...)."""


def as_expr(value) -> Expr:
    """``value`` as an expression: an Expr itself, or a real number as a constant."""
    if isinstance(value, Expr):
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ExpressionError(
            f"{value!r} ({type(value).__name__}) cannot enter an equation: use numbers and the symbols of "
            "wip_pin.equations"
        )
    if not math.isfinite(float(value)):
        raise ExpressionError(f"the constant {value!r} is not finite")
    return Const(float(value))


class Expr:
    """A node of an expression tree (see the module docstring)."""

    __array_priority__ = 1000  # numpy defers to our operators
    __slots__ = ()

    # -- operators ------------------------------------------------------------------------------

    def __add__(self, other):
        return add(self, as_expr(other))

    def __radd__(self, other):
        return add(as_expr(other), self)

    def __sub__(self, other):
        return add(self, neg(as_expr(other)))

    def __rsub__(self, other):
        return add(as_expr(other), neg(self))

    def __mul__(self, other):
        return mul(self, as_expr(other))

    def __rmul__(self, other):
        return mul(as_expr(other), self)

    def __truediv__(self, other):
        return mul(self, power(as_expr(other), Const(-1.0)))

    def __rtruediv__(self, other):
        return mul(as_expr(other), power(self, Const(-1.0)))

    def __pow__(self, other):
        return power(self, as_expr(other))

    def __rpow__(self, other):
        return power(as_expr(other), self)

    def __neg__(self):
        return neg(self)

    def __pos__(self):
        return self

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        if method != "__call__" or kwargs:
            return NotImplemented
        if len(inputs) == 2 and ufunc in _BINARY_UFUNCS:
            return _BINARY_UFUNCS[ufunc](*(as_expr(x) for x in inputs))
        if len(inputs) == 1 and ufunc in _UNARY_UFUNCS:
            name = _UNARY_UFUNCS[ufunc]
            arg = as_expr(inputs[0])
            if name == "neg":
                return neg(arg)
            if name == "pos":
                return arg
            if name == "square":
                return power(arg, Const(2.0))
            return function(name, arg)
        raise ExpressionError(
            f"numpy.{ufunc.__name__} is not supported in an equation; supported: + - * / **, "
            + ", ".join(sorted(FUNCTIONS))
        )

    def __bool__(self):
        raise ExpressionError(
            "an expression has one value per sampled state, so it has no truth value: no 'if', 'and', 'or', "
            "comparison or abs() on it"
        )

    def __float__(self):
        raise ExpressionError(
            "an expression has one value per sampled state, not one float: use wip_pin.equations.sin (or "
            "numpy.sin), not math.sin"
        )

    def __lt__(self, other):
        raise ExpressionError("expressions cannot be compared: write an equation with identity(lhs, rhs)")

    __le__ = __gt__ = __ge__ = __lt__

    def __abs__(self):
        raise ExpressionError("abs() is not supported in an equation (it has no derivative at 0)")

    def __repr__(self) -> str:
        return to_text(self)

    __str__ = __repr__

    @property
    def dot(self) -> Expr:
        """The time derivative along the motion (see :func:`dt`)."""
        return dt(self)

    @property
    def ddot(self) -> Expr:
        """The second time derivative along the motion."""
        return self.dot.dot


class Const(Expr):
    """A real constant."""

    __slots__ = ("value",)

    def __init__(self, value: float):
        self.value = float(value)


class Sym(Expr):
    """A wip_pin symbol (``canonical`` its name in wip_pin) shown as ``display`` (the user's name)."""

    __slots__ = ("canonical", "display")

    def __init__(self, canonical: str, display: str | None = None):
        self.canonical = canonical
        self.display = display or canonical


class Add(Expr):
    """A sum of two or more expressions."""

    __slots__ = ("args",)

    def __init__(self, args: tuple[Expr, ...]):
        self.args = args


class Mul(Expr):
    """A product of two or more expressions."""

    __slots__ = ("args",)

    def __init__(self, args: tuple[Expr, ...]):
        self.args = args


class Pow(Expr):
    """``base ** exponent``."""

    __slots__ = ("base", "exponent")

    def __init__(self, base: Expr, exponent: Expr):
        self.base = base
        self.exponent = exponent


class Func(Expr):
    """A function of one argument (one of :data:`FUNCTIONS`)."""

    __slots__ = ("name", "arg")

    def __init__(self, name: str, arg: Expr):
        self.name = name
        self.arg = arg


class Named(Expr):
    """A user's named combination (``define``): shown by its name, kept as one term."""

    __slots__ = ("name", "expr")

    def __init__(self, name: str, expr: Expr):
        self.name = name
        self.expr = expr


# -- constructors that fold the trivial cases ---------------------------------------------------


def is_constant(e: Expr, value: float | None = None) -> bool:
    """Whether ``e`` is a constant (equal to ``value`` when given)."""
    return isinstance(e, Const) and (value is None or e.value == value)


def add(*args: Expr) -> Expr:
    """The sum, flattened, zero constants dropped."""
    flat: list[Expr] = []
    for a in args:
        flat.extend(a.args if isinstance(a, Add) else (a,))
    flat = [a for a in flat if not is_constant(a, 0.0)]
    if not flat:
        return Const(0.0)
    return flat[0] if len(flat) == 1 else Add(tuple(flat))


def mul(*args: Expr) -> Expr:
    """The product, flattened; zero if a factor is the constant zero, ones dropped."""
    flat: list[Expr] = []
    for a in args:
        flat.extend(a.args if isinstance(a, Mul) else (a,))
    if any(is_constant(a, 0.0) for a in flat):
        return Const(0.0)
    flat = [a for a in flat if not is_constant(a, 1.0)]
    constants = [a for a in flat if isinstance(a, Const)]
    if len(constants) > 1:  # fold the numbers into one leading constant
        value = math.prod(c.value for c in constants)
        flat = [Const(value)] + [a for a in flat if not isinstance(a, Const)]
    if not flat:
        return Const(1.0)
    return flat[0] if len(flat) == 1 else Mul(tuple(flat))


def neg(a: Expr) -> Expr:
    """``-a``."""
    if isinstance(a, Const):
        return Const(-a.value)
    return mul(Const(-1.0), a)


def power(base: Expr, exponent: Expr) -> Expr:
    """``base ** exponent`` (x**1 is x, x**0 is 1)."""
    if is_constant(exponent, 1.0):
        return base
    if is_constant(exponent, 0.0):
        return Const(1.0)
    if isinstance(base, Const) and isinstance(exponent, Const):
        with np.errstate(all="ignore"):
            value = np.float64(base.value) ** exponent.value
        if np.isfinite(value):
            return Const(float(value))
    return Pow(base, exponent)


def function(name: str, arg) -> Expr:
    """``name(arg)`` for one of :data:`FUNCTIONS`."""
    if name not in FUNCTIONS:
        raise ExpressionError(f"unknown function {name!r}: use one of {', '.join(sorted(FUNCTIONS))}")
    return Func(name, as_expr(arg))


def symbol_nodes(expr: Expr) -> Iterator[Sym]:
    """The symbol nodes of ``expr``, depth first (last operand first)."""
    stack = [expr]
    while stack:
        e = stack.pop()
        if isinstance(e, Sym):
            yield e
        elif isinstance(e, (Add, Mul)):
            stack.extend(e.args)
        elif isinstance(e, Pow):
            stack += [e.base, e.exponent]
        elif isinstance(e, Func):
            stack.append(e.arg)
        elif isinstance(e, Named):
            stack.append(e.expr)


def free_symbols(expr: Expr) -> set[str]:
    """Canonical names of the symbols in ``expr``."""
    return {node.canonical for node in symbol_nodes(expr)}


def split_coefficient(term: Expr) -> tuple[float, list[Expr]]:
    """(numeric coefficient, other factors) of a monomial."""
    if isinstance(term, Const):
        return term.value, []
    factors = list(term.args) if isinstance(term, Mul) else [term]
    coefficient = 1.0
    rest = []
    for f in factors:
        if isinstance(f, Const):
            coefficient *= f.value
        else:
            rest.append(f)
    return coefficient, rest


# -- text -----------------------------------------------------------------------------------


def format_number(value: float) -> str:
    """A constant as the user would write it: ``2``, ``1/2``, ``0.31831``."""
    if float(value).is_integer() and abs(value) < 1e15:
        return str(int(value))
    fraction = Fraction(value).limit_denominator(64)
    if fraction.denominator > 1 and abs(float(fraction) - value) <= 1e-12 * abs(value):
        return f"{fraction.numerator}/{fraction.denominator}"
    return f"{value:.12g}"


_PRECEDENCE = {"add": 1, "mul": 2, "neg": 2, "pow": 3, "atom": 4}


def _text(e: Expr) -> tuple[str, int]:
    if isinstance(e, Const):
        text = format_number(e.value)
        return text, _PRECEDENCE["atom"] if e.value >= 0 and "/" not in text else _PRECEDENCE["mul"]
    if isinstance(e, Sym):
        return e.display, _PRECEDENCE["atom"]
    if isinstance(e, Named):
        return e.name, _PRECEDENCE["atom"]
    if isinstance(e, Func):
        return f"{e.name}({to_text(e.arg)})", _PRECEDENCE["atom"]
    if isinstance(e, Pow):
        if is_constant(e.exponent, -1.0):
            base, p = _text(e.base)
            return "1/" + (base if p >= _PRECEDENCE["pow"] else f"({base})"), _PRECEDENCE["mul"]
        base, p = _text(e.base)
        exponent, q = _text(e.exponent)
        base = base if p > _PRECEDENCE["pow"] else f"({base})"
        exponent = exponent if q > _PRECEDENCE["pow"] else f"({exponent})"
        return f"{base}**{exponent}", _PRECEDENCE["pow"]
    if isinstance(e, Mul):
        coefficient, factors = split_coefficient(e)
        numerator, denominator = [], []
        for f in _merged_powers(factors):
            if isinstance(f, Pow) and is_constant(f.exponent, -1.0):
                denominator.append(f.base)
            elif isinstance(f, Pow) and isinstance(f.exponent, Const) and f.exponent.value < 0:
                denominator.append(Pow(f.base, Const(-f.exponent.value)))
            else:
                numerator.append(f)

        def joined(items):
            parts = []
            for item in items:
                text, p = _text(item)
                parts.append(text if p >= _PRECEDENCE["mul"] and not isinstance(item, Add) else f"({text})")
            return "*".join(parts)

        sign = "-" if coefficient < 0 else ""
        magnitude = abs(coefficient)
        fraction = Fraction(magnitude).limit_denominator(64)
        exact = abs(float(fraction) - magnitude) <= 1e-12 * magnitude
        if exact and fraction.denominator > 1 and numerator:  # m*W**2/2 rather than 1/2*m*W**2
            head = [] if fraction.numerator == 1 else [str(fraction.numerator)]
            denominator = [Const(float(fraction.denominator)), *denominator]
        else:
            head = [] if format_number(magnitude) == "1" else [format_number(magnitude)]
        top = "*".join(head + ([joined(numerator)] if numerator else [])) or "1"
        if denominator:
            if len(denominator) == 1:
                text, p = _text(denominator[0])
                bottom = text if p > _PRECEDENCE["mul"] else f"({text})"
            else:
                bottom = f"({joined(denominator)})"
            top = f"{top}/{bottom}"
        return sign + top, _PRECEDENCE["neg"] if sign else _PRECEDENCE["mul"]
    if isinstance(e, Add):
        out = ""
        for i, a in enumerate(e.args):
            text, _ = _text(a)
            if i == 0:
                out = text
            elif text.startswith("-"):
                out += " - " + text[1:]
            else:
                out += " + " + text
        return out, _PRECEDENCE["add"]
    raise TypeError(f"unknown node {type(e).__name__}")  # pragma: no cover


def _merged_powers(factors: list[Expr]) -> list[Expr]:
    """Repeated factors of a product as one power, for the text only: r*b*r -> r**2*b (in order of first use)."""
    order: list[str] = []
    bases: dict[str, Expr] = {}
    exponents: dict[str, float] = {}
    others: list[tuple[int, Expr]] = []
    for f in factors:
        base, exponent = (
            (f.base, f.exponent.value) if isinstance(f, Pow) and isinstance(f.exponent, Const) else (f, 1.0)
        )
        if not isinstance(base, (Sym, Named, Func)):
            others.append((len(order), f))
            order.append("")
            continue
        key = to_text(base)
        if key not in bases:
            bases[key] = base
            exponents[key] = 0.0
            order.append(key)
        exponents[key] += exponent
    out: list[Expr] = []
    pending = dict(others)
    for i, key in enumerate(order):
        if key == "":
            out.append(pending[i])
        elif exponents[key] != 0.0:
            out.append(bases[key] if exponents[key] == 1.0 else Pow(bases[key], Const(exponents[key])))
    return out


def to_text(expr: Expr) -> str:
    """``expr`` in Python syntax, with the user's names."""
    return _text(expr)[0]


def sum_text(terms: list[Expr]) -> str:
    """Terms joined with their signs: ``a - 2*b + c`` (``0`` for none)."""
    return to_text(add(*terms)) if terms else "0"


# -- derivatives: partial (diff) and along the motion (dt) ---------------------------------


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
    display = next((node.display for node in symbol_nodes(e) if node.canonical == name), None)
    if display is None or display == name:
        return Sym(rate)
    if display.endswith("_dot"):
        return Sym(rate, display[:-4] + "_ddot")
    return Sym(rate, display + "_dot")
