"""The reading fields each truth quantity and each entry declares are the ones its value depends on.

The check computes a quantity once per value of its declared fields and
evaluates an entry once per combination of its own, so a declaration that
omits a field would silently reuse another reading's value. Here every
quantity and every entry is computed without the declarations (every value
sees the whole reading, nothing is kept) under all twelve readings: readings
that differ only in undeclared fields must give the very same values. And
every declared field is needed: without it, the computation reads something
that depends on it (and raises). A declared field may leave a value unchanged
(dV/dq in paper coordinates is the same in both wheel-angle conventions, but
is computed with P, which is not), never the other way round.
"""

from collections.abc import Callable
from dataclasses import replace

import numpy as np
import pytest

import wip_pin
from wip_pin.paper import REGISTRY, run_check
from wip_pin.paper.check import CheckError, entry_context, evaluate_entry, robot_scales
from wip_pin.paper.printed.entry import Entry, term_value
from wip_pin.paper.printed.symmetry import printed_action
from wip_pin.paper.readings import ALL_READINGS, Reading
from wip_pin.paper.truth.context import Context
from wip_pin.paper.truth.pinocchio import Truth
from wip_pin.paper.truth.quantity import QUANTITIES, READING_FIELDS, Quantity, UndeclaredDependencyError
from wip_pin.paper.truth.sample import sample_states


@pytest.fixture(scope="module")
def truth():
    return Truth(wip_pin.load_wip(wip_pin.WipParameters.default()), sample_states(12, seed=11))


def _reference(truth, reading):
    """A context that enforces no declaration and keeps nothing: every value computed from the whole reading."""
    return Context(truth, reading, None, printed_action, strict=False)


def _arrays(value) -> list[np.ndarray]:
    """Every number in a value (arrays, floats, nested tuples and lists, term lists, dicts of components)."""
    if isinstance(value, dict):
        return [a for key in sorted(value) for a in _arrays(value[key])]
    if isinstance(value, (tuple, list)):
        return [a for item in value for a in _arrays(item)]
    return [np.asarray(term_value(value), dtype=float)]


def _same(a, b) -> bool:
    left, right = _arrays(a), _arrays(b)
    if len(left) != len(right):
        return False
    return all(x.shape == y.shape and np.array_equal(x, y) for x, y in zip(left, right, strict=True))


def _varying(reading: Reading, field: str) -> list[Reading]:
    """The readings that differ from ``reading`` in ``field`` only."""
    return [
        r
        for r in ALL_READINGS
        if getattr(r, field) != getattr(reading, field)
        and all(getattr(r, other) == getattr(reading, other) for other in READING_FIELDS if other != field)
    ]


def _check_independence(name: str, declared, values: dict[Reading, object]):
    for field in READING_FIELDS:
        if field not in declared:
            changes = [r.name for r in ALL_READINGS for o in _varying(r, field) if not _same(values[r], values[o])]
            assert not changes, f"{name} depends on {field!r}, which it does not declare (see {changes[:2]})"


def _raises_without(compute, declared, field: str) -> bool:
    """Whether ``compute(fields)`` raises, under some reading, for the declared fields but ``field``."""
    for reading in ALL_READINGS:
        try:
            compute(reading, declared - {field})
        except UndeclaredDependencyError:
            return True
    return False


def _value_of(truth, name: str, reading: Reading):
    value = getattr(_reference(truth, reading), name)
    if isinstance(value, Callable):  # a function of velocities (true_lagrangian_five): at one velocity
        value = value(truth.sample.w_free)
    return value


@pytest.mark.parametrize("name", sorted(QUANTITIES))
def test_each_quantity_depends_on_the_fields_it_declares(truth, name):
    values = {reading: _value_of(truth, name, reading) for reading in ALL_READINGS}
    declared = QUANTITIES[name].depends_on
    _check_independence(name, declared, values)

    def compute(reading, fields):
        QUANTITIES[name].compute(Context(truth, reading, {}, printed_action, fields))

    for field in declared:
        assert _raises_without(compute, declared, field), f"{name} declares {field!r} but reads nothing of it"


@pytest.mark.parametrize("entry", REGISTRY.entries, ids=lambda e: e.id)
def test_each_entry_depends_on_the_fields_it_declares(truth, entry):
    forms = (False, True) if entry.has_alternative else (False,)
    values = {reading: [entry.terms(_reference(truth, reading), form) for form in forms] for reading in ALL_READINGS}
    _check_independence(entry.id, entry.depends_on, values)

    def compute(reading, fields):
        view = Context(truth, reading, {}, printed_action).view(fields, for_entry=True)
        for form in forms:
            entry.terms(view, form)

    for field in entry.depends_on:
        assert _raises_without(compute, entry.depends_on, field), (
            f"{entry.id} declares {field!r} but reads nothing of it"
        )


def test_the_check_reports_each_reading_as_evaluated_on_its_own(truth):
    """Evaluated once per combination of its declared fields, an entry's residual is the one of every reading."""
    report = run_check(truth.wip, states=12, seed=11, units=False)
    robot = robot_scales(truth.wip)
    for reading in ALL_READINGS:
        context = _reference(truth, reading)
        for result in report.results:
            direct = evaluate_entry(result.entry, context, False, robot)
            reported = next(r.max_rel_residual for r in result.readings if r.reading == reading)
            assert direct == reported, (result.entry.id, reading.name)


def test_an_entry_reading_an_undeclared_field_is_an_error():
    def torque_terms(ctx, corrected=False):
        return {"": [ctx.tau1, -ctx.tau1]}

    undeclared = Entry(
        id="t", section="Appendix", title="t", printed_latex="x", terms=torque_terms, dims={"": "kg m^2 s^-2"}
    )
    with pytest.raises(CheckError, match="torque"):
        run_check(wip_pin.WipParameters.default(), states=3, entries=[undeclared], units=False)
    declared = replace(undeclared, depends_on=frozenset({"torque"}))
    assert run_check(wip_pin.WipParameters.default(), states=3, entries=[declared], units=False).results


def test_an_entry_reads_quantities_not_the_truth_or_the_reading(truth):
    view = entry_context(REGISTRY.entries[0], Context(truth, ALL_READINGS[0], {}, printed_action))
    for name in ("truth", "reading"):
        with pytest.raises(UndeclaredDependencyError):
            getattr(view, name)


def test_a_quantity_that_omits_a_field_it_reads_raises(truth, monkeypatch):
    """A torque-dependent quantity declared torque-free cannot reuse a zero-torque value: it raises."""

    def reads_a_rate(ctx):
        return ctx.true_pdot

    def reads_the_reading(ctx):
        return ctx.reading.torque

    for fn in (reads_a_rate, reads_the_reading):
        monkeypatch.setitem(QUANTITIES, fn.__name__, Quantity(fn.__name__, frozenset(), fn))
    context = Context(truth, Reading("full", "absolute", "random"), {}, printed_action)
    with pytest.raises(UndeclaredDependencyError, match="torque"):
        _ = context.reads_a_rate
    with pytest.raises(UndeclaredDependencyError, match="torque"):
        _ = context.reads_the_reading
