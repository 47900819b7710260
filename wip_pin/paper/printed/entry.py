r"""Paper entries: one printed equation each, with its corrected form.

An entry is a function ``terms(ctx, corrected) -> {component: [terms]}``:
for each component of the equation, the list of its additive terms moved to
one side, so that the equation says their sum is zero. Printed terms are
plain arrays (over the sampled states); terms that come from Pinocchio are
wrapped with :func:`true` so that the dimensional analysis knows them apart.
``ctx`` gives the paper's symbols and the true quantities by name; an entry
declares (``depends_on``) the reading fields its terms depend on, and may
read only quantities that depend on no other fields (the check enforces it). The
residual of the terms is :mod:`wip_pin.paper.residuals`'.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

#: The fields of a reading an entry may depend on (see :mod:`wip_pin.paper.readings`).
READING_FIELDS = ("track", "wheel_angles", "torque")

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
        term_labels: For each component, the printed terms in the paper's
            notation, in the order ``terms`` returns them (moved to one side),
            so that the units line names the term that carries each unit.
        depends_on: The reading fields (``track``, ``wheel_angles``,
            ``torque``) the printed and the corrected terms depend on; under
            readings that differ in other fields only they are the same.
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
    term_labels: dict[str, tuple[str, ...]] = field(default_factory=dict)
    depends_on: frozenset[str] = frozenset()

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


def _reading_fields(fields: tuple[str, ...], entry_id: str) -> frozenset[str]:
    unknown = sorted(set(fields) - set(READING_FIELDS))
    if unknown:
        raise ValueError(f"{entry_id}: unknown reading fields {unknown} (valid: {', '.join(READING_FIELDS)})")
    return frozenset(fields)


def shared_expression(*depends_on: str):
    """Declare ``fn(ctx, *args)`` an expression that several entries (or readings) evaluate alike.

    Its value depends on the parameters, the sampled states and the reading
    fields ``depends_on`` only: a context that keeps values (the check's)
    computes it once per batch of states and value of those fields, giving
    ``fn`` a view of itself restricted to them, so that reading anything else
    raises. A view that replaces symbols (a complex step) computes it anew.
    """

    def decorate(fn):
        fields = _reading_fields(depends_on, fn.__qualname__)

        @functools.wraps(fn)
        def evaluate(ctx, *args):
            return ctx.evaluate_expression(fn, fields, args)

        evaluate.depends_on = fields  # type: ignore[attr-defined]
        return evaluate

    return decorate


@dataclass
class Registry:
    """The ordered list of entries, filled by the modules of :mod:`wip_pin.paper.printed`."""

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
    term_labels: dict[str, tuple[str, ...]] | None = None,
    depends_on: tuple[str, ...] = (),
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
                term_labels=term_labels or {},
                depends_on=_reading_fields(depends_on, id),
            )
        )
        return fn

    return register
