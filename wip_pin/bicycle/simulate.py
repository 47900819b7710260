"""Uncontrolled nonlinear runs of the Whipple bicycle, reported in Moore's coordinates.

The integration is the rolling engine's (:func:`wip_pin.engine.rolling.simulate`:
adaptive DOP853 on Pinocchio's (q, v), projected back onto the contact
manifold after every output interval); this module starts it from a Moore
state and reads the run back in Moore's coordinates, with the invariants a
run must keep: energy, contact heights and contact-point speeds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wip_pin.atomic import atomic_output
from wip_pin.bicycle.model import WhippleModel
from wip_pin.engine.rolling import (
    compute_contact_heights,
    compute_contact_rows,
    simulate,
)
from wip_pin.exceptions import StateError

#: Output (and projection) interval of a run [s].
DEFAULT_DT = 0.01


@dataclass(frozen=True)
class BicycleRun:
    """A simulated bicycle motion.

    Attributes:
        t: Times (k,) [s].
        moore_q: Moore's q1..q8 (k x 8) [m, rad]; yaw and wheel angles unwrapped (continuous).
        moore_u: Moore's u1..u8 (k x 8) [m/s, rad/s].
        q: Pinocchio configurations (k x nq) of the URDF.
        v: Pinocchio velocities (k x nv).
        energy: Kinetic plus potential energy (k,) [J].
        contact_heights: Height of each wheel's contact point (k x 2) [m], rear then front.
        contact_speeds: Largest speed of a wheel's material contact point (k,) [m/s].
        normal_forces: Normal ground force on each wheel (k x 2) [N], rear then front.
        speed: Initial forward speed [m/s].
        urdf: The bicycle's URDF text (for replay).
    """

    t: np.ndarray
    moore_q: np.ndarray
    moore_u: np.ndarray
    q: np.ndarray
    v: np.ndarray
    energy: np.ndarray
    contact_heights: np.ndarray
    contact_speeds: np.ndarray
    normal_forces: np.ndarray
    speed: float
    urdf: str

    @property
    def roll(self) -> np.ndarray:
        """Roll angle q4 (k,) [rad]."""
        return self.moore_q[:, 3]

    @property
    def steer(self) -> np.ndarray:
        """Steer angle q7 (k,) [rad]."""
        return self.moore_q[:, 6]

    @property
    def energy_drift(self) -> float:
        """Max |E - E0| / |E0| over the run [-]."""
        return float(np.max(np.abs(self.energy - self.energy[0])) / abs(self.energy[0]))

    def save(self, path: str | Path) -> None:
        """Write the run as a NumPy ``.npz`` archive, atomically."""
        with atomic_output(path) as stream:
            np.savez(
                stream,
                kind=np.array("whipple_bicycle"),
                urdf=np.array(self.urdf),
                root=np.array("free-flyer"),
                t=self.t,
                moore_q=self.moore_q,
                moore_u=self.moore_u,
                q=self.q,
                v=self.v,
                energy=self.energy,
                contact_heights=self.contact_heights,
                contact_speeds=self.contact_speeds,
                normal_forces=self.normal_forces,
                speed=np.array(self.speed),
            )


def _wheel_order(bike: WhippleModel) -> list[int]:
    joints = [w.joint for w in bike.rolling.wheels]
    return [joints.index("rear_wheel_joint"), joints.index("front_wheel_joint")]


def simulate_whipple(
    bike: WhippleModel,
    speed: float,
    roll_rate0: float = 0.5,
    duration: float = 10.0,
    dt: float = DEFAULT_DT,
    roll0: float = 0.0,
    steer0: float = 0.0,
    steer_rate0: float = 0.0,
) -> BicycleRun:
    """An uncontrolled run from upright straight running at ``speed`` after a roll-rate kick.

    Args:
        bike: The bicycle.
        speed: Forward speed v [m/s] (rear wheel rate u6 = -v / r_R).
        roll_rate0: Initial roll rate u4 [rad/s].
        duration: Length of the run [s].
        dt: Output (and projection) interval [s].
        roll0: Initial roll q4 [rad].
        steer0: Initial steer q7 [rad].
        steer_rate0: Initial steer rate u7 [rad/s].

    Raises:
        StateError: A non-finite input or a non-positive time.
        SimulationError: The integrator fails or a wheel lifts off.
    """
    for name, value in (("speed", speed), ("roll_rate0", roll_rate0), ("roll0", roll0), ("steer0", steer0)):
        if not math.isfinite(value):
            raise StateError(name, value, "a finite number")
    moore_q, moore_u, _ = bike.moore_state(0.0, roll0, steer0, roll_rate0, -speed / bike.params.r_R, steer_rate0)
    return simulate_from_moore(bike, moore_q, moore_u, duration, dt)


def simulate_from_moore(
    bike: WhippleModel, moore_q: np.ndarray, moore_u: np.ndarray, duration: float = 10.0, dt: float = DEFAULT_DT
) -> BicycleRun:
    """An uncontrolled run from a state in Moore's coordinates (for instance one of :meth:`WhippleModel.moore_state`).

    Args:
        bike: The bicycle.
        moore_q: Moore's q1..q8 (the pitch q5 on the contact manifold; it is projected there first).
        moore_u: Moore's u1..u8 (projected onto the rolling constraints first).
        duration: Length of the run [s].
        dt: Output (and projection) interval [s].

    Raises:
        StateError: Non-finite or wrongly sized states, non-positive times.
        SimulationError: The integrator fails or a wheel lifts off.
    """
    moore_q, moore_u = np.asarray(moore_q, dtype=float), np.asarray(moore_u, dtype=float)
    for name, value in (("moore_q", moore_q), ("moore_u", moore_u)):
        if value.shape != (8,) or not np.all(np.isfinite(value)):
            raise StateError(name, value.tolist(), "eight finite numbers in Moore's order")
    speed = -float(moore_u[5]) * bike.params.r_R
    q0 = bike.layout.configuration(moore_q)
    v0 = bike.layout.velocity(moore_q, moore_u)
    run = simulate(bike.rolling, q0, v0, duration, dt)
    data = bike.create_data()
    model, wheels = bike.rolling.model, bike.rolling.wheels
    order = _wheel_order(bike)
    heights, speeds = [], []
    for q, v in zip(run.q, run.v, strict=True):
        heights.append(compute_contact_heights(model, data.data, wheels, q, bike.rolling.ground_height)[order])
        rows = compute_contact_rows(model, data.data, wheels, q)
        speeds.append(float(np.max(np.abs(rows @ v))))  # height rate, longitudinal, lateral
    moore_qs = np.array([bike.layout.coordinates(q) for q in run.q])
    for column in (2, 5, 7):  # yaw and the wheel angles turn without bound
        moore_qs[:, column] = np.unwrap(moore_qs[:, column])
    moore_us = np.array([bike.layout.rates(q, v) for q, v in zip(run.q, run.v, strict=True)])
    return BicycleRun(
        t=run.t,
        moore_q=moore_qs,
        moore_u=moore_us,
        q=run.q,
        v=run.v,
        energy=run.energy,
        contact_heights=np.array(heights),
        contact_speeds=np.array(speeds),
        normal_forces=run.normal_forces[:, order],
        speed=float(speed),
        urdf=bike.urdf,
    )
