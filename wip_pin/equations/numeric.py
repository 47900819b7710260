"""Numeric values of expression trees over the sampled states (numpy arrays, real or complex)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from wip_pin.equations.expr import FUNCTIONS, Add, Const, Expr, Func, Mul, Named, Pow, Sym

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
