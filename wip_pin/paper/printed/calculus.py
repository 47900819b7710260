r"""Exact derivatives of printed expressions (never of the truth).

Printed equations such as d/dt (dL_c/d alpha_dot) need derivatives of the
paper's own expressions. Two exact tools:

* the complex step for derivatives in a configuration variable:
  df/dx = Im f(x + i h) / h, exact to rounding for the analytic expressions
  of the paper (``np.sin``, ``np.cos``, arithmetic), with h = 1e-30;
* central differences in a velocity variable, exact for the polynomials of
  degree at most 2 that Lagrangians are in the velocities (the truncation
  error involves the third derivative, which vanishes).

Expressions are functions of a context; the derivatives evaluate them on the
context with one symbol replaced (its own ``replacing``, or an
:class:`Override` of any object).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from wip_pin.paper.complex_step import COMPLEX_STEP

__all__ = ["COMPLEX_STEP", "Override", "d_dcoordinate", "d_dvelocity"]


class Override:
    """A view of ``base`` with some attributes replaced."""

    def __init__(self, base, **values):
        object.__setattr__(self, "_base", base)
        for key, value in values.items():
            object.__setattr__(self, key, value)

    def __getattr__(self, name):
        return getattr(self._base, name)

    def evaluate_expression(self, fn, fields, args):
        """A shared expression of the replaced symbols: computed anew (never the base's value)."""
        return fn(self, *args)


def _replacing(ctx, name: str, value, tag: tuple):
    """``ctx`` with ``name`` replaced by ``value``.

    The context's own replacement (which keeps shared expressions under ``tag``) when it has one, else an
    :class:`Override`.
    """
    replacing = getattr(type(ctx), "replacing", None)
    if replacing is None:
        return Override(ctx, **{name: value})
    return replacing(ctx, name, value, tag)


def d_dcoordinate(fn: Callable, ctx, name: str) -> np.ndarray:
    """D fn / d ctx.<name> by the complex step."""
    value = getattr(ctx, name)
    shifted = fn(_replacing(ctx, name, value + 1j * COMPLEX_STEP, ("complex step",)))
    return np.imag(shifted) / COMPLEX_STEP


def d_dvelocity(fn: Callable, ctx, name: str, step) -> np.ndarray:
    """D fn / d ctx.<name> by central differences (exact for fn quadratic in it).

    Args:
        fn: Expression of the context.
        ctx: The context.
        name: Velocity attribute.
        step: Difference step in that velocity's unit (any size works for a
            quadratic; the unit avoids rounding).
    """
    value = getattr(ctx, name)
    plus = fn(_replacing(ctx, name, value + step, ("plus", step)))
    minus = fn(_replacing(ctx, name, value - step, ("minus", step)))
    return (plus - minus) / (2.0 * step)
