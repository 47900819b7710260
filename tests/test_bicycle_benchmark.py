"""Meijaard's benchmark reproduced by the rolling engine, against dynamicisttoolkit (an independent reference)."""

from __future__ import annotations

import numpy as np
import pytest

from wip_pin.bicycle import (
    CanonicalMatrices,
    WhippleParameters,
    compute_canonical_matrices,
    critical_speeds,
    eigenvalues,
    load_whipple,
)
from wip_pin.exceptions import StateError

dtk_bicycle = pytest.importorskip("dtk.bicycle", reason="dynamicisttoolkit is a test dependency")

#: Published critical speeds of the benchmark bicycle (Meijaard et al. 2007, section 5) [m/s].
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
    reference = dtk_bicycle.benchmark_matrices()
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
    reference = dtk_bicycle.benchmark_par_to_canonical({k.replace("_", ""): v for k, v in params.to_dict().items()})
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
    M, C1, K0, K2 = dtk_bicycle.benchmark_matrices()
    A, _ = dtk_bicycle.benchmark_state_space(M, C1, K0, K2, float(speed), 9.81)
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
    M, C1, K0, K2 = dtk_bicycle.benchmark_matrices()
    A, _ = dtk_bicycle.benchmark_state_space(M, C1, K0, K2, float(speed), 9.81)
    reference = np.linalg.eigvals(A)
    reference = reference[np.lexsort((reference.imag, reference.real))]
    ours = eigenvalues(benchmark_matrices, float(speed))
    np.testing.assert_allclose(ours, reference, rtol=0.0, atol=EIGENVALUE_ATOL)
    assert np.min(np.abs(ours.real)) < 5e-3  # the capsize eigenvalue is indeed near zero
