"""Expressions of equation files: terms, text, exact derivatives (against the complex step), readings."""

import numpy as np
import pytest

import wip_pin
from wip_pin.equations import (
    DeclarationError,
    ExpressionError,
    alpha,
    alpha_dot,
    b,
    cos,
    d,
    diff,
    dt,
    exp,
    m_b,
    p1,
    phi1,
    r,
    sin,
    sqrt,
    symbols,
    tan,
    tau1,
    theta,
    theta_dot,
)
from wip_pin.equations.expr import to_text
from wip_pin.equations.numeric import evaluate
from wip_pin.equations.symbols import RATE_OF, SYMBOLS
from wip_pin.equations.terms import additive_terms

STEP = 1e-20  # complex step: exact first derivatives of analytic functions

EXPRESSIONS = [
    m_b * b * cos(alpha) * alpha_dot**2 / (r**2 + d),
    sin(alpha) ** 2 * theta_dot * tan(alpha / 3) + sqrt(2 + cos(theta)) * exp(-(alpha**2)),
    (phi1 + 2 * theta) ** 3 / (1 + alpha**2),
    alpha**alpha_dot,
    p1 * sin(phi1),
]


def random_values(rng, n=50):
    values = {name: rng.uniform(0.3, 1.2, n) for name, info in SYMBOLS.items() if info.kind != "parameter"}
    values.update({name: float(rng.uniform(0.05, 2.0)) for name, info in SYMBOLS.items() if info.kind == "parameter"})
    return values


@pytest.mark.parametrize("expr", EXPRESSIONS, ids=to_text)
def test_diff_is_the_complex_step_derivative(expr, rng):
    values = random_values(rng)
    for name in ("alpha", "alpha_dot", "theta", "phi1", "p1", "b"):
        shifted = dict(values)
        shifted[name] = values[name] + 1j * STEP
        expected = np.imag(evaluate(expr, shifted)) / STEP
        got = evaluate(diff(expr, wip_pin.equations.api.__dict__[name]), values)
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("expr", EXPRESSIONS, ids=to_text)
def test_dt_is_the_derivative_along_the_motion(expr, rng):
    """dt(e) = d/ds e(q + s q_dot, q_dot + s q_ddot, p + s p_dot) at s = 0, by the complex step."""
    values = random_values(rng)
    moved = dict(values)
    for name, rate in RATE_OF.items():
        if name in values and rate in values:
            moved[name] = values[name] + 1j * STEP * values[rate]
    expected = np.imag(evaluate(expr, moved)) / STEP
    np.testing.assert_allclose(evaluate(dt(expr), values), expected, rtol=1e-12, atol=1e-14)


def test_terms_are_expanded_products_and_keep_the_users_names():
    M, R, psi = symbols(M="m_b", R="r", psi="alpha")
    expr = ((2 * M + b) * R**2 + 1) * dt(dt(psi)) - M * b * R * sin(psi)
    assert [to_text(t) for t in additive_terms(expr)] == [
        "2*M*R**2*psi_ddot",
        "b*R**2*psi_ddot",
        "psi_ddot",
        "-M*b*R*sin(psi)",
    ]
    assert to_text(m_b * d**2 / 2) == "m_b*d**2/2"


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: bool(alpha > 0), "compared"),
        (lambda: bool(alpha), "no truth value"),
        (lambda: float(alpha), "math.sin"),
        (lambda: abs(alpha), "abs"),
        (lambda: alpha + "x", "cannot enter an equation"),
        (lambda: np.floor(alpha), "not supported"),
        (lambda: dt(tau1), "no sampled rate"),
    ],
)
def test_unsupported_operations_say_what_to_do(make, message):
    with pytest.raises(ExpressionError, match=message):
        make()


def test_symbols_refuses_unknown_names():
    with pytest.raises(DeclarationError, match="no symbol 'psii'"):
        symbols(psi="psii")


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_inverse_by_cofactors_is_numpys_inverse(n, rng):
    from wip_pin.equations import inverse

    values = random_values(rng, 7)
    entries = [[(alpha + i + 2 * j) ** (1 + (i * j) % 2) + 3 * (i == j) for j in range(n)] for i in range(n)]
    numeric = np.array(
        [[evaluate(e, values) if not isinstance(e, (int, float)) else e for e in row] for row in entries]
    )
    numeric = np.moveaxis(np.broadcast_to(numeric, (n, n, 7)) if numeric.ndim == 3 else numeric, -1, 0)
    got = np.array([[evaluate(e, values) for e in row] for row in inverse(entries)])
    np.testing.assert_allclose(np.moveaxis(got, -1, 0), np.linalg.inv(numeric), rtol=1e-10, atol=1e-12)


def test_inverse_refuses_what_it_cannot_invert():
    from wip_pin.equations import inverse

    with pytest.raises(DeclarationError, match="square matrix"):
        inverse([[alpha, b], [b]])
    with pytest.raises(DeclarationError, match="square matrix"):
        inverse([[alpha] * 5] * 5)
