r"""Paper entries: one printed equation each, with its corrected form.

An entry is a function ``terms(ctx, corrected) -> {component: [terms]}``:
for each component of the equation, the list of its additive terms moved to
one side, so that the equation says their sum is zero. Printed terms are
plain arrays (over the sampled states); terms that come from Pinocchio are
wrapped with :func:`true` so that the dimensional analysis knows them apart.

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
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: An equation holds when its relative residual stays below this at every
#: sampled state [-] (the issue's threshold; rounding gives ~1e-13).
HOLDS_TOLERANCE = 1e-9

SECTIONS = (
    "2 System description",
    "3 Case I: SE(2)",
    "3 Case II: SE(2) x S^1",
    "3 Case II: reduced dynamics",
    "Appendix",
)


class TrueTerm:
    """A term computed from Pinocchio (the truth side of an entry)."""

    __slots__ = ("value",)

    def __init__(self, value):
        self.value = value


def true(value) -> TrueTerm:
    """Mark ``value`` as a truth-side term."""
    return TrueTerm(value)


def term_value(term) -> np.ndarray:
    """The array of a term, whichever side it is on."""
    return np.asarray(term.value if isinstance(term, TrueTerm) else term)


Terms = dict[str, list]


class SharedComponent(tuple):
    """The terms of a component that several entries evaluate (a memoized expression's, read-only arrays).

    Its residual against a scale is computed once (:func:`component_max_residual`):
    D = span{X1, X2, X3} is X1, X2 and X3 in D, the same components term for
    term. Only a memo may make one, from terms that no caller changes.
    """

    def __new__(cls, terms):
        """The terms, their arrays made read-only."""
        for term in terms:
            value = term.value if isinstance(term, TrueTerm) else term
            if isinstance(value, np.ndarray):
                value.flags.writeable = False
        return super().__new__(cls, terms)

    def __init__(self, terms):
        super().__init__()
        #: Largest residual of these terms, by scale.
        self.residuals: dict[float, float] = {}


@dataclass(frozen=True)
class Entry:
    r"""One equation of the paper, as printed and as corrected.

    Attributes:
        id: Its LaTeX label, ``label.part`` when a label holds several
            equations, or a documented id for an unlabelled one.
        section: Paper section (one of :data:`SECTIONS`).
        title: What the equation says, in a few words.
        printed_latex: The equation as printed (LaTeX, typos kept).
        terms: ``terms(ctx, corrected)`` (see the module docstring).
        dims: Units of each component, e.g. ``{"": "kg m^2 s^-2"}``.
        corrected_latex: The corrected form, or None when the printed one
            holds under the primary reading.
        extended_latex: For an entry that holds as printed only without
            inputs: the same equation with the motor torques added (evaluated
            with random torques), else None.
        corrected_inputs: The corrected form contains the motor torques, so it
            is also evaluated with random torques (the body taking the
            reaction), where it must hold too.
        diagnosis: One line: what is wrong, or why it holds.
        has_inputs: The printed form contains torque symbols (decides the
            primary torque reading).
        explicit: The entry is written in the paper's robot symbols (m_b, b,
            I_Bxx...), so it needs :class:`WipParameters`; general forms
            (curvature formula, momentum equation, ...) are evaluated with
            Pinocchio ingredients only.
        notes: Ambiguities of the printed form and how it is read.
        label: The LaTeX ``\label`` when the equation has one.
        vacuous_without_torque: With zero torque every term of the printed
            form vanishes (0 = 0), so holding there says nothing; the report
            says so beside that reading.
        figures: ``figures(params) -> str``: figures of this robot that the
            diagnosis refers to (None when it refers to none).
        term_labels: For each component, the printed terms in the paper's
            notation, in the order ``terms`` returns them (moved to one side),
            so that the units line names the term that carries each unit.
    """

    id: str
    section: str
    title: str
    printed_latex: str
    terms: Callable[..., Terms]
    dims: dict[str, str]
    corrected_latex: str | None = None
    extended_latex: str | None = None
    corrected_inputs: bool = False
    diagnosis: str = ""
    has_inputs: bool = False
    explicit: bool = True
    notes: str = ""
    label: str | None = None
    vacuous_without_torque: bool = False
    figures: Callable[[Any], str] | None = None
    term_labels: dict[str, tuple[str, ...]] = field(default_factory=dict)

    def units_of(self, component: str) -> str:
        """Declared units of a component (a single declaration covers them all)."""
        if component in self.dims:
            return self.dims[component]
        if "" in self.dims:
            return self.dims[""]
        raise KeyError(f"{self.id}: component {component!r} has no declared units")

    @property
    def has_correction(self) -> bool:
        """Whether a corrected form exists (the printed one fails)."""
        return self.corrected_latex is not None

    @property
    def has_alternative(self) -> bool:
        """Whether ``terms(ctx, corrected=True)`` gives a corrected or extended form."""
        return self.corrected_latex is not None or self.extended_latex is not None

    @property
    def alternative_with_inputs(self) -> bool:
        """Whether the corrected or extended form is also checked with random torques."""
        return self.extended_latex is not None or self.corrected_inputs


@dataclass
class Registry:
    """The ordered list of entries, filled by the ``entries_*`` modules."""

    entries: list[Entry] = field(default_factory=list)

    def add(self, entry: Entry) -> Entry:
        """Register ``entry`` (ids must be unique)."""
        if any(e.id == entry.id for e in self.entries):
            raise ValueError(f"duplicate paper entry id {entry.id!r}")
        if entry.section not in SECTIONS:
            raise ValueError(f"unknown section {entry.section!r} for {entry.id!r}")
        self.entries.append(entry)
        return entry


REGISTRY = Registry()


def entry(
    id: str,
    *,
    section: str,
    title: str,
    printed: str,
    dims: str | dict[str, str],
    corrected: str | None = None,
    extended: str | None = None,
    corrected_inputs: bool = False,
    diagnosis: str = "",
    has_inputs: bool = False,
    explicit: bool = True,
    notes: str = "",
    label: str | None = None,
    vacuous_without_torque: bool = False,
    figures: Callable[[Any], str] | None = None,
    term_labels: dict[str, tuple[str, ...]] | None = None,
):
    """Decorator registering ``fn(ctx, corrected)`` as a paper entry.

    ``fn`` may return a list of terms (one component) or a dict of
    component name to list of terms.
    """

    def register(fn):
        def terms(ctx, corrected: bool = False) -> Terms:
            out = fn(ctx, corrected)
            return out if isinstance(out, dict) else {"": out}

        units = dims if isinstance(dims, dict) else {"": dims}
        REGISTRY.add(
            Entry(
                id=id,
                section=section,
                title=title,
                printed_latex=printed,
                terms=terms,
                dims=units,
                corrected_latex=corrected,
                extended_latex=extended,
                corrected_inputs=corrected_inputs or has_inputs,
                diagnosis=diagnosis,
                has_inputs=has_inputs,
                explicit=explicit,
                notes=notes,
                label=label,
                vacuous_without_torque=vacuous_without_torque,
                figures=figures,
                term_labels=term_labels or {},
            )
        )
        return fn

    return register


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
    if isinstance(terms, SharedComponent):
        if scale not in terms.residuals:
            terms.residuals[scale] = _max_residual(terms, scale)  # a non-finite term raises, uncached
        return terms.residuals[scale]
    return _max_residual(terms, scale)


def _max_residual(terms, scale: float) -> float:
    values, total, magnitude = _sums(terms)
    np.abs(total, out=total)
    np.maximum(magnitude, scale, out=magnitude)
    with np.errstate(invalid="ignore"):  # inf / inf of a non-finite term: raised below, not warned
        np.divide(total, magnitude, out=total)
    worst = float(np.max(total))
    if not math.isfinite(worst):
        _check_finite(values)
    return worst
