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


def _skip_if_python_was_asked_for():
    """With WIP_PIN_PYTHON_KKT=1 the Python paths were asked for: the compiled ones are not there to test."""
    if os.environ.get(FORCE_PYTHON_VARIABLE) == "1":
        pytest.skip(f"{FORCE_PYTHON_VARIABLE}=1 asks for the Python evaluator")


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
    _skip_if_python_was_asked_for()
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
    _skip_if_python_was_asked_for()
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


# --- the compiled loops of the paper check's truth (truth_batch, energies_batch) ---------------

#: Stencil offsets of wip_pin.paper.truth.Truth (its weights' first entries) [steps].
_OFFSETS = (-2.0, -1.0, 1.0, 2.0)


def _truth_inputs(wip, rng, n):
    """Random (q (n, nq), v (n, nv), shifted (4, n, nq), frames) as Truth builds them, v not restricted to D."""
    from wip_pin.coordinates import Q_ALPHA
    from wip_pin.model import AXLE_FRAME
    from wip_pin.paper.truth import PITCH_STENCIL_STEP, configurations_from_paper

    q = np.stack([random_state(wip, rng)[0] for _ in range(n)])
    v = rng.uniform(-1.0, 1.0, (n, wip.model.nv))
    shifted = np.empty((4, n, q.shape[1]))
    for k, offset in enumerate(_OFFSETS):
        shifted[k] = q
        shifted[k][:, Q_ALPHA] += offset * PITCH_STENCIL_STEP
    # and the configurations of the check itself
    paper = configurations_from_paper(wip.layout, *rng.uniform(-1.2, 1.2, (6, n)), "relative")
    assert paper.shape == q.shape
    frames = (wip.wheel_frames.left, wip.wheel_frames.right, wip.model.getFrameId(AXLE_FRAME))
    return np.concatenate([q, paper]), np.concatenate([v, v]), np.concatenate([shifted, shifted], axis=1), frames


def _truth_outputs(n, nv=6):
    return (
        np.full((n, nv, nv), np.nan),
        np.full((n, nv), np.nan),
        np.full((n, nv), np.nan),
        np.full(n, np.nan),
        np.full((n, 2, 3), np.nan),
        np.full((n, 2, 3), np.nan),
        np.full((n, 3), np.nan),
        np.full((4, n, nv, nv), np.nan),
    )


def _batches():
    from wip_pin.compiled import truth_batches

    batches = truth_batches()
    if batches is None:
        pytest.fail(f"no compiled truth loops: {compiled_status()[1]}")
    return batches


def test_truth_batch_equals_the_python_loop_to_the_bit(wip, rng):
    from wip_pin.paper.truth import python_truth_loop

    _skip_if_python_was_asked_for()
    truth_batch, _ = _batches()
    q, v, shifted, frames = _truth_inputs(wip, rng, 150)
    n = q.shape[0]
    expected, got = _truth_outputs(n), _truth_outputs(n)
    python_truth_loop(wip.model, wip.data, q, v, shifted, frames, expected)
    truth_batch(wip.model, wip.data, q, v, shifted, *frames, *got)
    for e, g in zip(expected, got, strict=True):
        assert np.all(np.isfinite(g)) and np.array_equal(g, e)
    M = got[0]
    assert np.array_equal(M, np.swapaxes(M, 1, 2))  # the lower triangle filled, as pin.crba's binding does


def test_energies_batch_equals_the_python_loop_to_the_bit(wip, rng):
    from wip_pin.paper.truth import python_energies_loop

    _skip_if_python_was_asked_for()
    _, energies_batch = _batches()
    q, v, _, _ = _truth_inputs(wip, rng, 150)
    n = q.shape[0]
    expected = (np.full(n, np.nan), np.full(n, np.nan))
    got = (np.full(n, np.nan), np.full(n, np.nan))
    python_energies_loop(wip.model, wip.data, q, v, expected)
    energies_batch(wip.model, wip.data, q, v, *got)
    for e, g in zip(expected, got, strict=True):
        assert np.all(np.isfinite(g)) and np.array_equal(g, e)


def test_truth_uses_the_compiled_loops_with_the_python_results(wip, monkeypatch):
    import wip_pin.paper.truth as truth_module
    from wip_pin.paper.truth import Truth, sample_states

    sample = sample_states(64, seed=11)
    truth = Truth(wip, sample)
    moved = truth.q.copy()
    moved[:, 0] += 0.5
    energies = truth.energies_at("moved", moved, truth.v)
    if os.environ.get(FORCE_PYTHON_VARIABLE) == "1":
        assert truth.backend == "python" and truth.backend_reason == f"{FORCE_PYTHON_VARIABLE}=1"
    else:
        assert truth.backend == "compiled", truth.backend_reason
    monkeypatch.setattr(truth_module, "truth_batches", lambda: None)
    python = Truth(wip, sample)
    assert python.backend == "python"
    for name in ("M", "h", "gravity_torque", "potential", "wheel_centers", "wheel_center_velocities", "axle_velocity"):
        assert np.array_equal(getattr(truth, name), getattr(python, name)), name
    assert np.array_equal(truth.dM, python.dM) and truth.potential_upright == python.potential_upright
    python_energies = python.energies_at("moved", moved, python.v)
    assert all(np.array_equal(a, b) for a, b in zip(energies, python_energies, strict=True))


def test_a_compiled_truth_loop_that_disagrees_is_not_used(default_wip, monkeypatch):
    import wip_pin.paper.truth as truth_module
    from wip_pin.paper.truth import Truth, sample_states

    def zeros(*args):
        for out in args[8:]:
            out[...] = 0.0

    def zero_energies(model, data, q, v, kinetic, potential):
        kinetic[:] = potential[:] = 0.0

    sample = sample_states(16, seed=12)
    monkeypatch.setattr(truth_module, "truth_batches", lambda: None)
    python = Truth(default_wip, sample)
    python_energies = python.energies_at("same", python.q, python.v)
    monkeypatch.setattr(truth_module, "truth_batches", lambda: (zeros, zero_energies))
    truth = Truth(default_wip, sample)
    assert truth.backend == "python" and "differs" in truth.backend_reason
    assert np.array_equal(truth.M, python.M) and np.array_equal(truth.axle_velocity, python.axle_velocity)
    energies = truth.energies_at("same", truth.q, truth.v)
    assert all(np.array_equal(a, b) for a, b in zip(energies, python_energies, strict=True))


def test_the_compiled_truth_loops_refuse_bad_arrays(default_wip, rng):
    _skip_if_python_was_asked_for()
    truth_batch, energies_batch = _batches()
    model, data = default_wip.model, default_wip.data
    q, v, shifted, frames = _truth_inputs(default_wip, rng, 4)
    n = q.shape[0]
    outputs = _truth_outputs(n)
    truth_batch(model, data, q, v, shifted, *frames, *outputs)  # the good call

    def replaced(sequence, index, value):
        return tuple(value if i == index else x for i, x in enumerate(sequence))

    inputs = (q, v, shifted)
    bad_inputs = [
        (0, q[:-1]),
        (0, q[:, :-1]),
        (0, q.astype(np.float32)),
        (0, np.asfortranarray(q)),
        (0, q.tolist()),
        (0, q[0]),
        (1, v[:-1]),
        (1, v[:, ::2]),
        (2, shifted[:3]),
        (2, shifted[:, :-1]),
    ]
    for index, value in bad_inputs:
        with pytest.raises(ValueError):
            truth_batch(model, data, *replaced(inputs, index, value), *frames, *outputs)
    for index, out in enumerate(outputs):
        read_only = out.copy()
        read_only.flags.writeable = False
        for value in (out[:-1], out.astype(np.float32), read_only, out[..., ::-1], np.zeros(3)):
            with pytest.raises(ValueError):
                truth_batch(model, data, q, v, shifted, *frames, *replaced(outputs, index, value))
    for index in range(3):
        for frame in (-1, model.nframes, 10**30):
            with pytest.raises((ValueError, OverflowError)):
                truth_batch(model, data, q, v, shifted, *replaced(frames, index, frame), *outputs)
    with pytest.raises(TypeError):
        truth_batch(model, data, q, v, shifted, *frames, *outputs[:-1])
    with pytest.raises(TypeError):
        truth_batch(data, model, q, v, shifted, *frames, *outputs)
    other = wip_pin.load_wip(wip_pin.WipParameters.default())
    import pinocchio as pin

    extra = pin.Frame(other.model.frames[1])
    extra.name = "extra"
    other.model.addFrame(extra)  # data is now that of a model with one frame fewer
    assert other.model.nframes == model.nframes + 1
    with pytest.raises(ValueError, match="consistent"):
        truth_batch(other.model, data, q, v, shifted, *frames, *outputs)
    kinetic, potential = np.zeros(n), np.zeros(n)
    energies_batch(model, data, q, v, kinetic, potential)
    for args in (
        (q[:-1], v, kinetic, potential),
        (q, v[:, :-1], kinetic, potential),
        (q, v, kinetic[:-1], potential),
        (q, v, kinetic, potential.reshape(n, 1)),
        (q, v, kinetic.astype(np.float32), potential),
        (q, v, kinetic, potential[::-1]),
    ):
        with pytest.raises(ValueError):
            energies_batch(model, data, *args)
    with pytest.raises(TypeError):
        energies_batch(model, data, q, v, kinetic)


def test_the_python_paths_can_be_forced():
    """WIP_PIN_PYTHON_KKT=1 (read at import): the Python evaluator and the Python truth loops, saying why."""
    code = (
        "import wip_pin\n"
        "from wip_pin.compiled import truth_batches\n"
        "from wip_pin.paper.truth import Truth, sample_states\n"
        "wip = wip_pin.load_wip(wip_pin.WipParameters.default())\n"
        "d = wip.reduced_dynamics\n"
        "print(d.backend, '|', d.backend_reason)\n"
        "print(d.accelerations is d.python_accelerations)\n"
        "t = Truth(wip, sample_states(8, seed=1))\n"
        "print(t.backend, '|', t.backend_reason)\n"
        "print(truth_batches() is None)\n"
    )
    env = {**os.environ, FORCE_PYTHON_VARIABLE: "1"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert out.splitlines() == [f"python | {FORCE_PYTHON_VARIABLE}=1", "True"] * 2
