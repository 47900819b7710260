r"""Why a statement fails: one term off by a factor or a sign, a spurious term, or a missing one.

For a failing component with additive terms t_k (the user's, moved to one
side, and Pinocchio's) and residual R = sum t_k, three kinds of single
change are tried, each found by least squares on the user's robot:

* term k scaled by kappa = 1 - <R, t_k> / <t_k, t_k> (kappa = -1: a wrong
  sign; kappa = 0: a term that does not belong);
* a missing term c f, for f the state part of one of the terms (or 1):
  c = -<R, f> / <f, f>, c then recognized as a small rational times a
  product of at most three robot parameters (powers -2..2).

A change is reported only when the equation so changed holds, both on the
user's robot and on a second, randomly perturbed robot (so that a number
which fits one robot by coincidence, like a factor 1.059 on J_phi, is not
taken for the missing 2 I_Wzz): the corrected form is checked, never assumed.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace
from fractions import Fraction

import numpy as np

from wip_pin.engine.model import load_wip
from wip_pin.equations.declarations import Component
from wip_pin.equations.evaluation import Evaluation, component_residual, evaluate_component, evaluate_term
from wip_pin.equations.expr import (
    Const,
    Expr,
    Mul,
    Pow,
    Sym,
    dt,
    format_number,
    free_symbols,
    mul,
    power,
    split_coefficient,
    sum_text,
    to_text,
)
from wip_pin.equations.linearization import COMPLEX_STEP, sample_perturbations
from wip_pin.equations.readings import EquationReading
from wip_pin.equations.symbols import PARAMETERS, SYMBOLS
from wip_pin.equations.values import EvaluationError
from wip_pin.exceptions import WipError
from wip_pin.paper.residuals import HOLDS_TOLERANCE, component_max_residual
from wip_pin.paper.truth.sample import sample_states
from wip_pin.paper.units import characteristic_scale
from wip_pin.robot.parameters import WipParameters

#: States of the second robot [-]: enough for a corrected form that holds by
#: coincidence on one robot to fail on the other (it fails at every state).
SECOND_ROBOT_STATES = 256

#: Relative tolerance for recognizing a fitted number as a rational or a
#: parameter product [-] (a least-squares fit of an exact relation is good to
#: ~1e-14; coincidences are then ruled out by the second robot).
RECOGNITION_TOLERANCE = 1e-9

#: Parameter products tried on the second robot per candidate factor, simplest first (a fitted number
#: matches a few products on one robot by coincidence; the true one is among the simplest).
MAX_MONOMIALS_TRIED = 40

#: Range of the random factors of the second robot's parameters [-]: far enough from 1 that a coincidence
#: on the first robot does not survive, close enough that the robot stays valid.
PERTURBATION_RANGE = (0.8, 1.25)

#: Candidate rational coefficients of a missing term or a factor.
_RATIONALS = tuple(
    sorted(
        {Fraction(p, q) for p in (1, 2, 3, 4) for q in (1, 2, 3, 4, 6, 12)},
        key=lambda f: (f.denominator, f.numerator),
    )
)


@dataclass
class Diagnosis:
    """A single change that makes a failing component hold on two robots.

    Attributes:
        text: What is wrong, in one sentence.
        component: The component so corrected.
        corrected: The corrected equation (Python syntax, the user's names).
        residual: Its largest relative residual on the user's robot.
    """

    text: str
    component: Component
    corrected: str
    residual: float


def perturbed_parameters(params: WipParameters, seed: int = 20260101) -> WipParameters:
    """A second robot: every parameter of ``params`` scaled by its own random factor in (0.8, 1.25)."""
    rng = np.random.default_rng(seed)
    for _ in range(100):
        f = rng.uniform(*PERTURBATION_RANGE, 11)
        ixx, iyy, izz = params.body_inertia
        try:
            candidate = WipParameters(
                body_mass=params.body_mass * f[0],
                com_distance=params.com_distance * f[1],
                body_inertia=(ixx * f[2], iyy * f[3], izz * f[4]),
                wheel_mass=params.wheel_mass * f[5],
                wheel_radius=params.wheel_radius * f[6],
                wheel_inertia_axial=params.wheel_inertia_axial * f[7],
                wheel_inertia_diametral=params.wheel_inertia_diametral * f[8],
                track_width=params.track_width * f[9],
                gravity=params.gravity * f[10],
            )
            load_wip(candidate)
        except WipError:
            continue
        return candidate
    raise ValueError("no valid perturbed robot found")  # pragma: no cover - the factors are mild


def second_evaluation(params: WipParameters, seed: int) -> Evaluation:
    """The perturbed robot with its own states and perturbations."""
    wip = load_wip(perturbed_parameters(params))
    return Evaluation.build(
        wip, sample_states(SECOND_ROBOT_STATES, seed + 101), sample_perturbations(SECOND_ROBOT_STATES, seed + 101)
    )


def residual_of(
    component: Component, reading: EquationReading, domain: str, evaluation: Evaluation, exponents
) -> float:
    """Largest relative residual of ``component`` on a robot (NaN-free or EvaluationError)."""
    values = evaluation.values(reading, domain)
    scale = characteristic_scale(exponents, *evaluation.scales)
    return component_residual(evaluate_component(component, values, evaluation.states), scale)


def _holds_on_both(component, reading, domain, main, second, exponents) -> float | None:
    try:
        on_main = residual_of(component, reading, domain, main, exponents)
        if on_main >= HOLDS_TOLERANCE:
            return None
        if residual_of(component, reading, domain, second, exponents) >= HOLDS_TOLERANCE:
            return None
    except EvaluationError:
        return None
    return on_main


def nice_number(value: float) -> Fraction | None:
    """``value`` as a small fraction (see :data:`_RATIONALS`, with sign) when it is one, else None."""
    if value == 0.0:
        return Fraction(0)
    for f in _RATIONALS:
        for signed in (f, -f):
            if abs(float(signed) - value) <= RECOGNITION_TOLERANCE * abs(value):
                return signed
    return None


def _scaled(term: Expr, factor: float) -> Expr:
    return mul(Const(factor), term)


def _state_part(term: Expr) -> Expr:
    """The factors of a monomial that depend on the state (everything but numbers and parameters)."""
    _, factors = split_coefficient(term)
    state = [f for f in factors if any(SYMBOLS[n].kind != "parameter" for n in free_symbols(f))]
    return mul(*state) if state else Const(1.0)


def _monomial_table() -> tuple[np.ndarray, np.ndarray]:
    """(exponents (K, P), complexity (K, 2)) of every product of at most three parameters, powers -2..2.

    Ordered by the number of parameters, then the sum of |powers|.
    """
    rows = []
    for size in (1, 2, 3):
        for chosen in itertools.combinations(range(len(PARAMETERS)), size):
            for powers in itertools.product((1, 2, -1, -2), repeat=size):
                row = np.zeros(len(PARAMETERS), dtype=np.int8)
                row[list(chosen)] = powers
                rows.append(row)
    table = np.array(rows)
    complexity = np.column_stack([np.count_nonzero(table, axis=1), np.abs(table).sum(axis=1)])
    order = np.lexsort((complexity[:, 1], complexity[:, 0]))
    return table[order], complexity[order]


#: Every candidate parameter product (about 12 000), built once: the diagnosis matches fitted numbers
#: against all of them for each term it tries (a Python loop over them took seconds per statement).
_MONOMIALS, _MONOMIAL_COMPLEXITY = _monomial_table()
_RATIONAL_VALUES = np.array([float(sign * f) for f in _RATIONALS for sign in (1, -1)])
_RATIONAL_FRACTIONS = [sign * f for f in _RATIONALS for sign in (1, -1)]


def _parameter_monomials(parameters: dict[str, float], target: float) -> list[Expr]:
    """Products k * prod p_i^e_i (at most three parameters, |e_i| <= 2) equal to ``target``, simplest first."""
    if target == 0.0 or not math.isfinite(target):
        return []
    values = np.array([parameters.get(n, 0.0) for n in PARAMETERS])
    if np.any(values <= 0.0):
        return []
    products = np.exp(_MONOMIALS @ np.log(values))
    ratio = target / products  # (K,): the rational each product would need
    close = np.abs(ratio[:, None] - _RATIONAL_VALUES[None, :]) <= RECOGNITION_TOLERANCE * np.abs(ratio[:, None])
    rows, which = np.nonzero(close)
    found = []
    for row, q in zip(rows.tolist(), which.tolist(), strict=True):
        k = _RATIONAL_FRACTIONS[q]
        factors = [power(Sym(PARAMETERS[i]), Const(float(e))) for i, e in enumerate(_MONOMIALS[row]) if e != 0]
        key = (*_MONOMIAL_COMPLEXITY[row].tolist(), k.denominator + abs(k.numerator))
        found.append((key, mul(Const(float(k)), *factors)))
    found.sort(key=lambda item: item[0])
    return [expr for _, expr in found]


def _user_aliases(component: Component) -> dict[str, str]:
    """The user's display names of the parameters, from the component's terms."""
    names: dict[str, str] = {}
    stack = list(component.terms)
    while stack:
        e = stack.pop()
        if isinstance(e, Sym):
            names.setdefault(e.canonical, e.display)
        else:
            stack.extend(getattr(e, "args", ()) or ())
            for attr in ("base", "exponent", "arg", "expr"):
                if hasattr(e, attr):
                    stack.append(getattr(e, attr))
    return names


def _rename(expr: Expr, aliases: dict[str, str]) -> Expr:
    """A parameter monomial with the user's names for the parameters they use."""
    if isinstance(expr, Sym):
        return Sym(expr.canonical, aliases.get(expr.canonical, expr.display))
    if isinstance(expr, Mul):
        return mul(*(_rename(a, aliases) for a in expr.args))
    if isinstance(expr, Pow):
        return power(_rename(expr.base, aliases), _rename(expr.exponent, aliases))
    return expr


def _equation_text(component: Component) -> str:
    prefix = f"{component.name}: " if component.name else ""
    lhs, rhs = sum_text(component.lhs), sum_text(component.rhs)
    if component.truth is not None:
        return f"{prefix}{lhs} = {rhs}"
    return f"{prefix}{lhs} = {rhs}"


def diagnose(
    component: Component, reading: EquationReading, domain: str, main: Evaluation, second: Evaluation, exponents
) -> Diagnosis | None:
    """The simplest single change that makes ``component`` hold on both robots, or None."""
    values = main.values(reading, domain)
    n = main.states
    evaluated = evaluate_component(component, values, n)
    arrays = evaluated.user + ([evaluated.truth] if evaluated.truth is not None else [])
    residual = np.sum(arrays, axis=0)
    terms = component.terms
    sides = ["lhs"] * len(component.lhs) + ["rhs"] * len(component.rhs)
    aliases = _user_aliases(component)
    parameters = {name: float(values[name]) for name in PARAMETERS}
    # 1. one term scaled (sign, spurious, factor); a lone measured symbol (v, alpha_ddot...) is tried last
    order = sorted(range(len(terms)), key=lambda k: isinstance(terms[k], Sym))
    for k in order:
        t = evaluated.user[k]
        norm = float(np.dot(t, t))
        if norm == 0.0:
            continue
        kappa = 1.0 - float(np.dot(residual, t)) / norm
        nice = nice_number(kappa)
        factor = float(nice) if nice is not None else kappa
        changed = _replace_term(component, k, _scaled(terms[k], factor) if factor != 0.0 else None)
        if not changed.terms:
            continue  # dropping the only term leaves 0 = 0, which says nothing
        ok = _holds_on_both(changed, reading, domain, main, second, exponents)
        if ok is None and nice is None:  # a factor with units: a missing r, a b for a b^2...
            for monomial in _parameter_monomials(parameters, kappa)[:MAX_MONOMIALS_TRIED]:
                monomial = _rename(monomial, aliases)
                changed = _replace_term(component, k, mul(monomial, terms[k]))
                ok = _holds_on_both(changed, reading, domain, main, second, exponents)
                if ok is not None:
                    text = f"{to_text(terms[k])} is off by a factor {to_text(monomial)}: it should be "
                    text += to_text(mul(monomial, terms[k]))
                    return Diagnosis(text, changed, _equation_text(changed), ok)
        if ok is None:
            continue
        term_text = to_text(terms[k])
        if nice == -1:
            text = f"{term_text} has the wrong sign"
        elif nice == 0:
            text = f"{term_text} does not belong: the equation holds without it"
        else:
            shown = format_number(factor) if nice is not None else f"{factor:.9g}"
            text = f"{term_text} is off by a factor {shown}: it should be {to_text(_scaled(terms[k], factor))}"
        return Diagnosis(text, changed, _equation_text(changed), ok)
    # 2. one term missing
    candidates: dict[str, tuple[Expr, str]] = {"1": (Const(1.0), "lhs")}
    for term, side in zip(terms, sides, strict=True):
        part = _state_part(term)
        candidates.setdefault(to_text(part), (part, side))
    for part, side in candidates.values():
        try:
            f = evaluate_term(part, values, n)
        except EvaluationError:
            continue
        f = np.imag(f) / COMPLEX_STEP if values.linear else np.asarray(f, dtype=float)
        norm = float(np.dot(f, f))
        if norm == 0.0:
            continue
        c = -float(np.dot(residual, f)) / norm
        if np.max(np.abs(residual + c * f)) > HOLDS_TOLERANCE * max(np.max(np.sum(np.abs(arrays), axis=0)), 1e-300):
            continue  # not a constant times this factor
        sign = 1.0 if side == "lhs" else -1.0
        for monomial in _parameter_monomials(parameters, sign * c)[:MAX_MONOMIALS_TRIED]:
            new_term = (
                mul(_rename(monomial, aliases), part) if not isinstance(part, Const) else _rename(monomial, aliases)
            )
            changed = _add_term(component, side, new_term)
            ok = _holds_on_both(changed, reading, domain, main, second, exponents)
            if ok is not None:
                unused = sorted(free_symbols(monomial) - set(aliases))
                hint = "; ".join(f"{name}: {SYMBOLS[name].meaning}" for name in unused)
                text = f"a term is missing: {to_text(new_term)}" + (f" ({hint})" if hint else "")
                return Diagnosis(text, changed, _equation_text(changed), ok)
        return _unrecognized_missing(component, part, side, sign * c)
    if evaluated.constant is not None:
        scale = characteristic_scale(exponents, *main.scales)
        if component_max_residual(evaluated.constant, scale) >= HOLDS_TOLERANCE:
            at_upright = float(np.max(np.abs(np.sum(evaluated.constant, axis=0))))
            text = f"it does not hold at upright rest itself: its terms there add up to {at_upright:.6g}, not 0"
            return Diagnosis(text, component, "", float("nan"))
    return _closest_change(component, reading, domain, main, exponents, order, evaluated.user, residual)


#: A hint names the closest one-term change only when it divides the residual by at least this [-].
HINT_REDUCTION = 10.0

NO_SINGLE_CHANGE = "no single change of one term (a factor, a sign, a missing parameter term) explains it"


def _closest_change(component, reading, domain, main, exponents, order, arrays, residual) -> Diagnosis | None:
    """The one-term factor that reduces the residual most, as a hint (not a correction), or None."""
    before = residual_of(component, reading, domain, main, exponents)
    best: tuple[float, int, float] | None = None
    for k in order:
        t = arrays[k]
        norm = float(np.dot(t, t))
        if norm == 0.0:
            continue
        kappa = 1.0 - float(np.dot(residual, t)) / norm
        changed = _replace_term(component, k, _scaled(component.terms[k], kappa) if kappa != 0.0 else None)
        if not changed.terms:
            continue
        after = residual_of(changed, reading, domain, main, exponents)
        if best is None or after < best[0]:
            best = (after, k, kappa)
    if best is None or best[0] * HINT_REDUCTION > before:
        return None
    after, k, kappa = best
    text = (
        f"{NO_SINGLE_CHANGE}; the closest is {to_text(component.terms[k])} times {kappa:.4g}, which leaves a "
        f"residual of {after:.1e} (from {before:.1e})"
    )
    return Diagnosis(text, component, "", float("nan"))


def _unrecognized_missing(component: Component, part: Expr, side: str, c: float) -> Diagnosis:
    """A missing term that is a constant times a state factor, the constant not recognized."""
    text = (
        f"a term c*{to_text(part)} is missing on the {'left' if side == 'lhs' else 'right'}-hand side, with c = "
        f"{c:.6g} on this robot (not a simple product of the parameters: no corrected form)"
    )
    return Diagnosis(text, component, "", float("nan"))


def _replace_term(component: Component, k: int, new: Expr | None) -> Component:
    lhs, rhs = list(component.lhs), list(component.rhs)
    if k < len(lhs):
        lhs = lhs[:k] + ([new] if new is not None else []) + lhs[k + 1 :]
    else:
        j = k - len(lhs)
        rhs = rhs[:j] + ([new] if new is not None else []) + rhs[j + 1 :]
    return replace(component, lhs=lhs, rhs=rhs)


def _add_term(component: Component, side: str, term: Expr) -> Component:
    if side == "lhs":
        return replace(component, lhs=[*component.lhs, term])
    return replace(component, rhs=[*component.rhs, term])


#: Largest relative misfit of a least-squares row for d/dt z_i to be a linear function of the state and inputs [-].
LINEAR_FIT_TOLERANCE = 1e-9


def linear_model_row(statement, i: int, reading: EquationReading, evaluation: Evaluation) -> str:
    """Pinocchio's row i of (A, B) in the user's state and inputs, and the entries where the user's differ.

    d/dt z_i, z and u at the perturbations about upright are first-order values
    (the complex step), so the true row is the least-squares solution of
    d/dt z_i = a z + b u over the samples, exact when z_i's rate is a linear
    function of the declared state and inputs.
    """
    z, u, A_rows, B_rows = statement.model
    values = evaluation.values(reading, "upright")
    n = evaluation.states

    def first(expr: Expr) -> np.ndarray:
        return np.imag(evaluate_term(expr, values, n)) / COMPLEX_STEP

    X = np.column_stack([first(e) for e in (*z, *u)])
    target = first(dt(z[i]))
    coefficients, *_ = np.linalg.lstsq(X, target, rcond=None)
    misfit = float(np.max(np.abs(X @ coefficients - target))) / max(float(np.max(np.abs(target))), 1e-300)
    if misfit > LINEAR_FIT_TOLERANCE:
        return (
            f"d/dt {to_text(z[i])} is not a linear function of the declared state and inputs (misfit {misfit:.1e}): "
            "the state misses a variable it depends on"
        )
    if np.linalg.matrix_rank(X) < X.shape[1]:
        return "the declared state and inputs are not independent about upright: the row is not unique"
    mine = [float(np.real(np.mean(np.asarray(values.evaluate(e))))) for e in (*A_rows[i], *B_rows[i])]
    names = [f"A[{i}][{j}]" for j in range(len(z))] + [f"B[{i}][{k}]" for k in range(len(u))]
    scale = max(float(np.max(np.abs(coefficients))), 1e-300)
    differ = [
        f"{name} = {m:.6g} where Pinocchio's is {c:.6g}"
        for name, m, c in zip(names, mine, coefficients, strict=True)
        if abs(m - c) > LINEAR_FIT_TOLERANCE * max(abs(c), scale)
    ]
    return "; ".join(differ) if differ else "every entry agrees with Pinocchio's row"
