"""The Pinocchio model itself: layout, and agreement of Pinocchio's algorithms on it."""

import numpy as np
import pinocchio as pin
from helpers.robots import random_state

#: Agreement of two Pinocchio algorithms on the same quantity [-] (rounding).
ALGORITHM_AGREEMENT = 1e-12
#: Central-difference step for dM/dt along v [s], and its accuracy [-].
FD_STEP = 1e-6
FD_TOLERANCE = 1e-8


def test_layout(wip):
    model = wip.model
    assert (model.nq, model.nv) == (9, 6)
    assert list(model.names[:3]) == ["universe", "root_planar", "root_pitch"]
    assert wip.layout.wheel_v == (4, 5)
    q = pin.neutral(model)
    assert q[2] == 1.0 and q[3] == 0.0  # cos, sin of the heading


def test_coriolis_matrix_is_consistent(wip, rng):
    """C v = h - g and dM/dt = C + C^T: fails with a composite root joint in pin 4.1."""
    model, data = wip.model, wip.data
    for _ in range(20):
        q, v, _ = random_state(wip, rng)
        C = pin.computeCoriolisMatrix(model, data, q, v).copy()
        g = pin.computeGeneralizedGravity(model, data, q).copy()
        h = pin.nonLinearEffects(model, data, q, v).copy()
        assert np.abs(C @ v - (h - g)).max() < ALGORITHM_AGREEMENT * (1 + np.abs(h).max())
        M_plus = pin.crba(model, data, pin.integrate(model, q, FD_STEP * v)).copy()
        M_minus = pin.crba(model, data, pin.integrate(model, q, -FD_STEP * v)).copy()
        M_dot = (M_plus - M_minus) / (2 * FD_STEP)
        assert np.abs(M_dot - C - C.T).max() < FD_TOLERANCE


def test_aba_inverts_crba(wip, rng):
    model, data = wip.model, wip.data
    for _ in range(20):
        q, v, tau = random_state(wip, rng)
        full_tau = wip.actuation_matrix() @ tau
        a = pin.aba(model, data, q, v, full_tau)
        M = pin.crba(model, data, q)
        h = pin.nonLinearEffects(model, data, q, v)
        assert np.abs(M @ a + h - full_tau).max() < ALGORITHM_AGREEMENT * (1 + np.abs(full_tau).max() + np.abs(h).max())
        np.testing.assert_allclose(pin.computeMinverse(model, data, q), np.linalg.inv(M), rtol=1e-9, atol=1e-9)
