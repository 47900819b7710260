"""Property: a random correct combination of true relations holds; one term off by 1e-6 fails, named."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import wip_pin
from wip_pin.equations import (
    I_Bzz,
    I_Wyy,
    alpha,
    alpha_dot,
    b,
    cos,
    d,
    define,
    dt,
    identity,
    m_b,
    m_W,
    p1,
    p2,
    phi1,
    phi1_dot,
    phi2,
    phi2_dot,
    r,
    sin,
    theta_dot,
)
from wip_pin.equations.api import I_Bxx, I_Wzz
from wip_pin.equations.check import run_equations_check
from wip_pin.equations.declarations import FileCollector, collecting, stop_collecting
from wip_pin.equations.expr import Const, mul, to_text
from wip_pin.equations.loader import LoadedFile
from wip_pin.equations.terms import additive_terms

PERTURBATION = 1e-6

phi = define("phi", (phi1 + phi2) / 2)
h = define("h", (m_b + 2 * m_W) * r**2 + 2 * I_Wyy)
# f(alpha) with its constant part as one term: 2 I_Wzz theta_dot alone is ~1e-3 of the sum, and 1e-6 of it
# would be below the holds tolerance (1e-9) at every state
f0 = define("f0", 2 * I_Wzz + m_W * d**2 / 2 + d**2 / (2 * r**2) * I_Wyy)
f = f0 + I_Bzz * cos(alpha) ** 2 + (I_Bxx + m_b * b**2) * sin(alpha) ** 2

#: True relations on D (absolute wheel angles, full track), lhs - rhs = 0, all in kg m^2 s^-1, none with two
#: terms proportional to each other (which would make "which term is off" ambiguous).
RELATIONS = (
    p1 - h * dt(phi) - r * m_b * b * cos(alpha) * alpha_dot,
    I_Bzz * (theta_dot - r * (phi2_dot - phi1_dot) / d),
    p2 - f * theta_dot,
)


@pytest.fixture(scope="module")
def robot():
    return wip_pin.load_wip(wip_pin.WipParameters.default())


def check_one(robot, lhs):
    collector = FileCollector("<property>")
    token = collecting(collector)
    try:
        identity(lhs, 0, name="combination")
    finally:
        stop_collecting(token)
    loaded = LoadedFile("<property>", collector.statements, [], {"track": "full", "wheel_angles": "absolute"})
    return run_equations_check(loaded, robot, states=1000).result("combination")


coefficients = st.floats(0.7, 1.5) | st.floats(-1.5, -0.7)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(weights=st.tuples(coefficients, coefficients, coefficients), pick=st.integers(0, 10**6))
def test_combination_holds_and_a_perturbed_term_is_named(robot, weights, pick):
    terms = [
        t
        for weight, relation in zip(weights, RELATIONS, strict=True)
        for t in additive_terms(mul(Const(weight), relation))
    ]
    combination = sum(terms[1:], terms[0])
    assert check_one(robot, combination).verdict == "holds"
    k = pick % len(terms)
    perturbed_term = mul(Const(1.0 + PERTURBATION), terms[k])
    perturbed = terms[:k] + [perturbed_term] + terms[k + 1 :]
    result = check_one(robot, sum(perturbed[1:], perturbed[0]))
    assert result.verdict == "fails", (to_text(perturbed_term), result.max_rel_residual)
    assert result.diagnosis.startswith(to_text(perturbed_term) + " is off by a factor"), result.diagnosis
    assert result.corrected is not None and result.corrected_max_rel_residual < 1e-9
