"""The sampled states of the paper check, and their rescaling for the dimensional analysis.

Nothing here is Pinocchio or the paper: random states drawn reproducibly
(chunk by chunk), and the same states and robot expressed in other units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from wip_pin.robot.parameters import WipParameters

#: Range of the sampled pitch [rad] (the issue's (-1.2, 1.2)).
PITCH_RANGE = 1.2


@dataclass(frozen=True)
class StateSample:
    """N random states in SI units; every field scales with its own dimension.

    Attributes:
        x, y: Axle midpoint position [m] (N,).
        theta, alpha, phi_left, phi_right: Heading, pitch, wheel angles
            relative to the body [rad] (N,).
        nu: (alpha_dot [1/s], v [m/s], theta_dot [1/s]) in D (N, 3).
        v_free: A velocity not restricted to D, Pinocchio coordinates
            ([m/s, m/s, 1/s, 1/s, 1/s, 1/s]) (N, 6).
        w_free: A velocity of the paper's 5-D Case II space
            (alpha_dot [1/s], xi1 [m/s], xi2 [m/s], xi3 [1/s], xi4 [1/s]) (N, 5).
        tau: Motor torques (left, right) [N m] (N, 2).
        group: A group element per state for the invariance claims:
            (x_bar [m], y_bar [m], theta_bar [rad], phi_bar [rad]) (N, 4).
        units: The (mass, length, time) units these numbers are in, relative
            to SI (1, 1, 1 unless rescaled for the dimensional analysis).
    """

    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    alpha: np.ndarray
    phi_left: np.ndarray
    phi_right: np.ndarray
    nu: np.ndarray
    v_free: np.ndarray
    w_free: np.ndarray
    tau: np.ndarray
    group: np.ndarray
    units: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __len__(self) -> int:
        return int(self.alpha.shape[0])

    def subset(self, index) -> StateSample:
        """The states at ``index`` (a slice or index array)."""
        arrays = {k: getattr(self, k)[index] for k in self.__dataclass_fields__ if k != "units"}
        return StateSample(**arrays, units=self.units)


#: The fields of a :class:`StateSample` in the order they are drawn: (name,
#: columns, low, high). Each field takes n x columns consecutive draws of the
#: generator, row after row.
_DRAWS = (
    ("x", 0, -2.0, 2.0),
    ("y", 0, -2.0, 2.0),
    ("theta", 0, -math.pi, math.pi),
    ("alpha", 0, -PITCH_RANGE, PITCH_RANGE),
    ("phi_left", 0, -math.pi, math.pi),
    ("phi_right", 0, -math.pi, math.pi),
    ("nu", 3, -1.0, 1.0),
    ("v_free", 6, -1.0, 1.0),
    ("w_free", 5, -1.0, 1.0),
    ("tau", 2, -1.0, 1.0),
    ("group_position", 2, -2.0, 2.0),
    ("group_angle", 2, -math.pi, math.pi),
)


def sample_states(n: int, seed: int, start: int = 0, stop: int | None = None) -> StateSample:
    """States ``start`` to ``stop`` of the N random states of ``seed`` (all N by default).

    alpha in (-1.2, 1.2) rad, velocities and torques of order one. A slice
    drawn on its own holds exactly the rows of the whole sample (the PCG64
    generator jumps ahead to each field's first row, one 64-bit draw per
    number), so the check streams its states chunk by chunk in bounded memory
    and gives the same states, and verdicts, as one sample of N.
    """
    stop = n if stop is None else stop
    rows = stop - start
    values: dict[str, np.ndarray] = {}
    offset = 0
    for name, columns, low, high in _DRAWS:
        bits = np.random.PCG64(seed)
        bits.advance(offset + start * max(columns, 1))
        shape = (rows, columns) if columns else (rows,)
        values[name] = np.random.Generator(bits).uniform(low, high, shape)
        offset += n * max(columns, 1)
    return StateSample(
        x=values["x"],
        y=values["y"],
        theta=values["theta"],
        alpha=values["alpha"],
        phi_left=values["phi_left"],
        phi_right=values["phi_right"],
        nu=values["nu"],
        v_free=values["v_free"],
        w_free=values["w_free"],
        tau=values["tau"],
        group=np.column_stack([values["group_position"], values["group_angle"]]),
    )


#: Dimension (mass, length, time exponents) of each column of Pinocchio's v.
_V_DIMENSIONS = np.array([[0, 1, -1], [0, 1, -1], [0, 0, -1], [0, 0, -1], [0, 0, -1], [0, 0, -1]])
_W_DIMENSIONS = np.array([[0, 0, -1], [0, 1, -1], [0, 1, -1], [0, 0, -1], [0, 0, -1]])
_NU_DIMENSIONS = np.array([[0, 0, -1], [0, 1, -1], [0, 0, -1]])


def _factor(dims: np.ndarray, scales: tuple[float, float, float]) -> np.ndarray:
    return np.prod(np.array(scales) ** dims, axis=-1)


def rescale_sample(sample: StateSample, mass: float, length: float, time: float) -> StateSample:
    """The same states expressed for a robot rescaled by (mass, length, time) units."""
    scales = (mass, length, time)
    torque = mass * length**2 / time**2
    return replace(
        sample,
        x=sample.x * length,
        y=sample.y * length,
        nu=sample.nu * _factor(_NU_DIMENSIONS, scales),
        v_free=sample.v_free * _factor(_V_DIMENSIONS, scales),
        w_free=sample.w_free * _factor(_W_DIMENSIONS, scales),
        tau=sample.tau * torque,
        group=sample.group * np.array([length, length, 1.0, 1.0]),
        units=(sample.units[0] * mass, sample.units[1] * length, sample.units[2] * time),
    )


def rescale_parameters(params: WipParameters, mass: float, length: float, time: float) -> WipParameters:
    """A physically similar robot in other units (masses x mass, lengths x length, ...)."""
    inertia = mass * length**2
    return WipParameters(
        body_mass=params.body_mass * mass,
        com_distance=params.com_distance * length,
        body_inertia=(
            params.body_inertia[0] * inertia,
            params.body_inertia[1] * inertia,
            params.body_inertia[2] * inertia,
        ),
        wheel_mass=params.wheel_mass * mass,
        wheel_radius=params.wheel_radius * length,
        wheel_inertia_axial=params.wheel_inertia_axial * inertia,
        wheel_inertia_diametral=params.wheel_inertia_diametral * inertia,
        track_width=params.track_width * length,
        gravity=params.gravity * length / time**2,
    )
