"""One robot's samples and truths, and the evaluation of a statement's components on them.

The residual of a component is the paper's (:func:`wip_pin.paper.residuals.component_max_residual`):
``|sum of terms| / max(sum of |terms|, S)`` per state, S the component's
characteristic scale from its measured units.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from wip_pin.engine.model import WipModel, load_wip
from wip_pin.equations.declarations import Component
from wip_pin.equations.expr import Expr, to_text
from wip_pin.equations.linearization import COMPLEX_STEP, LinearSample, LinearTruth, upright_values
from wip_pin.equations.numeric import UndefinedSymbolError
from wip_pin.equations.readings import EquationReading
from wip_pin.equations.values import EvaluationError, StateValues, Values
from wip_pin.paper.printed.entry import true
from wip_pin.paper.residuals import component_max_residual
from wip_pin.paper.truth.context import Context
from wip_pin.paper.truth.pinocchio import Truth
from wip_pin.paper.truth.sample import StateSample, rescale_parameters, rescale_sample


@dataclass
class Evaluation:
    """A robot with its sampled states (on D and TQ) and perturbations about upright."""

    wip: WipModel
    truth: Truth
    linear: LinearTruth
    _contexts: dict = field(default_factory=dict)
    _values: dict = field(default_factory=dict)
    #: The truth quantities of the paper's contexts, shared by every reading (see paper.truth.context).
    _quantities: dict = field(default_factory=dict)

    @classmethod
    def build(cls, wip: WipModel, sample: StateSample, perturbations: LinearSample, rescaled: bool = False):
        """The truths of ``wip`` at ``sample`` (``rescaled``: a robot similar to one already tested)."""
        return cls(wip, Truth(wip, sample, constant_constraints=rescaled), LinearTruth(wip, perturbations))

    @property
    def states(self) -> int:
        """Number of sampled states (and of perturbations)."""
        return len(self.truth.sample)

    @property
    def scales(self) -> tuple[float, float, float]:
        """(mass, length, gravity) scales of the robot for the residual floor (as the paper check's)."""
        params = self.wip.params
        assert params is not None
        return params.total_mass, max(params.com_distance, params.wheel_radius), params.gravity

    def values(self, reading: EquationReading, domain: str) -> Values:
        """The symbols under ``reading`` in ``domain``."""
        key = (reading, domain)
        if key not in self._values:
            if domain == "upright":
                self._values[key] = upright_values(self.linear, reading)
            else:
                paper = reading.paper
                if paper not in self._contexts:
                    self._contexts[paper] = Context(self.truth, paper, self._quantities)
                self._values[key] = StateValues(self.truth, self._contexts[paper], reading, domain)
        return self._values[key]

    def rescaled(self, mass: float, length: float, time: float) -> Evaluation:
        """The same states on a physically similar robot in other units (for the units analysis)."""
        params = self.wip.params
        assert params is not None
        wip = load_wip(rescale_parameters(params, mass, length, time))
        sample = rescale_sample(self.truth.sample, mass, length, time)
        return Evaluation.build(wip, sample, self.linear.sample.rescaled(mass, length, time), rescaled=True)


@dataclass
class ComponentValues:
    """A component's terms evaluated: the user's (signed, as on the side ``lhs - rhs``) and the truth.

    In the linear domain, ``user`` holds the first-order parts and ``constant``
    the values at upright itself (None when they all vanish).
    """

    user: list[np.ndarray]
    truth: np.ndarray | None
    constant: list[np.ndarray] | None = None

    def all_terms(self) -> list:
        """The terms for the residual (the truth marked as such)."""
        return self.user + ([true(self.truth)] if self.truth is not None else [])


def _term_array(value, n: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(value), (n,))


def evaluate_term(term: Expr, values: Values, n: int, minus_rest: bool = False) -> np.ndarray:
    """One term's value (N,) (complex about upright); raises EvaluationError when it is undefined."""
    try:
        value = _term_array(values.evaluate(term), n)
        if minus_rest:
            value = value - _term_array(values.rest().evaluate(term), n)
    except UndefinedSymbolError as exc:
        raise EvaluationError(f"term {to_text(term)}: {exc}") from None
    return value


def _finite(value: np.ndarray, term: Expr, values: Values, n: int) -> None:
    bad = ~np.isfinite(value)
    if np.any(bad):
        count = int(np.count_nonzero(bad))
        raise EvaluationError(
            f"term {to_text(term)} is NaN or infinite at {count} of {n} sampled states {values.where} "
            "(a square root or logarithm of a negative number, or a division by zero?)"
        )


def evaluate_component(
    component: Component, values: Values, n: int, extra: list[Expr] | None = None
) -> ComponentValues:
    """The component's terms at ``values`` (``extra``: further terms on the left-hand side)."""
    user: list[np.ndarray] = []
    constant: list[np.ndarray] = []
    signed = [(1.0, t) for t in component.lhs] + [(-1.0, t) for t in component.rhs]
    signed += [(1.0, t) for t in extra or []]
    for sign, term in signed:
        value = evaluate_term(term, values, n, component.minus_rest)
        _finite(value, term, values, n)
        if values.linear:
            user.append(sign * np.imag(value) / COMPLEX_STEP)
            constant.append(sign * np.real(value))
        else:
            user.append(sign * np.asarray(value, dtype=float))
    truth = None
    if component.truth is not None:
        truth = -np.asarray(component.truth(values), dtype=float)
        if not np.all(np.isfinite(truth)):
            raise EvaluationError("Pinocchio's side is not finite (a bug of wip_pin)")
    has_constant = values.linear and any(np.any(c != 0.0) for c in constant)
    return ComponentValues(user, truth, constant if has_constant else None)


def component_residual(values: ComponentValues, scale: float) -> float:
    """Largest relative residual of a component, its constant part (about upright) included."""
    worst = component_max_residual(values.all_terms(), scale) if values.all_terms() else 0.0
    if values.constant is not None:
        worst = max(worst, component_max_residual(values.constant, scale))
    return float(worst)
