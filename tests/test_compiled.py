"""The compiled evaluator of the reduced dynamics (wip_pin._reduced_kkt) against the Python one it replaces.

It must be built and used wherever wip_pin is installed with a compiler
(CI included); ``WIP_PIN_PYTHON_KKT=1`` is the one way to run without it,
and this file checks that way too.
"""

import os
import subprocess
import sys

import numpy as np
import pytest
from robots import random_state, relative_difference

import wip_pin
from wip_pin.compiled import FORCE_PYTHON_VARIABLE, compiled_status
from wip_pin.dynamics import ReducedDynamics

#: The compiled and the Python evaluator do the same operations in the same
#: order (measured identical on 20,000 states); a difference beyond
#: rounding means they compute different things [-].
ROUNDING = 1e-12
#: Against the projection S^T M S of wip_pin.dynamics, a different computation [-]
#: (the tests of test_dynamics.py hold it to this too).
PROJECTION_AGREEMENT = 1e-10


def _nu(wip, v):
    return v[list(wip.reduced_dynamics._nu_index)]


def test_the_compiled_evaluator_is_built_and_used(wip):
    available, reason = compiled_status()
    if os.environ.get(FORCE_PYTHON_VARIABLE) == "1":
        assert not available and wip.reduced_dynamics.backend == "python"
        return
    assert available, f"the compiled evaluator is not available: {reason}"
    assert wip.reduced_dynamics.backend == "compiled", wip.reduced_dynamics.backend_reason
    assert "pinocchio" in wip.reduced_dynamics.backend_reason


def test_compiled_equals_the_python_evaluator(wip, rng):
    dynamics = wip.reduced_dynamics
    if dynamics.backend != "compiled":
        pytest.fail(f"not compiled: {dynamics.backend_reason}")
    for _ in range(300):
        q, v, tau = random_state(wip, rng)
        nu = _nu(wip, v)
        expected = dynamics.python_accelerations(q, nu, tau).copy()
        expected_velocity = dynamics.velocity.copy()
        dynamics.velocity[:] = np.nan
        got = dynamics.accelerations(q, nu, tau)
        assert got.shape == (3,) and np.all(np.isfinite(got))
        assert relative_difference(got, expected) < ROUNDING
        assert relative_difference(dynamics.velocity, expected_velocity) < ROUNDING  # it writes S nu too
        assert (
            relative_difference(got, wip_pin.compute_constrained_dynamics(wip, q, v, tau).nu_dot) < PROJECTION_AGREEMENT
        )


def test_compiled_takes_views_lists_and_refuses_wrong_sizes(default_wip, rng):
    dynamics = default_wip.reduced_dynamics
    q, v, tau = random_state(default_wip, rng)
    nu = _nu(default_wip, v)
    expected = dynamics.accelerations(q, nu, tau)
    state = np.concatenate([q, nu, tau])
    strided = np.repeat(nu, 2)[::2]
    assert np.array_equal(dynamics.accelerations(state[: q.shape[0]], state[q.shape[0] : -2], state[-2:]), expected)
    assert np.array_equal(dynamics.accelerations(q.tolist(), strided, list(tau)), expected)
    for args in ((q[:-1], nu, tau), (q, nu[:2], tau), (q, nu, np.zeros(3))):
        with pytest.raises(ValueError, match="expected"):
            dynamics.accelerations(*args)
    with pytest.raises(TypeError):
        dynamics.accelerations(q, nu)


def test_the_compiled_evaluator_keeps_its_model_alive(rng):
    accelerations = wip_pin.load_wip(wip_pin.WipParameters.default()).reduced_dynamics.accelerations
    import gc

    gc.collect()
    wip = wip_pin.load_wip(wip_pin.WipParameters.default())
    q, v, tau = random_state(wip, rng)
    nu = _nu(wip, v)
    assert (
        relative_difference(accelerations(q, nu, tau), wip.reduced_dynamics.python_accelerations(q, nu, tau)) < ROUNDING
    )


def test_a_compiled_evaluator_that_disagrees_is_not_used(default_wip, monkeypatch):
    import wip_pin.dynamics

    def wrong(*args):
        return lambda q, nu, tau: np.zeros(3)

    monkeypatch.setattr(wip_pin.dynamics, "bind_compiled", wrong)
    dynamics = ReducedDynamics(default_wip)
    assert dynamics.backend == "python" and "differs" in dynamics.backend_reason
    assert dynamics.accelerations is dynamics.python_accelerations


def test_the_python_evaluator_can_be_forced():
    code = (
        "import wip_pin\n"
        "d = wip_pin.load_wip(wip_pin.WipParameters.default()).reduced_dynamics\n"
        "print(d.backend, '|', d.backend_reason)\n"
        "print(d.accelerations is d.python_accelerations)\n"
    )
    env = {**os.environ, FORCE_PYTHON_VARIABLE: "1"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert out.splitlines() == [f"python | {FORCE_PYTHON_VARIABLE}=1", "True"]
