r"""Relative residuals of an entry's terms (the verdict's measure).

Relative residual of a component at a state (documented in the report)::

    |sum of terms| / max(sum of |terms|, S)

where S is the equation's characteristic scale: its declared units evaluated
with the robot's mass (total mass), length (b) and time (sqrt(b/g)) scales.
A true identity gives rounding-level values (1e-16..1e-12); an equation
whose terms all vanish (0 = 0) gives 0 instead of 0/0; a wrong equation
gives a number of order one. "holds" means below :data:`HOLDS_TOLERANCE`
at every state and component. A non-finite term is an error, never a pass.
"""

from __future__ import annotations

import math

import numpy as np

from wip_pin.paper.printed.entry import term_value

#: An equation holds when its relative residual stays below this at every
#: sampled state [-] (rounding gives ~1e-13).
HOLDS_TOLERANCE = 1e-9


class NonFiniteTermError(ArithmeticError):
    """A term of an entry is NaN or infinite: a bug of ours, never a verdict."""


def _check_finite(values: list[np.ndarray]) -> None:
    """Raise :class:`NonFiniteTermError` when a term is NaN or infinite.

    Finite terms whose magnitudes overflow are not an error here (as before).
    """
    if not all(np.isfinite(v).all() for v in values):
        raise NonFiniteTermError("non-finite term")


def _sums(terms: list) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    """(terms as arrays, sum of terms, sum of |terms|) over the broadcast shape.

    The sums are accumulated term by term from zero, in the terms' order (the
    first addition to zero is exact, so the first two terms are simply added).
    """
    values = [np.asarray(term_value(t), dtype=float) for t in terms]
    shape = np.broadcast_shapes(*[np.shape(v) for v in values])
    # in the first term's memory order when it has the full shape (a states-last view runs along the states)
    like = values[0] if values[0].shape == shape else None
    total = np.empty(shape) if like is None else np.empty_like(like)
    magnitude = np.empty(shape) if like is None else np.empty_like(like)
    np.abs(values[0], out=magnitude)
    if len(values) == 1:
        np.copyto(total, values[0])
        return values, total, magnitude
    np.add(values[0], values[1], out=total)
    scratch = np.empty(shape) if like is None else np.empty_like(like)
    np.abs(values[1], out=scratch)
    magnitude += scratch
    for v in values[2:]:
        total += v
        np.abs(v, out=scratch)
        magnitude += scratch
    return values, total, magnitude


def component_residual(terms: list, scale: float) -> np.ndarray:
    """Relative residual per state of one component (see the module docstring).

    Args:
        terms: Additive terms (arrays broadcastable to (N, ...)); their sum
            should vanish.
        scale: The characteristic scale S of the component [its units].

    Returns:
        (N,) residuals, the maximum over any non-state axes.
    """
    values, total, magnitude = _sums(terms)
    if not np.isfinite(magnitude).all():  # a NaN or infinite term shows in its magnitude
        _check_finite(values)
    residual = np.abs(total) / np.maximum(magnitude, scale)
    if residual.ndim == 0:
        return residual.reshape(1)
    return residual.reshape(residual.shape[0], -1).max(axis=1)


def component_max_residual(terms: list, scale: float) -> float:
    """The largest of :func:`component_residual` over the states (NaN if any is), without the per-state array.

    A NaN or infinite term makes its state's residual NaN (inf / inf, or NaN),
    so the terms need a finiteness test only when the largest residual is not
    finite.
    """
    values, total, magnitude = _sums(terms)
    np.abs(total, out=total)
    np.maximum(magnitude, scale, out=magnitude)
    with np.errstate(invalid="ignore"):  # inf / inf of a non-finite term: raised below, not warned
        np.divide(total, magnitude, out=total)
    worst = float(np.max(total))
    if not math.isfinite(worst):
        _check_finite(values)
    return worst
