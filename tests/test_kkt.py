"""The constrained accelerations: Pinocchio's KKT solve against the projection onto D."""

import numpy as np
import pinocchio as pin
import pytest
from helpers.robots import random_state, relative_difference

from wip_pin.engine import kkt
from wip_pin.engine.constraints import compute_constraint_drift, compute_constraint_matrix
from wip_pin.engine.dynamics import compute_constrained_dynamics, compute_kkt_dynamics

#: The KKT solve and the projection are two factorisations of one linear
#: system: they agree to the rounding of the 6 x 6 solves [-].
KKT_AGREEMENT = 1e-12


def _solves(wip, rng, data=None, count=50):
    """(data, B tau, A, drift) at ``count`` random states, M and h computed into ``data`` (a fresh one by default)."""
    data = wip.model.createData() if data is None else data
    for _ in range(count):
        q, v, tau = random_state(wip, rng)
        A = compute_constraint_matrix(wip, q)
        drift = compute_constraint_drift(wip, q, v)
        generalized = wip.actuation_matrix() @ tau
        pin.crba(wip.model, data, q)
        pin.nonLinearEffects(wip.model, data, q, v)
        yield data, generalized, A, drift


def test_the_kkt_solve_equals_the_projection(wip, rng):
    assert kkt.KKT_BACKEND == "pinocchio"  # pin 4.1 has the call: the comparison below is not trivial
    for data, tau, A, drift in _solves(wip, rng):
        solved = kkt.compute_constrained_accelerations(wip.model, data, tau, A, drift)
        projected = kkt.compute_projected_accelerations(wip.model, data, tau, A, drift)
        assert relative_difference(solved, projected) < KKT_AGREEMENT
        assert np.max(np.abs(A @ solved + drift)) < KKT_AGREEMENT * (np.max(np.abs(solved)) + 1.0)


def test_the_projection_of_a_rank_deficient_jacobian_equals_the_kkt_solve_of_its_independent_rows(wip, rng):
    """Rows that are combinations of others (coaxial wheels' lateral rows at one q) change nothing.

    The projection gets A with a dependent row appended (its drift the same
    combination, as for a motion that keeps both); Pinocchio's KKT solve gets
    the independent rows only.
    """
    for data, tau, A, drift in _solves(wip, rng):
        weights = rng.normal(size=A.shape[0])
        deficient = np.vstack([A, weights @ A])
        deficient_drift = np.append(drift, weights @ drift)
        assert np.linalg.matrix_rank(deficient) == A.shape[0]
        solved = kkt.compute_constrained_accelerations(wip.model, data, tau, A, drift)
        projected = kkt.compute_projected_accelerations(wip.model, data, tau, deficient, deficient_drift)
        assert relative_difference(solved, projected) < KKT_AGREEMENT


def test_without_pinocchios_call_the_projection_runs(wip, rng, monkeypatch):
    monkeypatch.setattr(kkt, "_KKT", None)
    for data, tau, A, drift in _solves(wip, rng):
        with_projection = kkt.compute_constrained_accelerations(wip.model, data, tau, A, drift)
        assert np.array_equal(with_projection, kkt.compute_projected_accelerations(wip.model, data, tau, A, drift))


@pytest.mark.parametrize("backend", ["pinocchio", "projection"])
def test_kkt_dynamics_equal_the_constrained_dynamics_by_either_backend(wip, rng, monkeypatch, backend):
    if backend == "projection":
        monkeypatch.setattr(kkt, "_KKT", None)
    for _ in range(20):
        q, v, tau = random_state(wip, rng)
        a, multipliers = compute_kkt_dynamics(wip, q, v, tau)
        projected = compute_constrained_dynamics(wip, q, v, tau)
        assert relative_difference(a, projected.a) < KKT_AGREEMENT
        assert relative_difference(multipliers, projected.multipliers) < KKT_AGREEMENT


def test_pinocchios_kkt_call_lives_in_one_module():
    from pathlib import Path

    import wip_pin

    package = Path(wip_pin.__file__).parent
    callers = sorted(
        str(path.relative_to(package)) for path in package.rglob("*.py") if "forwardDynamics" in path.read_text()
    )
    assert callers == ["engine/kkt.py"]


@pytest.mark.parametrize("backend", ["pinocchio", "projection"])
def test_the_bound_solve_is_the_constrained_accelerations(wip, rng, monkeypatch, backend):
    """The solve bound to one model and data (the evaluator's) gives the projection's accelerations."""
    if backend == "projection":
        monkeypatch.setattr(kkt, "_KKT", None)
    data = wip.model.createData()
    solve = kkt.bind_constrained_accelerations(wip.model, data)
    for _, generalized, A, drift in _solves(wip, rng, data, count=20):
        projected = kkt.compute_projected_accelerations(wip.model, data, generalized, A, drift)
        assert relative_difference(solve(generalized, A, drift), projected) < KKT_AGREEMENT
