"""The truth side of the paper check, checked against second computations."""

import numpy as np
import pinocchio as pin
import pytest
from helpers.robots import relative_difference

import wip_pin
from wip_pin.engine.coordinates import V_FORWARD, V_LATERAL, V_YAW
from wip_pin.engine.dynamics import compute_momentum_rates
from wip_pin.paper import REGISTRY
from wip_pin.paper.calculus import d_dcoordinate, d_dvelocity
from wip_pin.paper.check import UNIT_READING, CheckError, _evaluate, _Scales, _scales, _unit_robot, run_check
from wip_pin.paper.context import Context
from wip_pin.paper.entry import Entry, TrueTerm
from wip_pin.paper.readings import ALL_READINGS, Reading
from wip_pin.paper.se2 import compose, spatial_to_body
from wip_pin.paper.truth import Truth, rescale_parameters, rescale_sample, sample_states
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
    rates = truth.momentum_rates("random")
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
    contexts = [Context(Truth(wip_pin.load_wip(params), sample), UNIT_READING)]
    for axis, factor in enumerate(RESCALE_FACTORS):
        units = [1.0, 1.0, 1.0]
        units[axis] = factor
        scaled = Truth(wip_pin.load_wip(rescale_parameters(params, *units)), rescale_sample(sample, *units))
        contexts.append(Context(scaled, UNIT_READING))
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
        evaluations = [entry.terms(ctx, True if entry.has_alternative else False) for ctx in contexts]
        for name, terms in evaluations[0].items():
            scale = _Scales(entry, (params.total_mass, params.com_distance, params.gravity))[name]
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
        memo = None
        alpha = np.array([0.3, -1.1])
        w = np.array([2.0, -0.5])

    assert np.allclose(d_dcoordinate(lambda c: np.sin(c.alpha), Values(), "alpha"), np.cos(Values.alpha), atol=1e-15)
    quadratic = lambda c: 3.0 * c.w**2 + 2.0 * c.w * np.cos(c.alpha)  # noqa: E731
    assert np.allclose(
        d_dvelocity(quadratic, Values(), "w", 1.0), 6.0 * Values.w + 2.0 * np.cos(Values.alpha), atol=1e-14
    )


def test_printed_lc_matrix_form_equals_its_expression(truth):
    """The printed L_c written as 1/2 nu^T K nu - V (used for derivatives) is the printed expression."""
    from wip_pin.paper import symbols
    from wip_pin.paper.entries_section2 import lc_metric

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
    ctx = Context(truth, ALL_READINGS[0])
    with pytest.raises(CheckError, match="not finite"):
        _evaluate(entry, ctx, False, _Scales(entry, (1.0, 1.0, 9.81)))
    with pytest.raises(CheckError):
        run_check(wip_pin.WipParameters.default(), states=5, entries=[entry], units=False)


def test_each_entry_evaluated_only_under_the_readings_it_depends_on_loses_nothing():
    """run_check evaluates an entry once per value of the reading fields it reads (and copies the result to
    the other readings); evaluating every entry under all twelve readings gives the very same residuals."""
    params = wip_pin.WipParameters.default()
    sample = sample_states(40, seed=0)
    report = run_check(params, states=40, seed=0, units=False)
    truth = Truth(wip_pin.load_wip(params), sample)
    scales = _scales(truth.wip)
    for reading in ALL_READINGS:
        ctx = Context(truth, reading)
        for result in report.results:
            direct = _evaluate(result.entry, ctx, False, _Scales(result.entry, scales))
            reported = next(r.max_rel_residual for r in result.readings if r.reading == reading)
            assert direct == reported, (result.entry.id, reading.name)


def test_reused_trigonometry_is_numpys():
    """symbols.sin/cos reuse their value for a read-only array only, bit for bit np.sin/np.cos, and never for
    anything that may change (writeable arrays, complex-step arrays, floats)."""
    from wip_pin.paper import symbols

    values = np.random.default_rng(3).uniform(-3.0, 3.0, 50)
    fixed = symbols.read_only(values)
    first = symbols.sin(fixed)
    assert symbols.sin(fixed) is first and np.array_equal(first, np.sin(values))
    assert not first.flags.writeable  # a caller cannot change the kept value
    with pytest.raises(ValueError):
        first += 1.0
    writeable = values.copy()
    assert symbols.cos(writeable) is not symbols.cos(writeable)
    assert np.array_equal(symbols.cos(writeable), np.cos(values))
    stepped = fixed + 1j * 1e-30
    assert np.array_equal(symbols.sin(stepped), np.sin(stepped))
    assert symbols.cos(0.5) == np.cos(0.5)
    writeable[:] = 0.0  # a writeable array is recomputed after a change
    assert np.array_equal(symbols.cos(writeable), np.ones(50))


def test_rates_inverse_is_the_inverse_of_the_rates_matrix():
    from wip_pin.paper.truth import rates_inverse, rates_matrices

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
        evaluations = [entry.terms(ctx, False) for ctx in contexts]
        for name, terms in evaluations[0].items():
            zero = 1e-12 * _Scales(entry, (params.total_mass, params.com_distance, params.gravity))[name]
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


def test_unit_analysis_reuses_only_the_robot_of_the_parameters():
    params = wip_pin.WipParameters.default()
    wip = wip_pin.load_wip(params)
    assert _unit_robot(wip, params) is wip
    other = _unit_robot(wip, params.with_values(body_mass=2.0))
    assert other is not wip and other.params == params.with_values(body_mass=2.0)
    heavier = wip_pin.load_wip(params, gravity=9.0)
    assert _unit_robot(heavier, params) is not heavier
    reloaded = _unit_robot(wip_pin.load_wip(params.with_values(track_width=0.3)), params)
    assert reloaded.params == params and reloaded.model == wip.model


@pytest.mark.parametrize("wheel_angles", ["absolute", "relative"])
def test_constant_matrix_products_equal_their_einsum_forms(wheel_angles):
    """The shared products with a constant matrix (matmul, for speed) are the einsum contractions, bit for bit."""
    truth = Truth(wip_pin.load_wip(wip_pin.WipParameters.default()), sample_states(2000, seed=5))
    c = Context(truth, Reading("full", wheel_angles, "zero"))
    S1, _ = c.case_basis("case1")
    assert np.array_equal(c.true_constraint_forms, np.einsum("ij,njk->nik", truth.A_pin, c.P_inv))
    assert np.array_equal(c.true_horizontal_lifts, np.einsum("nij,jb->nib", c.P, S1))
    assert np.array_equal(c.true_horizontal_lifts_theta_derivative, np.einsum("nij,jb->nib", c.dP, S1))
    K, _, _ = c.metric("case2")
    S2, _ = c.case_basis("case2")
    Xi = np.zeros((4, 3))
    Xi[0:3, :] = S2[[V_FORWARD, V_LATERAL, V_YAW], :]
    Xi[3, 1] = 1.0
    _, Gamma = c.true_connection
    assert np.array_equal(Gamma, np.einsum("ig,ngh->nih", Xi[:, 1:3], np.linalg.inv(K[:, 1:3, 1:3])))
    rates = np.einsum("nij,jk->nik", c.P, truth.generators)
    for k, generator in enumerate(c.true_generators_5d):
        expected = (*(rates[:, i, k] for i in range(4)), 0.5 * (rates[:, 4, k] + rates[:, 5, k]))
        assert all(np.array_equal(a, b) for a, b in zip(generator, expected, strict=True))


def test_rank_test_agrees_with_svd_ranks():
    """_rank's Gram test (cofactor 3 x 3 determinants) gives numpy's SVD rank, deficient stacks included."""
    from wip_pin.paper.entries_symmetry import _det3, _rank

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
    assert np.array_equal(_rank(stacks), np.linalg.matrix_rank(stacks))
    assert np.array_equal(_rank(square), np.linalg.matrix_rank(square))
    assert np.array_equal(_rank(full[:, :, 0:2]), np.full(300, 2))  # k = 2: LAPACK's determinant
    gram = np.matmul(np.swapaxes(full, 1, 2), full)
    assert np.allclose(_det3(gram), np.linalg.det(gram), rtol=EXACT, atol=0.0)


def test_d_q_shares_the_residuals_of_x1_x3_and_they_are_the_unshared_ones():
    """D_q.case1's components are X1-X3.case1's (SharedComponent, residual computed once); with the memo off
    (plain lists, every residual computed) every residual is the same, and a shared residual is per scale."""
    from wip_pin.paper.calculus import Override
    from wip_pin.paper.entry import SharedComponent, component_max_residual

    params = wip_pin.WipParameters.default()
    truth = Truth(wip_pin.load_wip(params), sample_states(300, seed=6))
    scales = _scales(truth.wip)
    entries = {e.id: e for e in REGISTRY.entries}
    for reading in ALL_READINGS:
        ctx = Context(truth, reading)
        plain = Override(ctx)  # memo and velocity_memo None: nothing shared
        for corrected in (False, True):
            d_q = entries["D_q.case1"].terms(ctx, corrected)
            for k in (1, 2, 3):
                x_k = entries[f"X{k}.case1"].terms(ctx, corrected)
                for row, terms in x_k.items():
                    assert isinstance(terms, SharedComponent) and d_q[f"X{k}.{row}"] is terms
                assert not isinstance(entries[f"X{k}.case1"].terms(plain, corrected)["left"], SharedComponent)
            for entry_id in ("D_q.case1", "X1.case1", "X2.case1", "X3.case1"):
                entry = entries[entry_id]
                shared_value = _evaluate(entry, ctx, corrected, _Scales(entry, scales))
                assert shared_value == _evaluate(entry, plain, corrected, _Scales(entry, scales)), entry_id
    terms = entries["X1.case1"].terms(Context(truth, ALL_READINGS[0]), False)["left"]
    small, large = component_max_residual(terms, 1e-9), component_max_residual(terms, 1e9)
    assert small == component_max_residual(list(terms), 1e-9) and large == component_max_residual(list(terms), 1e9)
    assert small != large


@pytest.mark.parametrize("wheel_angles", ["absolute", "relative"])
def test_states_last_curvature_is_the_states_first_one(wheel_angles):
    """true_curvature and curvature.formula, computed with the states last in memory, are the states-first
    broadcasts bit for bit, and a residual does not depend on its terms' memory order."""
    from wip_pin.paper.entry import component_max_residual

    truth = Truth(wip_pin.load_wip(wip_pin.WipParameters.default()), sample_states(500, seed=7))
    c = Context(truth, Reading("full", wheel_angles, "zero"))
    X = c.true_horizontal_lifts
    dX = c.true_horizontal_lifts_theta_derivative[:, 0:3, :]
    theta_part = X[:, 2, :]
    lie = dX[:, :, None, :] * theta_part[:, None, :, None] - dX[:, :, :, None] * theta_part[:, None, None, :]
    assert np.array_equal(c.true_curvature, lie)
    entry = next(e for e in REGISTRY.entries if e.id == "curvature.formula")
    A_theta = c.true_ehresmann[:, 2, :]
    dA = -dX
    formula = A_theta[:, None, :, None] * dA[:, :, None, :] - A_theta[:, None, None, :] * dA[:, :, :, None]
    for k, (name, (printed, true_term)) in enumerate(entry.terms(c, False).items()):
        assert np.array_equal(printed.value, formula[:, k]) and np.array_equal(true_term.value, -lie[:, k]), name
        states_first = [formula[:, k], -lie[:, k]]
        assert component_max_residual([printed, true_term], 1e-3) == component_max_residual(states_first, 1e-3)
