"""The rolling disc (one thin uniform disc on a free-flyer): nonlinear runs on the contact manifold.

Upright rolling at spin rate Omega is stable above the critical spin
sqrt(g / (3 r)) (lambda^2 = (4 g / r - 12 Omega^2) / 5, sympy's
test_linearize_rolling_disc_kane): a run above it stays up, one below falls.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from helpers.rolling_states import disc_state, leans

from wip_pin.engine.rolling import compute_contact_heights, load_rolling_model, simulate

DISC = Path(__file__).parent / "robots" / "rolling_disc.urdf"
#: Contact-height error on the manifold [m] and relative energy drift [-] over 10 s.
HEIGHT_ERROR = 1e-10
ENERGY_DRIFT = 1e-9
#: Initial lean of the runs [rad].
LEAN0 = 0.01


@pytest.fixture(scope="module")
def disc():
    return load_rolling_model(DISC)


def critical_spin(disc) -> float:
    return math.sqrt(disc.gravity / (3.0 * disc.wheels[0].radius))


def test_above_the_critical_spin_the_disc_stays_up_and_conserves_energy(disc):
    q0, v0 = disc_state(disc, LEAN0, 2.0 * critical_spin(disc))
    run = simulate(disc, q0, v0, duration=10.0, dt=0.05)
    lean = leans(disc, run)
    assert np.max(np.abs(lean)) < 5.0 * LEAN0
    drift = np.max(np.abs(run.energy - run.energy[0])) / abs(run.energy[0])
    assert drift <= ENERGY_DRIFT
    data = disc.model.createData()
    heights = [compute_contact_heights(disc.model, data, disc.wheels, q, disc.ground_height) for q in run.q]
    assert np.max(np.abs(heights)) <= HEIGHT_ERROR
    assert np.all(run.normal_forces > 0.0)


def test_below_the_critical_spin_the_disc_falls(disc):
    q0, v0 = disc_state(disc, LEAN0, 0.5 * critical_spin(disc))
    run = simulate(disc, q0, v0, duration=2.0, dt=0.05)
    lean = leans(disc, run)
    assert np.max(np.abs(lean)) > 20.0 * LEAN0


#: How close the reported lift-off time must be to the exact one [s]: the
#: integrator's event root finding locates it to ~1e-12 s; the message prints
#: six significant digits.
LIFT_OFF_TIME_TOLERANCE = 1e-5


def test_a_lift_off_between_output_times_stops_the_run_where_it_happens(disc):
    """An upward force on the disc at rest grows past its weight between two output times.

    The normal force is m g - F(t) exactly (the disc stays at rest until then),
    with F(t) = 2 m g t / T_lift: it crosses zero at t = T_lift / 2 = 0.25 s,
    between the outputs at 0.2 s and 0.3 s. The run must stop there, naming
    the wheel and that time, not at the next output time.
    """
    from wip_pin.engine.rolling.model import starting_configuration
    from wip_pin.exceptions import SimulationError

    mass = sum(inertia.mass for inertia in disc.model.inertias)
    lift_time = 0.5

    def lifting(t, q, v):
        rotation = pin.XYZQUATToSE3(q[:7]).rotation
        tau = np.zeros(disc.model.nv)
        tau[:3] = rotation.T @ np.array([0.0, 0.0, 2.0 * mass * disc.gravity * t / lift_time])
        return tau  # a force through the centre of mass, in the free-flyer's body frame

    q0 = starting_configuration(disc.model, disc.wheels)
    with pytest.raises(SimulationError, match="wheel 'disc' lifts off at t = ") as caught:
        simulate(disc, q0, np.zeros(disc.model.nv), duration=1.0, dt=0.1, torque=lifting)
    reported = float(str(caught.value).split("t = ")[1].split(" s")[0])
    assert reported == pytest.approx(lift_time / 2.0, abs=LIFT_OFF_TIME_TOLERANCE)
