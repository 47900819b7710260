r"""Run every paper entry under every reading against the Pinocchio truth.

:func:`run_check` samples states, computes the truth once per chunk of
states (:class:`~wip_pin.paper.truth.pinocchio.Truth`), evaluates every
entry's printed form under the twelve readings (once for each combination of
the reading fields it declares) and its corrected form under the primary
reading, and measures the units of every printed term on a rescaled robot.
The truth quantities of a chunk are computed once, in one cache shared by the
contexts of every reading (:class:`~wip_pin.paper.truth.context.Context`).
"""

from __future__ import annotations

import contextlib
import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from wip_pin.engine.model import WipModel, load_wip
from wip_pin.exceptions import StateError
from wip_pin.paper.printed.entry import REGISTRY, SECTIONS, Entry, TrueTerm
from wip_pin.paper.printed.symmetry import printed_action
from wip_pin.paper.readings import ALL_READINGS, Reading, primary_reading
from wip_pin.paper.residuals import HOLDS_TOLERANCE, NonFiniteTermError, component_max_residual
from wip_pin.paper.truth.context import Context
from wip_pin.paper.truth.pinocchio import Truth
from wip_pin.paper.truth.quantity import READING_FIELDS, UndeclaredDependencyError
from wip_pin.paper.truth.sample import StateSample, rescale_parameters, rescale_sample, sample_states
from wip_pin.paper.units import RESCALE_FACTORS, characteristic_scale, format_units, measure_exponents_many, parse_units
from wip_pin.robot.parameters import WipParameters
from wip_pin.robot.urdf_writer import build_urdf
from wip_pin.workers import check_jobs, map_in_workers, usable_cpus

#: States per chunk, the unit of work of one process: bounds memory ((N, 6, 6)
#: arrays: about 0.15 GB of working set per process) while the per-call cost
#: of numpy and of the entries' Python is spread over many states; the arrays
#: of a larger chunk outgrow the caches and cost more per state
#: (docs/performance.md).
CHUNK_STATES = 8192

#: Most states one check evaluates: minutes at the check's speed
#: (docs/performance.md); memory does not grow with the count (one chunk of
#: CHUNK_STATES at a time per process), time does.
MAX_STATES = 10_000_000

#: A printed term smaller than this fraction of its component's scale is
#: treated as zero by the dimensional analysis (rounding noise has no units).
ZERO_TERM_FRACTION = 1e-12

#: States used for the dimensional analysis (any generic states do).
UNIT_STATES = 6

#: The physical reading with inputs: the dimensional analysis uses it (inputs
#: nonzero), and corrected or extended forms with inputs must hold under it.
UNIT_READING = Reading("full", "absolute", "random")


#: What an entry written in the paper's robot symbols says for a robot that has none (the reason is the report's).
NEEDS_PAPER_SYMBOLS = "needs the paper's robot symbols (m_b, b, I_Bxx, ...), which this robot does not have"

#: The paper's robot symbols a context has only for a robot that WipParameters expresses.
PAPER_SYMBOLS = frozenset({"m_b", "m_W", "b", "I_Bxx", "I_Byy", "I_Bzz", "I_Wyy", "I_Wzz", "g", "m_total"})


def _needs_paper_symbols(entry: Entry, ctx) -> bool:
    """Whether ``entry`` reads a robot symbol that ``ctx`` lacks (r and d every robot has)."""
    view = entry_context(entry, ctx)
    try:
        entry.terms(view, False)
        if entry.has_alternative:
            entry.terms(view, True)
    except AttributeError as exc:
        if exc.name in PAPER_SYMBOLS:
            return True
        raise
    return False


class CheckError(RuntimeError):
    """An entry could not be evaluated (a bug of ours, never a verdict)."""


@dataclass
class ReadingResult:
    """Verdict of one entry under one reading."""

    reading: Reading
    max_rel_residual: float

    @property
    def verdict(self) -> str:
        """``holds`` or ``fails``."""
        return "holds" if self.max_rel_residual < HOLDS_TOLERANCE else "fails"


@dataclass
class TermUnits:
    """Measured units of the printed terms of one component."""

    component: str
    declared: str
    terms: list[str]

    @property
    def consistent(self) -> bool:
        """Every printed term has the declared units (vanishing terms excepted)."""
        return all(t in (self.declared, "0") for t in self.terms)


@dataclass
class EntryResult:
    """Everything the report says about one entry."""

    entry: Entry
    readings: list[ReadingResult] = field(default_factory=list)
    alternative_max_rel_residual: float | None = None
    units: list[TermUnits] = field(default_factory=list)
    not_evaluable: str | None = None

    @property
    def primary(self) -> Reading:
        """The entry's primary reading."""
        return primary_reading(self.entry.has_inputs)

    @property
    def primary_result(self) -> ReadingResult | None:
        """The result under the primary reading."""
        return next((r for r in self.readings if r.reading == self.primary), None)

    @property
    def verdict(self) -> str:
        """``holds``, ``fails`` or ``not evaluable`` (primary reading)."""
        if self.not_evaluable:
            return "not evaluable"
        result = self.primary_result
        assert result is not None
        return result.verdict

    @property
    def max_rel_residual(self) -> float | None:
        """Largest relative residual under the primary reading."""
        result = self.primary_result
        return None if result is None else result.max_rel_residual

    @property
    def holds_under(self) -> list[Reading]:
        """Readings under which the printed form holds."""
        return [r.reading for r in self.readings if r.verdict == "holds"]

    @property
    def corrected_max_rel_residual(self) -> float | None:
        """Largest residual of the corrected form (primary reading, and random torques when it has inputs)."""
        return self.alternative_max_rel_residual if self.entry.has_correction else None

    @property
    def extended_max_rel_residual(self) -> float | None:
        """Largest residual of the extended form (with random torques)."""
        return self.alternative_max_rel_residual if self.entry.extended_latex is not None else None

    @property
    def corrected_holds(self) -> bool | None:
        """Whether the corrected (or extended) form holds (None without one)."""
        if self.alternative_max_rel_residual is None:
            return None
        return self.alternative_max_rel_residual < HOLDS_TOLERANCE

    @property
    def dimensionally_consistent(self) -> bool | None:
        """All printed terms in the declared units (None when not measured)."""
        if not self.units:
            return None
        return all(u.consistent for u in self.units)


@dataclass
class CheckReport:
    """The result of :func:`run_check`."""

    robot: WipParameters | None
    robot_source: str
    states: int
    seed: int
    results: list[EntryResult]
    seconds: float
    not_evaluable_reason: str | None = None

    @property
    def failures_of_corrections(self) -> list[EntryResult]:
        """Entries whose corrected form does not hold: bugs of ours."""
        return [r for r in self.results if r.corrected_holds is False]

    def result(self, entry_id: str) -> EntryResult:
        """The result of one entry, by id."""
        for r in self.results:
            if r.entry.id == entry_id:
                return r
        raise KeyError(entry_id)


def robot_scales(wip: WipModel) -> tuple[float, float, float]:
    """(mass, length, gravity) scales of the robot for the residual floor."""
    mass = float(sum(inertia.mass for inertia in wip.model.inertias))
    structure = wip.structure
    length = float(np.linalg.norm(structure.body.com - structure.axle_midpoint))
    return mass, max(length, wip.wheel_radius), wip.gravity


def readings_for(fields: frozenset[str]) -> dict[Reading, list[Reading]]:
    """The readings an entry that depends on ``fields`` is evaluated under, each with the readings it stands for.

    A field the entry does not depend on takes its value in the reference
    reading (full track, absolute wheel angles, zero torque); the readings
    that differ from one of these in such fields only get its result.
    """
    reference = ALL_READINGS[0]
    groups: dict[Reading, list[Reading]] = {}
    for reading in ALL_READINGS:
        representative = Reading(*(getattr(reading if name in fields else reference, name) for name in READING_FIELDS))
        groups.setdefault(representative, []).append(reading)
    return groups


def component_scale(entry: Entry, component: str, robot: tuple[float, float, float]) -> float:
    """Characteristic scale S of a component of an entry: its declared units at the robot's (mass, length, gravity)."""
    mass, length, gravity = robot
    return characteristic_scale(parse_units(entry.units_of(component)), mass, length, gravity)


def build_context(truth: Truth, reading: Reading, cache: dict | None = None) -> Context:
    """A context of the paper check: ``truth`` under ``reading``, states moved by the printed group action.

    Args:
        truth: Pinocchio's quantities at the states.
        reading: The reading.
        cache: Where the truth quantities are kept (one per batch of states,
            shared by the contexts of every reading); None keeps none.
    """
    return Context(truth, reading, cache, printed_action)


def entry_context(entry: Entry, ctx: Context) -> Context:
    """The view of ``ctx`` an entry is evaluated with: it sees only the reading fields it declares."""
    return ctx.view(entry.depends_on, for_entry=True)


def evaluate_entry(entry: Entry, ctx: Context, corrected: bool, robot: tuple[float, float, float]) -> float:
    """The largest relative residual of an entry's printed (or corrected) form at a context.

    Raises:
        CheckError: A term is not finite, or the entry read what it does not declare.
    """
    try:
        components = entry.terms(entry_context(entry, ctx), corrected)
    except NonFiniteTermError:
        raise CheckError(f"{entry.id}: a term is not finite") from None
    except UndeclaredDependencyError as exc:
        raise CheckError(f"{entry.id}: {exc}") from None
    worst = 0.0
    for name, terms in components.items():
        try:
            value = component_max_residual(terms, component_scale(entry, name, robot))
        except NonFiniteTermError:
            raise CheckError(f"{entry.id}: a term of component {name!r} is not finite") from None
        if not math.isfinite(value):
            raise CheckError(f"{entry.id}: residual of {name!r} is not finite")
        worst = max(worst, value)
    return worst


def _unit_robot(wip: WipModel, params: WipParameters) -> WipModel:
    """The robot of ``params``: ``wip`` itself when it is that robot (its URDF generated from them)."""
    if wip.params == params and wip.urdf == build_urdf(params) and wip.gravity == params.gravity:
        return wip
    return load_wip(params)


def _unit_analysis(
    wip: WipModel, params: WipParameters, sample: StateSample, entries: list[Entry], scales
) -> dict[str, list[TermUnits]]:
    """Measured units of each printed term, from the base and three rescaled robots."""
    base = Truth(_unit_robot(wip, params), sample)  # tests that the constraints are constant
    contexts = [build_context(base, UNIT_READING, {})]
    for axis, factor in enumerate(RESCALE_FACTORS):
        units = [1.0, 1.0, 1.0]
        units[axis] = factor
        scaled = Truth(
            load_wip(rescale_parameters(params, *units)), rescale_sample(sample, *units), constant_constraints=True
        )
        contexts.append(build_context(scaled, UNIT_READING, {}))
    # every printed term's values on the four robots, measured in one batch
    measurements: list[tuple[np.ndarray, list[np.ndarray], float]] = []
    layout: dict[str, list[tuple[str, str, list[int]]]] = {}
    for entry in entries:
        evaluations = [entry.terms(entry_context(entry, ctx), False) for ctx in contexts]
        rows = []
        for name, terms in evaluations[0].items():
            zero = ZERO_TERM_FRACTION * component_scale(entry, name, scales)
            slots = []
            for k, term in enumerate(terms):
                if isinstance(term, TrueTerm):
                    continue
                values = [np.asarray(ev[name][k], dtype=float) for ev in evaluations]
                slots.append(len(measurements))
                measurements.append((values[0], values[1:], zero))
            rows.append((name, format_units(parse_units(entry.units_of(name))), slots))
        layout[entry.id] = rows
    measured = measure_exponents_many(measurements)
    out: dict[str, list[TermUnits]] = {}
    for entry_id, rows in layout.items():
        results = []
        for name, declared, slots in rows:
            terms_units = []
            for slot in slots:
                exponents = measured[slot]
                if exponents is None:
                    terms_units.append("0")
                elif exponents == "inconsistent":
                    terms_units.append("inconsistent")
                else:
                    terms_units.append(format_units(exponents))
            results.append(TermUnits(name, declared, terms_units))
        out[entry_id] = results
    return out


#: Largest relative change of M(q) when only x, y, theta and the wheel angles
#: change, for the truth side's assumption M = M(alpha) [-] (rounding: 1e-15).
SYMMETRY_TOLERANCE = 1e-12


def truth_symmetry_failure(wip: WipModel, samples: int = 8, seed: int = 0) -> str | None:
    """Why M(q) depends on more than the pitch (which the truth side assumes), or None.

    True for the paper's robot and for any robot whose wheels are balanced and
    axisymmetric (a COM off the body axis or products of body inertia keep it);
    a wheel whose mass or inertia is not symmetric about its axle breaks it.
    """
    rng = np.random.default_rng(seed)
    for _ in range(samples):
        alpha = float(rng.uniform(-1.0, 1.0))
        base = pin.crba(wip.model, wip.data, wip.configuration(alpha=alpha)).copy()
        x, y, theta, phi_left, phi_right = (float(value) for value in rng.uniform(-3.0, 3.0, 5))
        moved = wip.configuration(x=x, y=y, theta=theta, alpha=alpha, phi_left=phi_left, phi_right=phi_right)
        other = pin.crba(wip.model, wip.data, moved)
        change = float(np.max(np.abs(other - base)))
        if change > SYMMETRY_TOLERANCE * float(np.max(np.abs(base))):
            return f"it changes by {change:.3g} with the heading or the wheel angles (an unbalanced wheel?)"
    return None


def check_sizes(states: int, seed: int) -> None:
    """Raise :class:`StateError` unless the sample size and seed are valid."""
    if isinstance(states, bool) or not isinstance(states, (int, np.integer)) or not 1 <= states <= MAX_STATES:
        raise StateError("states", states, f"a whole number of states >= 1 and at most {MAX_STATES}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise StateError("seed", seed, "a whole number >= 0")


def _chunk_worst(
    wip: WipModel,
    states: int,
    seed: int,
    evaluable: list[Entry],
    plans: dict[str, dict[Reading, list[Reading]]],
    scales: tuple[float, float, float],
    chunk_start: int,
) -> tuple[dict[tuple[str, Reading], float], dict[str, float]]:
    """The worst residual of each (entry, reading), and of each alternative form, over one chunk of states.

    The chunk is states ``chunk_start`` to ``chunk_start + CHUNK_STATES`` of the
    ``states`` drawn with ``seed`` (drawn on its own: memory is bounded by one chunk).
    """
    chunk = sample_states(states, seed, chunk_start, min(states, chunk_start + CHUNK_STATES))
    truth = Truth(wip, chunk)
    cache: dict = {}  # the truth quantities of this chunk, shared by every reading
    contexts = {reading: build_context(truth, reading, cache) for reading in ALL_READINGS}
    worst: dict[tuple[str, Reading], float] = {}
    worst_alternative: dict[str, float] = {}
    for e in evaluable:
        for representative, readings in plans[e.id].items():
            value = evaluate_entry(e, contexts[representative], False, scales)
            for reading in readings:
                worst[(e.id, reading)] = max(worst.get((e.id, reading), 0.0), value)
        if e.has_alternative:
            alternative_readings = {primary_reading(e.has_inputs)}
            if e.alternative_with_inputs:
                alternative_readings.add(UNIT_READING)
            for reading in sorted(alternative_readings):
                value = evaluate_entry(e, contexts[reading], True, scales)
                worst_alternative[e.id] = max(worst_alternative.get(e.id, 0.0), value)
    return worst, worst_alternative


def run_check(
    source: WipModel | WipParameters,
    states: int = 200,
    seed: int = 0,
    entries: list[Entry] | None = None,
    progress: Callable[[int, int], None] | None = None,
    units: bool = True,
    jobs: int | None = None,
) -> CheckReport:
    """Evaluate the paper's equations on ``states`` random states of a robot.

    Args:
        source: The robot (a loaded model or its parameters).
        states: Number of random states (alpha in (-1.2, 1.2) rad, velocities
            and torques of order one).
        seed: Seed of the states.
        entries: The entries to evaluate (default: all).
        progress: Called with (states done, states) after each chunk.
        units: Run the dimensional analysis.
        jobs: Worker processes for the chunks of :data:`CHUNK_STATES` states
            (default: one per usable CPU; at most one per chunk, so up to
            CHUNK_STATES states run in this process). The report is the same,
            to the bit, for any number.

    Returns:
        The :class:`CheckReport`.

    Raises:
        StateError: For an invalid number of states, seed or jobs.
        WorkerError: When a worker process dies.
        CheckError: When an entry cannot be evaluated (a bug of ours).
    """
    check_sizes(states, seed)
    jobs = usable_cpus() if jobs is None else check_jobs(jobs)
    start = time.perf_counter()
    wip = source if isinstance(source, WipModel) else load_wip(source)
    # in the paper's order: by section, then as registered (the entry modules follow the text)
    selected = sorted(entries if entries is not None else REGISTRY.entries, key=lambda e: SECTIONS.index(e.section))
    results = {e.id: EntryResult(e) for e in selected}
    reason = None
    if wip.params is None:
        reason = wip.params_unavailable_reason or "the robot cannot be expressed as WipParameters"
        symmetry = truth_symmetry_failure(wip)
        if symmetry is not None:
            for e in selected:
                results[e.id].not_evaluable = f"the truth side needs M to depend on the pitch only: {symmetry}"
        else:  # an explicit entry that reads only r, d and the motion (constraint_eqn1...) is still evaluated
            probe = build_context(Truth(wip, sample_states(2, seed)), primary_reading(False), {})
            for e in selected:
                if e.explicit and _needs_paper_symbols(e, probe):
                    results[e.id].not_evaluable = NEEDS_PAPER_SYMBOLS
    evaluable = [e for e in selected if not results[e.id].not_evaluable]
    scales = robot_scales(wip)
    worst = {(e.id, reading): 0.0 for e in evaluable for reading in ALL_READINGS}
    worst_alternative = {e.id: 0.0 for e in evaluable if e.has_alternative}
    plans = {e.id: readings_for(e.depends_on) for e in evaluable}
    chunk_job = functools.partial(_chunk_worst, wip, states, seed, evaluable, plans, scales)
    chunk_starts = range(0, states, CHUNK_STATES) if evaluable else range(0)
    done = 0
    # chunks in worker processes when there are several; the worst over chunks is a maximum, so the
    # order in which they come back does not change a bit of the report
    measured_units: dict[str, list[TermUnits]] = {}

    def measure_units() -> None:  # the parent's part while the workers run: independent of the chunks
        if units and evaluable and wip.params is not None:
            unit_sample = sample_states(UNIT_STATES, seed + 1)
            measured_units.update(_unit_analysis(wip, wip.params, unit_sample, evaluable, scales))

    with contextlib.closing(map_in_workers(chunk_job, chunk_starts, jobs, measure_units)) as chunk_results:
        for index, (chunk_worst, chunk_alternative) in chunk_results:
            for key, value in chunk_worst.items():
                worst[key] = max(worst[key], value)
            for entry_id, value in chunk_alternative.items():
                worst_alternative[entry_id] = max(worst_alternative[entry_id], value)
            done += min(states, chunk_starts[index] + CHUNK_STATES) - chunk_starts[index]
            if progress is not None:
                progress(done, states)
    if not evaluable and progress is not None:
        progress(states, states)
    for e in evaluable:
        result = results[e.id]
        result.readings = [ReadingResult(reading, worst[(e.id, reading)]) for reading in ALL_READINGS]
        if e.has_alternative:
            result.alternative_max_rel_residual = worst_alternative[e.id]
    for e in evaluable:
        if e.id in measured_units:
            results[e.id].units = measured_units[e.id]
    return CheckReport(
        robot=wip.params,
        robot_source=wip.source,
        states=states,
        seed=seed,
        results=[results[e.id] for e in selected],
        seconds=time.perf_counter() - start,
        not_evaluable_reason=reason,
    )
