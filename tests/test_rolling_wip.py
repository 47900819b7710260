"""The WIP as one instance of the general rolling engine.

The engine loads each WIP's Pinocchio model (planar + pitch root) with its
two wheels found from the URDF's cylinders, selects its rows by rank (the
axle heights are zero rows on this root, the lateral rows coincide) and
solves the projection on its own SVD basis of D; wip_pin.engine.dynamics
solves the WIP's own basis with S_dot nu. The two must agree.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.robots import ROBOTS, random_state

import wip_pin
from wip_pin.engine.constraints import compute_constraint_matrix
from wip_pin.engine.dynamics import compute_constrained_dynamics
from wip_pin.engine.rolling import constraint_matrix_and_bias, forward_dynamics, load_rolling_model
from wip_pin.robot.parameters import box_inertia

#: General against WIP-specific accelerations, relative to the largest [-]:
#: two projections of one well-conditioned 6-DoF system (~1e-15).
WIP_AGREEMENT = 1e-12
#: Random states per robot (the number the rolling engine's acceptance names).
STATES = 10_000


def small_light_parameters() -> wip_pin.WipParameters:
    """A toy-scale WIP: 0.3 kg body 4 cm above 2 cm wheels, heavy wheels for its size."""
    return wip_pin.WipParameters(
        body_mass=0.3,
        com_distance=0.04,
        body_inertia=box_inertia(0.3, 0.05, 0.08, 0.1),
        wheel_mass=0.05,
        wheel_radius=0.02,
        wheel_inertia_axial=1e-5,
        wheel_inertia_diametral=6e-6,
        track_width=0.09,
        gravity=9.81,
    )


THREE_ROBOTS = {**ROBOTS, "small_light": small_light_parameters}


def as_rolling_model(wip):
    return load_rolling_model(
        wip.model, wheels=[wip.structure.left.joint, wip.structure.right.joint], geometry=wip.urdf
    )


@pytest.mark.parametrize("name", sorted(THREE_ROBOTS))
def test_the_wip_rows_are_selected_by_rank(name):
    wip = wip_pin.load_wip(THREE_ROBOTS[name]())
    rm = as_rolling_model(wip)
    assert rm.rank == 3 and rm.dimension_of_D == 3
    reasons = dict(rm.rows.dropped)
    left, right = wip.structure.left.link, wip.structure.right.link
    assert reasons[f"{left} height"].startswith("zero")
    assert reasons[f"{right} height"].startswith("zero")
    assert reasons[f"{right} lateral"].startswith(f"dependent on {left} lateral")
    rng = np.random.default_rng(5)
    data = rm.create_data()
    for _ in range(20):
        q, v, _ = random_state(wip, rng)
        A, b = constraint_matrix_and_bias(rm, data, q, v)
        wip_rows = compute_constraint_matrix(wip, q)
        # same rows, in the engine's order (left longitudinal, left lateral, right longitudinal)
        assert np.max(np.abs(A - wip_rows[[0, 2, 1]])) < 1e-14
        assert np.max(np.abs(b - wip_pin.compute_constraint_drift(wip, q, v)[[0, 2, 1]])) < 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(THREE_ROBOTS))
def test_general_reduced_dynamics_equal_the_wip_dynamics(name):
    wip = wip_pin.load_wip(THREE_ROBOTS[name]())
    rm = as_rolling_model(wip)
    data = rm.create_data()
    B = wip.actuation_matrix()
    rng = np.random.default_rng(2026)
    body_basis = wip.reduced_dynamics.S  # constant on the WIP (ReducedDynamics checks it)
    worst = 0.0
    for _ in range(STATES):
        q, v, tau = random_state(wip, rng, body_basis=body_basis)
        expected = compute_constrained_dynamics(wip, q, v, tau).a
        ours = forward_dynamics(rm, data, q, v, B @ tau)
        assert np.all(np.isfinite(ours))
        worst = max(worst, float(np.max(np.abs(ours - expected)) / np.max(np.abs(expected))))
    assert worst <= WIP_AGREEMENT
