r"""Check a user's equation file against Pinocchio: every statement under every reading.

:func:`run_equations_check` takes a loaded file
(:func:`wip_pin.equations.loader.load_equation_file`), samples states as the
paper check does (:func:`wip_pin.paper.truth.sample.sample_states`), and for each
statement:

1. measures the units of every term by rescaling the robot (masses x2,
   lengths x3, times x5; :func:`wip_pin.paper.units.measure_exponents_many`),
   which fixes each component's characteristic scale;
2. evaluates it under every reading its symbols depend on, among those its
   file's conventions allow, with the paper's relative residual;
3. for a statement that fails under every allowed reading, looks for the
   single change that makes it hold (:mod:`wip_pin.equations.diagnosis`).

A statement holds when, under some allowed reading, its largest relative
residual stays below :data:`~wip_pin.paper.residuals.HOLDS_TOLERANCE` at every
sampled state and component.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from wip_pin.engine.model import WipModel, load_wip
from wip_pin.equations.declarations import Statement, StatementError
from wip_pin.equations.diagnosis import (
    NO_SINGLE_CHANGE,
    Diagnosis,
    diagnose,
    linear_model_row,
    second_evaluation,
)
from wip_pin.equations.evaluation import Evaluation, component_residual, evaluate_component
from wip_pin.equations.expr import add
from wip_pin.equations.linearization import sample_perturbations
from wip_pin.equations.loader import LoadedFile
from wip_pin.equations.readings import (
    ALL_EQUATION_READINGS,
    FIELD_VALUES,
    FIELDS,
    EquationReading,
    primary_equation_reading,
    representative,
)
from wip_pin.equations.symbols import fields_of
from wip_pin.equations.values import EvaluationError, StateValues
from wip_pin.exceptions import StateError
from wip_pin.paper.check import UNIT_STATES, ZERO_TERM_FRACTION, TermUnits, check_sizes
from wip_pin.paper.residuals import HOLDS_TOLERANCE
from wip_pin.paper.truth.sample import sample_states
from wip_pin.paper.units import RESCALE_FACTORS, characteristic_scale, format_units, measure_exponents_many
from wip_pin.robot.parameters import WipParameters


@dataclass
class StatementResult:
    """Everything the report says about one statement (or one error of the file)."""

    statement: Statement | None
    error: StatementError | None = None
    readings: dict[EquationReading, float] = field(default_factory=dict)
    allowed: list[EquationReading] = field(default_factory=list)
    fields: set[str] = field(default_factory=set)
    units: list[TermUnits] = field(default_factory=list)
    diagnosis: str = ""
    corrected: str | None = None
    corrected_max_rel_residual: float | None = None
    #: Units (mass, length, time exponents) of each component, which set its scale.
    exponents: list = field(default_factory=list)
    #: The reading the diagnosis was made under.
    diagnosis_reading: EquationReading | None = None
    #: Further remarks (for constraints: whether those declared together define D).
    notes: str = ""

    @property
    def id(self) -> str:
        """The statement's id (``error@line`` for a statement that could not be declared)."""
        if self.statement is not None:
            return self.statement.id
        assert self.error is not None
        return self.error.id or f"error@{self.error.line}"

    @property
    def line(self) -> int:
        """Its line in the file."""
        return self.statement.line if self.statement is not None else self.error.line  # type: ignore[union-attr]

    @property
    def verdict(self) -> str:
        """``holds``, ``fails`` or ``error``."""
        if self.error is not None:
            return "error"
        return "holds" if self.holds_under else "fails"

    @property
    def holds_under(self) -> list[EquationReading]:
        """Allowed readings under which it holds."""
        return [r for r in self.allowed if self.readings.get(r, 1.0) < HOLDS_TOLERANCE]

    @property
    def best_reading(self) -> EquationReading | None:
        """The first allowed reading under which it holds (primary first), else the one with the least residual."""
        if not self.allowed or self.error is not None:
            return None
        holding = self.holds_under  # in the allowed order: the primary reading first
        return holding[0] if holding else min(self.allowed, key=lambda r: self.readings[r])

    @property
    def max_rel_residual(self) -> float | None:
        """The residual under :attr:`best_reading`."""
        best = self.best_reading
        return None if best is None else self.readings[best]

    @property
    def dimensionally_consistent(self) -> bool | None:
        """All terms of each component in one unit (None when not measured)."""
        if not self.units:
            return None
        return all(u.consistent for u in self.units)


@dataclass
class EquationsReport:
    """The result of :func:`run_equations_check`."""

    path: str
    robot: WipParameters
    robot_source: str
    states: int
    seed: int
    conventions: dict[str, str]
    results: list[StatementResult]
    seconds: float

    @property
    def failed(self) -> list[StatementResult]:
        """Statements that fail or could not be used."""
        return [r for r in self.results if r.verdict != "holds"]

    def result(self, ident: str) -> StatementResult:
        """The result of one statement, by id."""
        for r in self.results:
            if r.id == ident:
                return r
        raise KeyError(ident)

    def common_readings(self) -> list[EquationReading]:
        """Readings (with motor torques) under which every statement that holds holds.

        A statement without torques is read with zero torque, whatever the
        torque convention of the reading.
        """
        candidates = [r for r in ALL_EQUATION_READINGS if r.torque != "zero"]
        common = set(candidates)
        for result in self.results:
            if result.verdict != "holds":
                continue
            holding = {representative(h, result.fields) for h in result.holds_under}
            inputs = result.statement is not None and result.statement.has_inputs
            common &= {
                r
                for r in candidates
                if representative(r if inputs else replace(r, torque="zero"), result.fields) in holding
            }
        return [r for r in candidates if r in common]


def allowed_readings(statement: Statement, conventions: dict[str, str]) -> list[EquationReading]:
    """Readings a statement's verdict may use: the file's conventions, torques only where they appear.

    The primary reading (wip_pin's physical one) comes first.
    """
    values = {f: list(FIELD_VALUES[f]) for f in FIELDS}
    for key in ("track", "wheel_angles", "pitch", "wheel1"):
        if key in conventions:
            values[key] = [conventions[key]]
    if statement.has_inputs:
        torque = {"reaction": ["random"], "no-reaction": ["random-no-reaction"]}
        values["torque"] = torque.get(conventions.get("torque", ""), ["random", "random-no-reaction"])
    else:
        values["torque"] = ["zero"]
    allowed = [r for r in ALL_EQUATION_READINGS if all(getattr(r, f) in values[f] for f in FIELDS)]
    primary = primary_equation_reading(statement.has_inputs)
    allowed.sort(key=lambda r: r != primary)
    return allowed


def statement_fields(statement: Statement) -> set[str]:
    """Reading fields a statement's value depends on."""
    return fields_of(statement.symbols) | statement.truth_fields


def _units(statement: Statement, reading: EquationReading, base: Evaluation, scaled: list[Evaluation]):
    """(TermUnits per component, exponents per component) from the base and rescaled robots."""
    measurements: list[tuple] = []
    layout = []
    for component in statement.components:
        evaluations = [
            evaluate_component(component, e.values(reading, statement.domain), e.states) for e in [base, *scaled]
        ]
        slots = []
        series = [ev.user + ([ev.truth] if ev.truth is not None else []) for ev in evaluations]
        size = max(float(abs(a).max()) for a in series[0]) if series[0] else 0.0
        for k in range(len(series[0])):
            slots.append(len(measurements))
            measurements.append((series[0][k], [s[k] for s in series[1:]], ZERO_TERM_FRACTION * size))
        layout.append((component, slots, evaluations[0].truth is not None))
    measured = measure_exponents_many(measurements)
    units, exponents = [], []
    for component, slots, has_truth in layout:
        texts = []
        for slot in slots:
            m = measured[slot]
            texts.append("0" if m is None else ("inconsistent" if m == "inconsistent" else format_units(m)))
        definite = [measured[s] for s in slots if measured[s] not in (None, "inconsistent")]
        if has_truth and measured[slots[-1]] not in (None, "inconsistent"):
            expected = measured[slots[-1]]
        elif definite:
            expected = Counter(definite).most_common(1)[0][0]
        else:
            expected = (0, 0, 0)
        user_texts = texts[:-1] if has_truth else texts
        units.append(TermUnits(component.name, format_units(expected), user_texts))
        exponents.append(expected)
    return units, exponents


def run_equations_check(
    loaded: LoadedFile,
    source: WipModel | WipParameters,
    states: int = 2000,
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> EquationsReport:
    """Check every statement of a loaded equation file on ``states`` random states of a robot.

    Raises:
        StateError: For an invalid number of states or seed, or a robot that
            WipParameters cannot express (the symbols are the paper's).
    """
    check_sizes(states, seed)
    start = time.perf_counter()
    wip = source if isinstance(source, WipModel) else load_wip(source)
    if wip.params is None:
        raise StateError(
            "robot", wip.source, "a robot WipParameters expresses (the equations' symbols m_b, b, I_Bxx... are its)"
        )
    main = Evaluation.build(wip, sample_states(states, seed), sample_perturbations(states, seed))
    unit_base = Evaluation.build(wip, sample_states(UNIT_STATES, seed + 1), sample_perturbations(UNIT_STATES, seed + 1))
    scaled = []
    for axis, factor in enumerate(RESCALE_FACTORS):
        units = [1.0, 1.0, 1.0]
        units[axis] = factor
        scaled.append(unit_base.rescaled(*units))
    second: Evaluation | None = None
    results: list[StatementResult] = [StatementResult(None, error) for error in loaded.errors]
    total = len(loaded.statements)
    for done, statement in enumerate(loaded.statements):
        result = StatementResult(statement)
        results.append(result)
        try:
            _check_statement(result, loaded.conventions, main, unit_base, scaled)
            if result.verdict == "fails":
                if second is None:
                    second = second_evaluation(wip.params, seed)
                _diagnose(result, main, second)
        except EvaluationError as exc:
            result.error = StatementError(statement.line, "evaluation", str(exc), id=statement.id)
            result.error.source = loaded.line_text(statement.line)
        if progress is not None:
            progress(done + 1, total)
    _constraint_ranks(results, main)
    results.sort(key=lambda r: (r.line, r.id))
    return EquationsReport(
        path=loaded.path,
        robot=wip.params,
        robot_source=wip.source,
        states=states,
        seed=seed,
        conventions=dict(loaded.conventions),
        results=results,
        seconds=time.perf_counter() - start,
    )


def _check_statement(result: StatementResult, conventions, main, unit_base, scaled) -> None:
    statement = result.statement
    assert statement is not None
    result.allowed = allowed_readings(statement, conventions)
    result.fields = statement_fields(statement)
    for component in statement.components:  # a NaN is reported against the sampled states, before anything else
        evaluate_component(component, main.values(result.allowed[0], statement.domain), main.states)
    result.units, exponents = _units(statement, result.allowed[0], unit_base, scaled)
    result.exponents = exponents
    computed: dict[EquationReading, float] = {}
    for reading in ALL_EQUATION_READINGS:
        key = representative(reading, result.fields)
        if key not in computed:
            values = main.values(reading, statement.domain)
            worst = 0.0
            for component, units in zip(statement.components, exponents, strict=True):
                scale = characteristic_scale(units, *main.scales)
                worst = max(worst, component_residual(evaluate_component(component, values, main.states), scale))
            computed[key] = worst
        result.readings[reading] = computed[key]


#: Largest singular value ratio below which a constraint counts as dependent on the others [-]
#: (rounding: ~1e-15; independent constraints of a physical robot: well above 1e-6).
CONSTRAINT_RANK_TOLERANCE = 1e-10

#: Codimension of D for a two-wheeled robot: three independent rolling constraints.
CONSTRAINT_CODIMENSION = 3


def _constraint_ranks(results: list[StatementResult], main: Evaluation) -> None:
    """For each constraints() call, whether its constraints define D: their rank in the rates is 3."""
    groups: dict[int, list[StatementResult]] = {}
    for r in results:
        if r.statement is not None and r.statement.kind == "constraint" and r.error is None:
            groups.setdefault(r.statement.line, []).append(r)
    for members in groups.values():
        reading = members[0].best_reading or members[0].allowed[0]
        values = main.values(reading, "TQ")
        assert isinstance(values, StateValues)
        exprs = [add(*c.terms) for m in members if m.statement is not None for c in m.statement.components]
        jacobian = values.rate_jacobian(exprs)  # (N, k, 6)
        singular = np.linalg.svd(jacobian, compute_uv=False)
        rank = int(np.min(np.sum(singular > CONSTRAINT_RANK_TOLERANCE * singular[:, :1], axis=1)))
        vanish = all(m.verdict == "holds" for m in members)
        if rank == CONSTRAINT_CODIMENSION and vanish:
            note = f"with the other constraints declared with it: rank {rank}, they define D"
        elif vanish:
            note = (
                f"the constraints declared with it have rank {rank} of the {CONSTRAINT_CODIMENSION} that define D: "
                + ("a constraint is missing" if rank < CONSTRAINT_CODIMENSION else "")
            )
        else:
            note = f"the constraints declared with it have rank {rank}; not all of them vanish on D"
        for m in members:
            m.notes = note


#: Readings a failing statement's diagnosis tries, in the order of their residual [-]: the closest
#: reading is usually the user's, but a slip can make another reading closer by accident.
DIAGNOSIS_READINGS = 3


def _diagnose(result: StatementResult, main: Evaluation, second: Evaluation) -> None:
    """The diagnosis under the closest readings (the first that corrects every failing component wins)."""
    statement = result.statement
    assert statement is not None
    tried: list[EquationReading] = []
    for reading in sorted(result.allowed, key=lambda r: result.readings[r]):
        if any(representative(reading, result.fields) == representative(t, result.fields) for t in tried):
            continue
        tried.append(reading)
        texts, corrected, worst = _diagnose_under(result, reading, main, second)
        if len(tried) == 1 or (corrected and len(corrected) == len(texts)):
            result.diagnosis = "; ".join(texts)
            result.diagnosis_reading = reading
            result.corrected, result.corrected_max_rel_residual = None, None
            if corrected and len(corrected) == len(texts):
                result.corrected = "; ".join(corrected)
                result.corrected_max_rel_residual = worst
                return
        if len(tried) == DIAGNOSIS_READINGS:
            return


def _diagnose_under(result: StatementResult, reading: EquationReading, main: Evaluation, second: Evaluation):
    """(texts, corrected forms, their worst residual) of the failing components under one reading."""
    statement = result.statement
    assert statement is not None
    values = main.values(reading, statement.domain)
    texts, corrected, worst = [], [], 0.0
    for component, units in zip(statement.components, result.exponents, strict=True):
        scale = characteristic_scale(units, *main.scales)
        if component_residual(evaluate_component(component, values, main.states), scale) < HOLDS_TOLERANCE:
            continue
        found: Diagnosis | None = diagnose(component, reading, statement.domain, main, second, units)
        label = f"{component.name}: " if component.name else ""
        if statement.kind == "linear_model" and (found is None or not found.corrected):
            # the entries of Pinocchio's row say more than an unrecognized missing term
            row = statement.components.index(component)
            texts.append(label + linear_model_row(statement, row, reading, main))
            continue
        if found is None:
            texts.append(label + NO_SINGLE_CHANGE)
            continue
        texts.append(label + found.text)
        if found.corrected:
            corrected.append(found.corrected)
            worst = max(worst, found.residual)
    return texts, corrected, worst
