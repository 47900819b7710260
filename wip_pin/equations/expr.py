r"""Expressions of the equation files: numpy-vectorised values, kept as a tree.

A user's file builds its equations from the symbols of
:mod:`wip_pin.equations` with Python's operators and the functions ``sin``,
``cos``... (numpy's ufuncs work too). Each operation returns an
:class:`Expr`, a small tree that the check evaluates over the sampled states
under every reading (so one file is executed once, whatever the number of
readings), splits into its additive terms (for the residual, the units and
the diagnosis) and differentiates exactly (``dt``, ``diff``). Evaluating
the tree gives numpy arrays, real or complex (the linear check takes the
complex step).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from fractions import Fraction
from typing import Any

import numpy as np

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

#: Largest number of monomials one product is expanded into (beyond it the product stays one term).
MAX_EXPANDED_TERMS = 64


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
        from wip_pin.equations.calculus import dt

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


def _is_const(e: Expr, value: float | None = None) -> bool:
    return isinstance(e, Const) and (value is None or e.value == value)


def add(*args: Expr) -> Expr:
    """The sum, flattened, zero constants dropped."""
    flat: list[Expr] = []
    for a in args:
        flat.extend(a.args if isinstance(a, Add) else (a,))
    flat = [a for a in flat if not _is_const(a, 0.0)]
    if not flat:
        return Const(0.0)
    return flat[0] if len(flat) == 1 else Add(tuple(flat))


def mul(*args: Expr) -> Expr:
    """The product, flattened; zero if a factor is the constant zero, ones dropped."""
    flat: list[Expr] = []
    for a in args:
        flat.extend(a.args if isinstance(a, Mul) else (a,))
    if any(_is_const(a, 0.0) for a in flat):
        return Const(0.0)
    flat = [a for a in flat if not _is_const(a, 1.0)]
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
    if _is_const(exponent, 1.0):
        return base
    if _is_const(exponent, 0.0):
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


# -- evaluation --------------------------------------------------------------------------------


class UndefinedSymbolError(KeyError):
    """A symbol has no value where the statement is evaluated (say an acceleration on TQ)."""

    def __init__(self, symbol: str, where: str):
        self.symbol = symbol
        self.where = where
        super().__init__(f"{symbol} has no value {where}")

    def __str__(self) -> str:
        return f"{self.symbol} has no value {self.where}"


def evaluate(expr: Expr, values: Mapping[str, object], where: str = "here"):
    """The value of ``expr`` (an array over the states, or a float) with the symbols' ``values``.

    Raises:
        UndefinedSymbolError: When a symbol has no value in ``values``.
    """
    cache: dict[int, object] = {}

    def walk(e: Expr) -> Any:
        key = id(e)
        if key in cache:
            return cache[key]
        out: Any
        if isinstance(e, Const):
            out = e.value
        elif isinstance(e, Sym):
            if e.canonical not in values:
                raise UndefinedSymbolError(e.display, where)
            out = values[e.canonical]
        elif isinstance(e, Add):
            out = walk(e.args[0])
            for a in e.args[1:]:
                out = out + walk(a)
        elif isinstance(e, Mul):
            out = walk(e.args[0])
            for a in e.args[1:]:
                out = out * walk(a)
        elif isinstance(e, Pow):
            base, exponent = walk(e.base), walk(e.exponent)
            if isinstance(e.exponent, Const) and float(e.exponent.value).is_integer():
                out = (
                    np.power(base, int(e.exponent.value))
                    if e.exponent.value >= 0
                    else 1.0 / np.power(base, -int(e.exponent.value))
                )
            else:
                out = np.power(base, exponent)
        elif isinstance(e, Func):
            out = FUNCTIONS[e.name](walk(e.arg))
        elif isinstance(e, Named):
            out = walk(e.expr)
        else:  # pragma: no cover - every node type is listed above
            raise TypeError(f"unknown node {type(e).__name__}")
        cache[key] = out
        return out

    with np.errstate(all="ignore"):  # a NaN or an infinity is reported by the check, per term
        return walk(expr)


def free_symbols(expr: Expr) -> set[str]:
    """Canonical names of the symbols in ``expr``."""
    out: set[str] = set()
    stack = [expr]
    while stack:
        e = stack.pop()
        if isinstance(e, Sym):
            out.add(e.canonical)
        elif isinstance(e, (Add, Mul)):
            stack.extend(e.args)
        elif isinstance(e, Pow):
            stack += [e.base, e.exponent]
        elif isinstance(e, Func):
            stack.append(e.arg)
        elif isinstance(e, Named):
            stack.append(e.expr)
    return out


# -- additive terms ---------------------------------------------------------------------------


def additive_terms(expr: Expr) -> list[Expr]:
    """The additive terms of ``expr``: its sums expanded through products and small integer powers.

    ``((2 m + M) R^2 + 2 J) theta_ddot`` gives ``2 m R^2 theta_ddot``,
    ``M R^2 theta_ddot``, ``2 J theta_ddot``. Arguments of functions, named
    combinations and denominators stay whole; a product that would expand
    into more than :data:`MAX_EXPANDED_TERMS` terms stays one term.
    """
    if isinstance(expr, Add):
        return [t for a in expr.args for t in additive_terms(a)]
    if isinstance(expr, Mul):
        products: list[Expr] = [Const(1.0)]
        for factor in expr.args:
            parts = additive_terms(factor)
            if len(products) * len(parts) > MAX_EXPANDED_TERMS:
                return [expr]
            products = [mul(p, q) for p in products for q in parts]
        return [p for p in products if not _is_const(p, 0.0)]
    if (
        isinstance(expr, Pow)
        and isinstance(expr.exponent, Const)
        and expr.exponent.value in (2.0, 3.0)
        and isinstance(expr.base, Add)
    ):
        return additive_terms(Mul((expr.base,) * int(expr.exponent.value)))
    return [expr]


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
        if _is_const(e.exponent, -1.0):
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
            if isinstance(f, Pow) and _is_const(f.exponent, -1.0):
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
