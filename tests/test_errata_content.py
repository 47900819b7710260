"""What the errata says agrees with what the check finds, and with a second derivation.

The findings summary covers every failure, each diagnosis agrees with the
readings under which its entry holds, the figures quoted for the printed pitch
equation agree with Pinocchio, and the statements that the check shows only
entry by entry are derived once more here (with sympy).
"""

import re

import numpy as np
import pytest

import wip_pin
from wip_pin.engine.dynamics import compute_constrained_dynamics
from wip_pin.paper import ALL_READINGS, REGISTRY, run_check
from wip_pin.paper.check import build_context
from wip_pin.paper.errata import report_to_markdown
from wip_pin.paper.figures import CGS_LENGTH, CGS_MASS, compute_upright_pitch_figures
from wip_pin.paper.findings import FINDINGS
from wip_pin.paper.notation import SYMBOL_IDS, to_math
from wip_pin.paper.printed.entry import term_value
from wip_pin.paper.readings import Reading
from wip_pin.paper.truth.pinocchio import Truth
from wip_pin.paper.truth.sample import sample_states

#: Pitch step of the finite difference of Pinocchio's alpha_ddot at upright [rad]: alpha_ddot is smooth in alpha,
#: so a central difference with 1e-5 has a truncation error of ~1e-10 relative; rounding ~1e-11.
PITCH_STEP = 1e-5
#: Agreement of the quoted upright rate with the finite difference [-] (truncation and rounding above).
RATE_AGREEMENT = 1e-7
#: A term that vanishes: every value below this [its units], for terms of order one (rounding gives 0 exactly).
VANISHING = 1e-14


@pytest.fixture(scope="module")
def report():
    return run_check(wip_pin.WipParameters.default(), states=200, seed=5)


def test_the_findings_cover_every_failure(report):
    covered = {i for f in FINDINGS for i in f.entries}
    failing = {r.entry.id for r in report.results if r.verdict == "fails"}
    assert failing == covered, (sorted(failing - covered), sorted(covered - failing))


def test_each_finding_about_conventions_is_what_the_check_finds(report):
    absolute = [i for f in FINDINGS for i in f.holds_only_with_absolute_angles]
    assert absolute
    for entry_id in absolute:
        result = report.result(entry_id)
        conventions = {r.wheel_angles for r in result.holds_under}
        assert result.verdict == "holds" and conventions == {"absolute"}, entry_id
    # and every entry that holds only with absolute angles is listed
    listed = set(absolute)
    for result in report.results:
        if result.verdict == "holds" and {r.wheel_angles for r in result.holds_under} == {"absolute"}:
            assert result.entry.id in listed, result.entry.id


def test_diagnoses_agree_with_the_readings(report):
    zero_torque = {r for r in ALL_READINGS if r.torque == "zero"}
    for result in report.results:
        text, holds = result.entry.diagnosis, set(result.holds_under)
        if "zero torque only" in text:
            assert holds == zero_torque, result.entry.id
        if "either wheel-angle convention" in text or "every wheel-angle convention" in text:
            assert {r.wheel_angles for r in holds} == {"absolute", "relative"}, result.entry.id
        if re.search(r"holds with (d the track width and )?absolute wheel angles", text):
            assert {r.wheel_angles for r in holds} == {"absolute"}, result.entry.id


def test_vacuous_readings_are_those_where_every_term_vanishes():
    """u1, u2 hold with zero torque only because both sides are zero; other zero-torque entries are not vacuous."""
    wip = wip_pin.load_wip(wip_pin.WipParameters.default())
    truth = Truth(wip, sample_states(30, seed=9))
    zero = build_context(truth, Reading("full", "absolute", "zero"))
    driven = build_context(truth, Reading("full", "absolute", "random"))
    report = run_check(wip.params, states=30, seed=9, units=False)

    def vanishes(e, ctx):
        return all(np.max(np.abs(term_value(t))) < VANISHING for c in e.terms(ctx, False).values() for t in c)

    checked = 0
    for e in REGISTRY.entries:
        result = report.result(e.id)
        if not any(r.torque == "zero" for r in result.holds_under):
            continue
        # vacuous: nothing is left of the equation without torque, although it says something with torque
        assert (vanishes(e, zero) and not vanishes(e, driven)) == e.vacuous_without_torque, e.id
        checked += 1
    assert checked > 30
    assert REGISTRY.entries and sum(e.vacuous_without_torque for e in REGISTRY.entries) == 2


def test_upright_figures_agree_with_pinocchio():
    params = wip_pin.WipParameters.default()
    wip = wip_pin.load_wip(params)
    accelerations = []
    for alpha in (-PITCH_STEP, PITCH_STEP):
        q = wip.configuration(alpha=alpha)
        dyn = compute_constrained_dynamics(wip, q, np.zeros(wip.model.nv), np.zeros(2), basis="case1")
        accelerations.append(dyn.nu_dot[0])
    rate = (accelerations[1] - accelerations[0]) / (2 * PITCH_STEP)
    figures = compute_upright_pitch_figures(params)
    assert figures.true_rate == pytest.approx(rate, rel=RATE_AGREEMENT)
    assert figures.true_inertia == pytest.approx(params.body_mass * params.gravity * params.com_distance / rate)
    # the printed inertia is c - m_b^2 b^2 / h: kg m^2 minus kg, so in cgs the parts scale by 1e7 and 1e3
    mb, b, r = params.body_mass, params.com_distance, params.wheel_radius
    h = (mb + 2 * params.wheel_mass) * r**2 + 2 * params.wheel_inertia_axial
    inertia_part, mass_part = mb * b**2 + params.body_inertia[1], mb**2 * b**2 / (h / r**2)  # [kg m^2], [kg]
    assert figures.printed_inertia_si == pytest.approx(inertia_part - mass_part / r**2)
    cgs = inertia_part * CGS_MASS * CGS_LENGTH**2 - mass_part / r**2 * CGS_MASS
    assert figures.printed_inertia_cgs == pytest.approx(cgs)
    # the figures the reviewer computed by hand for this robot
    assert figures.printed_inertia_si == pytest.approx(-17.07, abs=0.005)
    assert figures.true_inertia == pytest.approx(0.0296, abs=5e-5)
    assert figures.printed_rate_si == pytest.approx(0.172, abs=5e-4)
    assert figures.printed_rate_cgs == pytest.approx(-41.6, abs=0.05)


def test_case1_coefficients_need_the_corrected_yaw_inertia():
    """a1 with r^2/d^2 but the printed I_theta is off by 3/2 m_W r^2 from Pinocchio's metric (a3 by -3/2 m_W r^2)."""
    params = wip_pin.WipParameters.default()
    wip = wip_pin.load_wip(params)
    ctx = build_context(Truth(wip, sample_states(20, seed=2)), ALL_READINGS[0])
    K, _, _ = ctx.true_case1_metric
    mW, r, d = params.wheel_mass, params.wheel_radius, params.track_width
    m = params.body_mass + 2 * mW
    ixx, _, izz = params.body_inertia
    printed_yaw = (
        2 * params.wheel_inertia_diametral
        + izz * np.cos(ctx.alpha) ** 2
        + 2 * mW * d**2
        + (ixx + params.body_mass * params.com_distance**2) * np.sin(ctx.alpha) ** 2
    )
    a1 = m * r**2 / 4 + r**2 / d**2 * printed_yaw + params.wheel_inertia_axial
    a3 = m * r**2 / 4 - r**2 / d**2 * printed_yaw
    assert np.allclose(a1 - K[:, 1, 1], 1.5 * mW * r**2, rtol=1e-12)
    assert np.allclose(a3 - K[:, 1, 2], -1.5 * mW * r**2, rtol=1e-12)


def test_euler_lagrange_is_minus_what_the_papers_own_equation_gives():
    """With the printed A, -dL/ds_dot^b B^b_{phi1 phi2} phi2_dot of eq:2:2 is minus the printed right side of (13)."""
    import sympy as sp  # here, not at collection: every xdist worker collects the module, one runs this

    th, al, thd, ald, p1d, p2d, xd, yd = sp.symbols("theta alpha thetadot alphadot phi1dot phi2dot xdot ydot")
    r, d, mb, b, m = sp.symbols("r d m_b b m", positive=True)
    A = {  # printed ehresmann_connection: A[s][phi_i]
        "x": (-r * sp.cos(th), -r * sp.cos(th)),
        "y": (-r * sp.sin(th), -r * sp.sin(th)),
        "theta": (r / d, -r / d),
    }

    def curvature(s):  # B^s_{phi1 phi2}: A depends on theta only
        return A["theta"][0] * sp.diff(A[s][1], th) - A["theta"][1] * sp.diff(A[s][0], th)

    dL = {  # dL/ds_dot of the printed Lagrangian
        "x": m * xd - mb * b * sp.sin(al) * sp.sin(th) * thd + mb * b * sp.cos(al) * sp.cos(th) * ald,
        "y": m * yd + mb * b * sp.sin(al) * sp.cos(th) * thd + mb * b * sp.cos(al) * sp.sin(th) * ald,
    }
    rhs_eq22 = -(dL["x"] * curvature("x") + dL["y"] * curvature("y")) * p2d
    on_constraints = {xd: r * sp.cos(th) * (p1d + p2d), yd: r * sp.sin(th) * (p1d + p2d), thd: r / d * (p2d - p1d)}
    printed_13 = -2 * mb * b * r**2 / d * sp.sin(al) * (r / d * (p2d - p1d)) * p2d
    assert sp.simplify(rhs_eq22.subs(on_constraints) + printed_13) == 0
    assert sp.simplify(rhs_eq22.subs(on_constraints) - printed_13) != 0


#: ASCII spellings that the paper's notation replaces.
ASCII_SPELLINGS = re.compile(r"_dot|_ddot|\^-?[0-9]|\b(alpha|theta|phi[12]?|tau[12]|xi[1-4]?|Gamma|Omega[1-4]?)\b")


def test_diagnoses_are_in_the_papers_notation(report):
    ids = [e.id for e in REGISTRY.entries if e.id not in SYMBOL_IDS and e.id.isidentifier() is False]
    for e in REGISTRY.entries:
        for text in (to_math(e.diagnosis), to_math(e.notes), to_math(e.title)):
            assert not ASCII_SPELLINGS.search(text), (e.id, text)
            for other in ids:
                assert not re.search(rf"(?<![\w.`]){re.escape(other)}(?![\w`])", text), (e.id, other, text)


def test_errata_opens_with_the_findings_and_numbers_every_entry(report):
    text = report_to_markdown(report)
    findings = text.index("## Findings")
    assert findings < text.index("| parameter | symbol | value | units |") < text.index("## Summary table")
    for e in REGISTRY.entries:
        assert re.search(r"^### [^\n]* — ", text, flags=re.M)
        assert f"id `{e.id}`" in text
    assert "<WipParameters>" not in text
    assert "α̈/α = +0.172 s⁻² in SI (unstable)" in text
    assert "upright would be stable" not in text


def test_term_labels_name_every_printed_term(report):
    labelled = [e for e in REGISTRY.entries if e.term_labels]
    assert labelled
    for e in labelled:
        units = {u.component: u.terms for u in report.result(e.id).units}
        for component, labels in e.term_labels.items():
            assert len(labels) == len(units[component]), e.id
    # the shape equation's printed inertia: the part that lacks r^2 is the one in kg (times s^-2)
    shape = {u.component: u.terms for u in report.result("eqn:8").units}[""]
    assert shape[:2] == ["kg m^2 s^-2", "kg s^-2"]
