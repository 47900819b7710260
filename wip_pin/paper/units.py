r"""Dimensional analysis of the printed equations, by rescaling the robot.

Units are (mass, length, time) exponents, written like ``kg m^2 s^-2``.
The dimension of every additive term is *measured*, not declared: the whole
check is recomputed for a physically similar robot in other units (masses
x2, or lengths x3, or times x5, with every state variable and g rescaled to
match), and a term that scales by 2^a 3^b 5^c has units kg^a m^b s^c.
Pinocchio is dimensionally consistent, so its terms scale with their true
units; a printed term that mixes units (m r^2 + m b cos(alpha)) scales by a
factor that varies from state to state and is reported as inconsistent.
"""

from __future__ import annotations

import math
import re

import numpy as np

#: Unit factors of the three rescaled robots (mass, length, time): distinct
#: primes, so the exponents separate.
RESCALE_FACTORS = (2.0, 3.0, 5.0)

#: Largest deviation of a measured exponent from an integer, and between
#: states, for a term to have definite units [-] (rounding gives ~1e-12).
EXPONENT_TOLERANCE = 1e-6

_UNIT = re.compile(r"^(kg|m|s)(\^(-?\d+))?$")
_ORDER = ("kg", "m", "s")


def parse_units(text: str) -> tuple[int, int, int]:
    """``"kg m^2 s^-2"`` -> (1, 2, -2); ``"1"`` or ``""`` -> (0, 0, 0)."""
    exponents = dict.fromkeys(_ORDER, 0)
    for token in text.split():
        if token == "1":
            continue
        match = _UNIT.match(token)
        if not match:
            raise ValueError(f"bad unit {token!r} in {text!r}")
        exponents[match.group(1)] += int(match.group(3) or 1)
    return (exponents["kg"], exponents["m"], exponents["s"])


def format_units(exponents) -> str:
    """(1, 2, -2) -> ``"kg m^2 s^-2"``; (0, 0, 0) -> ``"1"``."""
    parts = []
    for name, e in zip(_ORDER, exponents, strict=True):
        e = int(e)
        if e == 1:
            parts.append(name)
        elif e != 0:
            parts.append(f"{name}^{e}")
    return " ".join(parts) or "1"


_SUPERSCRIPT = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")


def format_units_unicode(units: str) -> str:
    """``"kg m^2 s^-2"`` -> ``"kg m² s⁻²"`` (the notation of the errata)."""
    out = []
    for part in units.split():
        name, _, power = part.partition("^")
        out.append(name + power.translate(_SUPERSCRIPT))
    return " ".join(out)


def characteristic_scale(exponents, mass: float, length: float, gravity: float) -> float:
    """The size of a quantity with these units for a robot of this mass, length and g.

    Time scale sqrt(length / gravity) (the pendulum's).
    """
    time = math.sqrt(length / gravity)
    a, b, c = exponents
    return mass**a * length**b * time**c


def measure_exponents(
    base: np.ndarray, scaled: list[np.ndarray], zero: float = 0.0
) -> tuple[int, int, int] | None | str:
    """Units of one term from its values for the base and the three rescaled robots.

    Args:
        base: The term for the base robot.
        scaled: The term for the robots rescaled by :data:`RESCALE_FACTORS`.
        zero: Values of ``base`` below this are treated as zero.

    Returns:
        The exponents; None when the term vanishes (units undetermined);
        ``"inconsistent"`` when the scaling factor varies between states or is
        not a power of the unit factor (the term mixes units).
    """
    base = np.asarray(base, dtype=float).ravel()
    mask = np.abs(base) > max(zero, 1e-300)
    if not np.any(mask):
        return None
    exponents = []
    for factor, values in zip(RESCALE_FACTORS, scaled, strict=True):
        values = np.asarray(values, dtype=float).ravel()
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = values[mask] / base[mask]
        if np.any(~np.isfinite(ratio)) or np.any(ratio <= 0):
            return "inconsistent"
        e = np.log(ratio) / math.log(factor)
        if np.max(e) - np.min(e) > EXPONENT_TOLERANCE:
            return "inconsistent"
        mean = float(np.mean(e))
        if abs(mean - round(mean)) > EXPONENT_TOLERANCE:
            return "inconsistent"
        exponents.append(int(round(mean)))
    return tuple(exponents)  # type: ignore[return-value]


def measure_exponents_many(
    terms: list[tuple[np.ndarray, list[np.ndarray], float]],
) -> list[tuple[int, int, int] | None | str]:
    """:func:`measure_exponents` of many terms at once (the same results, a few numpy calls in all).

    The unit analysis measures some 400 small terms (a few states each); one
    call per term costs some 40 numpy calls of fixed overhead. Here every
    term's values are concatenated and the per-term tests are segment
    reductions. A term whose scaled values do not have its base's size is
    measured by :func:`measure_exponents` (which then raises as it would).

    Args:
        terms: (base, scaled, zero) per term, as for :func:`measure_exponents`.

    Returns:
        One result per term, in order.
    """
    results: list[tuple[int, int, int] | None | str] = [None] * len(terms)
    bases: list[np.ndarray] = []
    scaled_values: list[list[np.ndarray]] = [[] for _ in RESCALE_FACTORS]
    zeros: list[np.ndarray] = []
    owners: list[np.ndarray] = []
    for k, (base, scaled, zero) in enumerate(terms):
        flat = np.asarray(base, dtype=float).ravel()
        others = [np.asarray(values, dtype=float).ravel() for values in scaled]
        if len(others) != len(RESCALE_FACTORS) or any(v.shape != flat.shape for v in others):
            results[k] = measure_exponents(base, scaled, zero)
            continue
        bases.append(flat)
        for store, values in zip(scaled_values, others, strict=True):
            store.append(values)
        zeros.append(np.full(flat.shape, max(zero, 1e-300)))
        owners.append(np.full(flat.shape, k))
    if not bases:
        return results
    base = np.concatenate(bases)
    owner = np.concatenate(owners)
    keep = np.abs(base) > np.concatenate(zeros)
    measured = np.unique(owner[keep])  # terms with a nonvanishing value (the others stay None)
    if measured.size == 0:
        return results
    owner = owner[keep]
    starts = np.searchsorted(owner, measured)  # the kept values are grouped by term, in order
    counts = np.diff(np.append(starts, owner.size))
    inconsistent = np.zeros(measured.size, dtype=bool)
    exponents = []
    for factor, store in zip(RESCALE_FACTORS, scaled_values, strict=True):
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.concatenate(store)[keep] / base[keep]
        bad = ~np.isfinite(ratio) | (ratio <= 0)
        inconsistent |= np.add.reduceat(bad.astype(np.intp), starts) > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            e = np.log(np.where(bad, 1.0, ratio)) / math.log(factor)
        spread = np.maximum.reduceat(e, starts) - np.minimum.reduceat(e, starts)
        mean = np.add.reduceat(e, starts) / counts
        inconsistent |= (spread > EXPONENT_TOLERANCE) | (np.abs(mean - np.round(mean)) > EXPONENT_TOLERANCE)
        exponents.append(np.round(mean))
    for i, k in enumerate(measured.tolist()):
        results[k] = (
            "inconsistent" if inconsistent[i] else (int(exponents[0][i]), int(exponents[1][i]), int(exponents[2][i]))
        )
    return results
