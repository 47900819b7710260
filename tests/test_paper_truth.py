"""The truth side of the paper check, checked against second computations."""

import numpy as np
import pinocchio as pin
import pytest
from helpers.robots import relative_difference

import wip_pin
from wip_pin.engine.dynamics import compute_momentum_rates
from wip_pin.paper import REGISTRY
from wip_pin.paper.check import UNIT_READING, CheckError, component_scale, entry_context, run_check
from wip_pin.paper.printed.calculus import d_dcoordinate, d_dvelocity
from wip_pin.paper.printed.entry import Entry, TrueTerm
from wip_pin.paper.printed.symmetry import printed_action
from wip_pin.paper.readings import ALL_READINGS
from wip_pin.paper.truth.context import Context
from wip_pin.paper.truth.pinocchio import Truth
from wip_pin.paper.truth.quantities_geometry import compute_ranks
from wip_pin.paper.truth.rates import rates_inverse, rates_matrices
from wip_pin.paper.truth.sample import rescale_parameters, rescale_sample, sample_states
from wip_pin.paper.truth.se2 import compose, spatial_to_body
from wip_pin.paper.units import RESCALE_FACTORS, format_units, measure_exponents, measure_exponents_many, parse_units

#: Agreement between two exact computations of the same quantity [-] (rounding).
EXACT = 1e-12
#: Pitch stencil vs a central difference with a different step: the central
#: difference's own truncation error (~h^2 |M'''| with h = 1e-4) dominates.
STENCIL_AGREEMENT = 1e-7


@pytest.fixture(scope="module")
def truth():
    wip = wip_pin.load_wip(wip_pin.WipParameters.default())
    return Truth(wip, sample_states(40, seed=4))


def test_accelerations_match_the_kkt_solve(truth):
    wip = truth.wip
    for torque in ("zero", "random", "random-no-reaction"):
        a = truth.accelerations(torque)
        Q = truth.generalized_force(torque)
        for i in range(len(truth.sample)):
            expected = pin.forwardDynamics(
                wip.model,
                wip.data,
                truth.q[i],
                truth.v[i],
                Q[i],
                wip_pin.compute_constraint_matrix(wip, truth.q[i]),
                np.zeros(3),
                0.0,
            )
            assert relative_difference(a[i], expected) < EXACT


def test_momentum_rates_match_the_coriolis_path(truth):
    rates = truth.momentum_rates(truth.accelerations("random"))
    for i in range(len(truth.sample)):
        expected = compute_momentum_rates(truth.wip, truth.q[i], truth.v[i], truth.sample.tau[i])
        assert relative_difference(rates[i], expected) < 1e-10


def test_pitch_stencil_matches_central_differences(truth):
    wip, h = truth.wip, 1e-4
    for i in range(10):
        plus, minus = truth.q[i].copy(), truth.q[i].copy()
        plus[4] += h
        minus[4] -= h
        fd = (pin.crba(wip.model, wip.data, plus) - pin.crba(wip.model, wip.data, minus)) / (2 * h)
        assert np.abs(truth.dM[i] - fd).max() < STENCIL_AGREEMENT * np.abs(truth.M[i]).max()


def test_mass_matrix_depends_on_the_pitch_only(truth):
    """What the stencil assumes: M(q) changes with alpha alone (symmetric robot)."""
    wip = truth.wip
    q = truth.q[0].copy()
    base = pin.crba(wip.model, wip.data, q).copy()
    moved = wip.configuration(x=3.0, y=-1.0, theta=2.0, alpha=q[4], phi_left=1.0, phi_right=-2.0)
    assert np.abs(pin.crba(wip.model, wip.data, moved) - base).max() < EXACT * np.abs(base).max()


def test_se2_operations_match_pinocchio(rng):
    def se3(g):
        return pin.SE3(pin.utils.rpyToMatrix(0.0, 0.0, g[2]), np.array([g[0], g[1], 0.0]))

    g = rng.uniform(-3, 3, (20, 3))
    h = rng.uniform(-3, 3, (20, 3))
    twists = rng.normal(size=(20, 3))
    gh = compose(g, h)
    body = spatial_to_body(g, twists)
    for i in range(20):
        product = se3(g[i]) * se3(h[i])
        assert np.allclose(product.translation[:2], gh[i, :2], atol=EXACT)
        assert np.allclose(product.rotation, pin.utils.rpyToMatrix(0.0, 0.0, gh[i, 2]), atol=EXACT)
        motion = se3(g[i]).actInv(
            pin.Motion(np.array([twists[i, 0], twists[i, 1], 0.0]), np.array([0.0, 0.0, twists[i, 2]]))
        )
        assert np.allclose([motion.linear[0], motion.linear[1], motion.angular[2]], body[i], atol=EXACT)


def _unit_contexts(params, sample):
    """The robot's context and one per robot rescaled along each unit axis, as the unit analysis builds them."""
    contexts = [Context(Truth(wip_pin.load_wip(params), sample), UNIT_READING, {}, printed_action)]
    for axis, factor in enumerate(RESCALE_FACTORS):
        units = [1.0, 1.0, 1.0]
        units[axis] = factor
        scaled = Truth(wip_pin.load_wip(rescale_parameters(params, *units)), rescale_sample(sample, *units))
        contexts.append(Context(scaled, UNIT_READING, {}, printed_action))
    return contexts


#: Entries whose truth side is evaluated at a state built from printed symbols that mix units: theorem1.l_Omega
#: is an identity for any A1, A2, so both of its forms use the printed A1, A2 (which lack a factor r) in xi.
STATES_OF_MIXED_UNITS = {"theorem1.l_Omega"}


def test_truth_terms_have_the_declared_units():
    """Pinocchio is dimensionally consistent: every truth term must scale with its declared units."""
    params = wip_pin.WipParameters.default()
    sample = sample_states(5, seed=8)
    contexts = _unit_contexts(params, sample)
    checked = 0
    for entry in REGISTRY.entries:
        if entry.id in STATES_OF_MIXED_UNITS:
            continue
        evaluations = [entry.terms(entry_context(entry, ctx), entry.has_alternative) for ctx in contexts]
        for name, terms in evaluations[0].items():
            scale = component_scale(entry, name, (params.total_mass, params.com_distance, params.gravity))
            for k, term in enumerate(terms):
                if not isinstance(term, TrueTerm):
                    continue
                values = [np.asarray(ev[name][k].value, dtype=float) for ev in evaluations]
                exponents = measure_exponents(values[0], values[1:], 1e-12 * scale)
                if exponents is None:
                    continue
                assert exponents == parse_units(entry.units_of(name)), (entry.id, name, k, exponents)
                checked += 1
    assert checked > 100


def test_units_round_trip():
    for text in ("kg m^2 s^-2", "m", "1", "kg^-1 m^-2", "s^-1"):
        assert format_units(parse_units(text)) == text


def test_exact_derivatives():
    class Values:
        alpha = np.array([0.3, -1.1])
        w = np.array([2.0, -0.5])

    assert np.allclose(d_dcoordinate(lambda c: np.sin(c.alpha), Values(), "alpha"), np.cos(Values.alpha), atol=1e-15)
    quadratic = lambda c: 3.0 * c.w**2 + 2.0 * c.w * np.cos(c.alpha)  # noqa: E731
    assert np.allclose(
        d_dvelocity(quadratic, Values(), "w", 1.0), 6.0 * Values.w + 2.0 * np.cos(Values.alpha), atol=1e-14
    )


def test_printed_lc_matrix_form_equals_its_expression(truth):
    """The printed L_c written as 1/2 nu^T K nu - V (used for derivatives) is the printed expression."""
    from wip_pin.paper.printed import symbols
    from wip_pin.paper.printed.section2_dynamics import lc_metric

    for reading in ALL_READINGS[:4]:
        ctx = Context(truth, reading)
        nu = np.column_stack([ctx.alphadot, ctx.phi1dot, ctx.phi2dot])
        for corrected in (False, True):
            K = lc_metric(ctx, corrected)
            quadratic = 0.5 * np.einsum("ni,nij,nj->n", nu, K, nu) - ctx.m_b * ctx.b * ctx.g * (np.cos(ctx.alpha) - 1)
            expression = symbols.constrained_lagrangian_case1(ctx, ctx.alphadot, ctx.phi1dot, ctx.phi2dot, corrected)
            assert np.allclose(quadratic, expression, rtol=1e-13, atol=1e-15)


def test_a_nan_term_is_an_error_not_a_verdict(truth):
    def broken(ctx, corrected=False):
        return {"": [ctx.alpha * np.nan, ctx.alpha]}

    entry = Entry(id="broken", section="Appendix", title="t", printed_latex="x", terms=broken, dims={"": "1"})
    with pytest.raises(CheckError, match="not finite"):
        run_check(wip_pin.WipParameters.default(), states=5, entries=[entry], units=False)


def test_rates_inverse_is_the_inverse_of_the_rates_matrix():
    wip = wip_pin.load_wip(wip_pin.WipParameters.default())
    theta = np.random.default_rng(5).uniform(-np.pi, np.pi, 64)
    for wheel_angles in ("absolute", "relative"):
        P, _ = rates_matrices(theta, wheel_angles, wip.layout)
        inverse = rates_inverse(theta, wheel_angles, wip.layout)
        assert np.max(np.abs(np.matmul(inverse, P) - np.eye(6))) < EXACT
        assert np.max(np.abs(inverse - np.linalg.inv(P))) < EXACT


def test_chunks_give_the_residuals_of_one_pass(monkeypatch):
    """The check evaluates the states chunk by chunk; the worst residual over chunks is that of one pass."""
    from wip_pin.paper import check

    params = wip_pin.WipParameters.default()
    whole = run_check(params, states=30, seed=2, units=False)
    monkeypatch.setattr(check, "CHUNK_STATES", 7)
    chunked = run_check(params, states=30, seed=2, units=False)
    for a, b in zip(whole.results, chunked.results, strict=True):
        assert [r.max_rel_residual for r in a.readings] == [r.max_rel_residual for r in b.readings], a.entry.id
        assert a.alternative_max_rel_residual == b.alternative_max_rel_residual, a.entry.id


def _printed_term_values(params, sample):
    """(base, scaled, zero) of every printed term of every entry, as the unit analysis measures them."""
    contexts = _unit_contexts(params, sample)
    out = []
    for entry in REGISTRY.entries:
        evaluations = [entry.terms(entry_context(entry, ctx), False) for ctx in contexts]
        for name, terms in evaluations[0].items():
            zero = 1e-12 * component_scale(entry, name, (params.total_mass, params.com_distance, params.gravity))
            for k, term in enumerate(terms):
                if not isinstance(term, TrueTerm):
                    values = [np.asarray(ev[name][k], dtype=float) for ev in evaluations]
                    out.append((values[0], values[1:], zero))
    return out


def test_batched_exponents_equal_the_per_term_measurement():
    """measure_exponents_many (the unit analysis' batch) gives measure_exponents' result for every term."""
    params = wip_pin.WipParameters.default()
    terms = _printed_term_values(params, sample_states(6, seed=1))
    # and the cases the real terms may not reach: vanishing, sign change, non-finite, mixed units, a scalar,
    # a term whose scaled values have another size (measured one by one), a state-varying exponent
    base = np.array([1.0, 2.0, 3.0])
    terms += [
        (np.zeros(3), [base, base, base], 0.0),
        (np.array([1e-20, 0.0, 0.0]), [base, base, base], 1e-12),
        (base, [-2.0 * base, 3.0 * base, 5.0 * base], 0.0),
        (base, [2.0 * base, np.array([3.0, np.nan, 9.0]), 5.0 * base], 0.0),
        (base, [2.0 * base, np.array([3.0, np.inf, 9.0]), 5.0 * base], 0.0),
        (base, [2.0 * base, 3.0 * base, 5.0**-2 * base], 0.0),
        (base, [2.0 * base + 1.0, 3.0 * base, 5.0 * base], 0.0),
        (base, [2.0 ** np.array([1.0, 1.0, 2.0]) * base, 3.0 * base, 5.0 * base], 0.0),
        (base, [1.5 * base, 3.0 * base, 5.0 * base], 0.0),
        (np.array(4.0), [np.array(8.0), np.array(4.0), np.array(0.16)], 0.0),
        (np.array([0.0, 2.0]), [np.array([1.0, 4.0]), np.array([7.0, 2.0]), np.array([-1.0, 2.0])], 0.0),
        (np.array([np.nan, 2.0]), [np.array([1.0, 4.0]), np.array([7.0, 2.0]), np.array([-1.0, 2.0])], 0.0),
        (np.array([np.inf, 2.0]), [np.array([1.0, 4.0]), np.array([7.0, 2.0]), np.array([-1.0, 2.0])], 0.0),
    ]
    expected = [measure_exponents(b, s, z) for b, s, z in terms]
    assert measure_exponents_many(terms) == expected
    assert {"inconsistent", None} <= {e for e in expected if not isinstance(e, tuple)}
    assert sum(isinstance(e, tuple) for e in expected) > 100
    with pytest.raises(IndexError):  # another size: as measure_exponents, which it falls back to
        measure_exponents_many([(base, [base[:2], base, base], 0.0)])


def test_rescaled_truth_takes_the_basis_the_constraint_test_would():
    """Truth(..., constant_constraints=True) (the unit analysis' rescaled robots) skips only the test of A(q)."""
    params = wip_pin.WipParameters.default()
    sample = sample_states(4, seed=2)
    for units in ((2.0, 1.0, 1.0), (1.0, 3.0, 1.0), (1.0, 1.0, 5.0)):
        robot = wip_pin.load_wip(rescale_parameters(params, *units))
        shortcut = Truth(robot, rescale_sample(sample, *units), constant_constraints=True)
        checked = Truth(robot, rescale_sample(sample, *units))  # raises if the constraints depended on q
        assert np.array_equal(shortcut.S_body, checked.S_body)
        assert np.array_equal(shortcut.v, checked.v)


def test_rank_test_agrees_with_svd_ranks():
    """compute_ranks' Gram test gives numpy's SVD rank, deficient stacks included."""
    rng = np.random.default_rng(3)
    full = rng.normal(size=(300, 6, 3))
    one_short = full.copy()
    one_short[:, :, 2] = 2.0 * full[:, :, 0] - 0.5 * full[:, :, 1]  # rank 2
    two_short = full.copy()
    two_short[:, :, 1] = -full[:, :, 0]
    two_short[:, :, 2] = 3.0 * full[:, :, 0]  # rank 1
    nearly = full.copy()
    nearly[:, :, 2] = full[:, :, 0] + 1e-9 * full[:, :, 2]  # independent, but the Gram test defers to the SVD
    square = rng.normal(size=(300, 3, 3))
    stacks = np.concatenate([full, one_short, two_short, nearly, np.zeros((5, 6, 3))])
    assert np.array_equal(compute_ranks(stacks), np.linalg.matrix_rank(stacks))
    assert np.array_equal(compute_ranks(square), np.linalg.matrix_rank(square))
    assert np.array_equal(compute_ranks(full[:, :, 0:2]), np.full(300, 2))  # k = 2: LAPACK's determinant
