"""Meijaard's benchmark reproduced by the rolling engine, against dynamicisttoolkit (an independent reference)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.dtk_reference import dtk_bicycle

from wip_pin.bicycle import (
    CanonicalMatrices,
    WhippleParameters,
    compute_canonical_matrices,
    critical_speeds,
    eigenvalues,
    load_whipple,
)
from wip_pin.exceptions import StateError

#: Published critical speeds of the benchmark bicycle (Meijaard et al. 2007) [m/s].
WEAVE_SPEED = 4.29238253634111
CAPSIZE_SPEED = 6.02426201538837

#: Acceptance: canonical matrices per entry, relative to the entry (or, for the entries that are exactly zero in
#: the benchmark, to the largest entry of the matrix) [-].
MATRIX_RTOL = 1e-10
#: Acceptance: critical speeds [m/s].
SPEED_TOLERANCE = 1e-9
#: Acceptance: eigenvalues, ABSOLUTE [1/s]. Absolute because near the capsize speed the capsize eigenvalue passes
#: through zero and is ill-conditioned (Meijaard et al. 2007 note it): a relative bound is meaningless there.
EIGENVALUE_ATOL = 1e-9


@pytest.fixture(scope="module")
def benchmark_matrices() -> CanonicalMatrices:
    return compute_canonical_matrices(load_whipple(WhippleParameters.benchmark()))


def _assert_entries_close(ours: np.ndarray, reference: np.ndarray, name: str) -> None:
    scale = np.where(reference == 0.0, np.max(np.abs(reference)), np.abs(reference))
    error = np.abs(ours - reference) / scale
    assert np.all(np.isfinite(ours)), name
    assert np.max(error) <= MATRIX_RTOL, f"{name}: {ours} vs {reference}, relative error {np.max(error):.3g}"


def test_canonical_matrices_equal_dynamicisttoolkit(benchmark_matrices):
    reference = dtk_bicycle().benchmark_matrices()
    for name, ours, theirs in zip(
        ("M", "C1", "K0", "K2"),
        (benchmark_matrices.M, benchmark_matrices.C1, benchmark_matrices.K0, benchmark_matrices.K2),
        reference,
        strict=True,
    ):
        _assert_entries_close(ours, theirs, name)


@pytest.mark.parametrize("seed", [3, 4])
def test_canonical_matrices_of_other_bicycles_equal_meijaards_formulas(seed):
    """Away from the benchmark numbers: dynamicisttoolkit's closed forms of Meijaard's appendix A."""
    rng = np.random.default_rng(seed)
    base = WhippleParameters.benchmark().to_dict()
    while True:
        values = {name: value * (1.0 + 0.4 * (rng.random() - 0.5)) for name, value in base.items()}
        try:
            params = WhippleParameters(**values)
            break
        except ValueError:
            continue
    ours = compute_canonical_matrices(load_whipple(params))
    reference = dtk_bicycle().benchmark_par_to_canonical({k.replace("_", ""): v for k, v in params.to_dict().items()})
    for name, mine, theirs in zip(("M", "C1", "K0", "K2"), (ours.M, ours.C1, ours.K0, ours.K2), reference, strict=True):
        _assert_entries_close(mine, theirs, name)


def test_critical_speeds(benchmark_matrices):
    speeds = critical_speeds(benchmark_matrices)
    assert speeds.weave == pytest.approx(WEAVE_SPEED, abs=SPEED_TOLERANCE)
    assert speeds.capsize == pytest.approx(CAPSIZE_SPEED, abs=SPEED_TOLERANCE)
    assert speeds.self_stable == (speeds.weave, speeds.capsize)
    assert [mode for _, _, mode in speeds.changes] == ["weave", "capsize"]


@pytest.mark.parametrize("speed", range(11))
def test_eigenvalues_equal_those_of_dynamicisttoolkits_matrices(benchmark_matrices, speed):
    M, C1, K0, K2 = dtk_bicycle().benchmark_matrices()
    A, _ = dtk_bicycle().benchmark_state_space(M, C1, K0, K2, float(speed), 9.81)
    reference = np.linalg.eigvals(A)
    reference = reference[np.lexsort((reference.imag, reference.real))]
    ours = eigenvalues(benchmark_matrices, float(speed))
    np.testing.assert_allclose(ours, reference, rtol=0.0, atol=EIGENVALUE_ATOL)


def test_stability_pattern(benchmark_matrices):
    """Below weave an oscillating pair is unstable; between weave and capsize all decay; above, one real grows."""
    low, band, high = (eigenvalues(benchmark_matrices, v) for v in (3.0, 5.0, 7.0))
    top = low[np.argmax(low.real)]
    assert top.real > 0.0 and top.imag != 0.0
    assert np.all(band.real < 0.0)
    top = high[np.argmax(high.real)]
    assert top.real > 0.0 and top.imag == 0.0


def test_bad_speed_range(benchmark_matrices):
    with pytest.raises(StateError):
        critical_speeds(benchmark_matrices, 5.0, 1.0)
    with pytest.raises(StateError):
        eigenvalues(benchmark_matrices, float("nan"))


@pytest.mark.parametrize("speed", [6.0, 6.02, CAPSIZE_SPEED, 6.03])
def test_eigenvalues_near_the_capsize_speed_with_an_absolute_tolerance(benchmark_matrices, speed):
    """The capsize eigenvalue crosses zero here: relative errors are unbounded, so the bound is absolute (1e-9)."""
    M, C1, K0, K2 = dtk_bicycle().benchmark_matrices()
    A, _ = dtk_bicycle().benchmark_state_space(M, C1, K0, K2, float(speed), 9.81)
    reference = np.linalg.eigvals(A)
    reference = reference[np.lexsort((reference.imag, reference.real))]
    ours = eigenvalues(benchmark_matrices, float(speed))
    np.testing.assert_allclose(ours, reference, rtol=0.0, atol=EIGENVALUE_ATOL)
    assert np.min(np.abs(ours.real)) < 5e-3  # the capsize eigenvalue is indeed near zero


#: Meijaard et al. 2007, Table 2, 14 decimals: the weave pair (Re, Im) and the real (capsize, castering)
#: eigenvalues [1/s] at v = 0, 1, ..., 10 m/s. At v = 0 the "weave" entries are the real +3.13..., +5.53...
TABLE_2_WEAVE = {
    0: (3.13164324790656, 5.53094371765393),
    1: (3.52696170990070, 0.80774027519930),
    2: (2.68234517512745, 1.68066296590675),
    3: (1.70675605663975, 2.31582447384325),
    4: (0.41325331521125, 3.07910818603206),
    5: (-0.77534188219585, 4.46486771378823),
    6: (-1.52644486584142, 5.87673060598709),
    7: (-2.13875644258362, 7.19525913329805),
    8: (-2.69348683581097, 8.46037971396931),
    9: (-3.21675402252485, 9.69377351531791),
    10: (-3.72016840437287, 10.90681139476287),
}
TABLE_2_REAL = {
    0: (-3.13164324790656, -5.53094371765393),
    1: (-3.13423125066578, -7.11008014637442),
    2: (-3.07158645641514, -8.67387984831735),
    3: (-2.63366137253667, -10.35101467245920),
    4: (-1.42944427361326, -12.15861426576447),
    5: (-0.32286642900409, -14.07838969279822),
    6: (-0.00406690076970, -16.08537123098026),
    7: (0.10268170574766, -18.15788466125262),
    8: (0.14327879765713, -20.27940894394569),
    9: (0.15790184030917, -22.43788559040858),
    10: (0.16105338653172, -24.62459635017404),
}
#: Table 2 also gives the speed where the weave pair appears (a double root) and the weave frequency at v_w.
DOUBLE_ROOT_SPEED = 0.68428307889246  # [m/s]
WEAVE_FREQUENCY = 3.43503384866144  # [rad/s]
#: The table's 14 decimals, with the absolute bound of the acceptance (see EIGENVALUE_ATOL) [1/s].
TABLE_2_ATOL = EIGENVALUE_ATOL


@pytest.mark.parametrize("speed", range(11))
def test_eigenvalues_equal_meijaards_table_2(benchmark_matrices, speed):
    if speed == 0:
        expected = [*TABLE_2_REAL[0], *TABLE_2_WEAVE[0]]
    else:
        re, im = TABLE_2_WEAVE[speed]
        expected = [*TABLE_2_REAL[speed], complex(re, im), complex(re, -im)]
    expected = np.array(expected, dtype=complex)
    expected = expected[np.lexsort((expected.imag, expected.real))]
    np.testing.assert_allclose(eigenvalues(benchmark_matrices, float(speed)), expected, rtol=0.0, atol=TABLE_2_ATOL)


def test_double_root_speed_and_weave_frequency(benchmark_matrices):
    from wip_pin.bicycle.benchmark import compute_double_root_speed

    assert compute_double_root_speed(benchmark_matrices) == pytest.approx(DOUBLE_ROOT_SPEED, abs=SPEED_TOLERANCE)
    at_weave = eigenvalues(benchmark_matrices, critical_speeds(benchmark_matrices).weave)
    assert np.max(np.abs(at_weave.imag)) == pytest.approx(WEAVE_FREQUENCY, abs=TABLE_2_ATOL)


@pytest.mark.parametrize(
    "changes",
    [
        {"lam": -0.2, "c": -0.05},  # steer axis tilted forward, negative trail
        {"lam": 0.0},  # vertical steer axis
        {"lam": 1.2, "c": 0.3},  # a chopper
        {"r_F": 0.7, "w": 1.5},  # a penny-farthing-like front wheel
    ],
)
def test_canonical_matrices_of_unusual_geometries_equal_meijaards_formulas(changes):
    params = WhippleParameters.benchmark().with_values(**changes)
    ours = compute_canonical_matrices(load_whipple(params))
    reference = dtk_bicycle().benchmark_par_to_canonical({k.replace("_", ""): v for k, v in params.to_dict().items()})
    for name, mine, theirs in zip(("M", "C1", "K0", "K2"), (ours.M, ours.C1, ours.K0, ours.K2), reference, strict=True):
        _assert_entries_close(mine, theirs, name)
