r"""Linearization about upright straight running: Meijaard's canonical form, eigenvalues, critical speeds.

The canonical form of Meijaard et al. 2007, with q = (roll phi, steer delta):

    M q_dd + v C1 q_d + (g K0 + v^2 K2) q = f,

f = (T_phi, T_delta) the roll and steer torques. The matrices come from the
rolling engine's nonlinear reduced dynamics of the URDF (no bicycle equation
is written here), evaluated in Moore's coordinates at upright states with the
rear wheel turning at -v / r_R:

* M^{-1}: the accelerations are affine in the torques, so the response to a
  unit torque minus the response to none is exact up to rounding.
* The Jacobian of (u4_dot, u7_dot) with respect to (phi, delta, phi_dot,
  delta_dot): the rate columns are exact central differences (quadratic
  dependence); for the angle columns, by mirror symmetry (the bicycle is
  symmetric about its x-z plane) the lateral accelerations are odd in the
  lateral state, so central differences have only even error terms,
  removed by Richardson extrapolation over :data:`RICHARDSON_STEPS`.
* The dependence on v and g is polynomial: the Jacobian at v = 0 gives
  g K0; at v = :data:`EXTRACTION_SPEED` it gives g K0 + v^2 K2 and v C1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from wip_pin.bicycle.model import WhippleModel
from wip_pin.exceptions import StateError

#: Angle steps [rad] of the Richardson table, each half the last: five
#: levels remove the error terms in h^2 ... h^8, so the largest step can be
#: large (truncation ~h^10 / 10!) and the smallest stays far above rounding
#: (1e-16 / h). Against the benchmark's 14 digits this gives ~1e-14 relative,
#: where steps ten times smaller give ~1e-13.
RICHARDSON_STEPS = (0.2, 0.1, 0.05, 0.025, 0.0125)

#: Step of the exact rate columns [rad/s]: of the order of the rates, so that rounding stays at the terms' scale.
RATE_STEP = 1.0

#: Speed [m/s] at which K2 and C1 are read: of the order of the benchmark's
#: speeds, so that v^2 K2 and g K0 have similar size.
EXTRACTION_SPEED = 5.0

#: Speed grid step [m/s] of the sign scan that brackets the critical speeds.
SCAN_STEP = 0.05

#: Tolerance [m/s] of Brent's method on the critical speeds: at the float
#: resolution of speeds of a few m/s.
SPEED_XTOL = 1e-15


@dataclass(frozen=True)
class CanonicalMatrices:
    """Meijaard's M, C1, K0, K2 (2 x 2 each, q = (roll, steer)).

    Attributes:
        M: Mass matrix [kg m^2].
        C1: Speed-proportional damping-like matrix [kg m].
        K0: Gravity-proportional stiffness [kg m].
        K2: Speed-squared-proportional stiffness [kg].
        g: Gravity the matrices go with [m/s^2].
    """

    M: np.ndarray
    C1: np.ndarray
    K0: np.ndarray
    K2: np.ndarray
    g: float

    def state_matrix(self, speed: float) -> np.ndarray:
        """A (4 x 4) of x_dot = A x, x = (phi, delta, phi_dot, delta_dot), at ``speed`` [m/s]."""
        minv = np.linalg.inv(self.M)
        lower = np.hstack([-minv @ (self.g * self.K0 + speed**2 * self.K2), -minv @ (speed * self.C1)])
        return np.vstack([np.hstack([np.zeros((2, 2)), np.eye(2)]), lower])

    def eigenvalues(self, speed: float) -> np.ndarray:
        """The four eigenvalues [1/s] at ``speed`` [m/s], sorted by real part then imaginary part."""
        values = np.linalg.eigvals(self.state_matrix(speed))
        return values[np.lexsort((values.imag, values.real))]


def _lateral_accelerations(bike: WhippleModel, data, speed: float, state: np.ndarray, torques=(0.0, 0.0)):
    roll, steer, roll_rate, steer_rate = (float(x) for x in state)
    pitch = bike.solve_pitch(data, 0.0, roll, steer)
    moore_q = np.array([0.0, 0.0, 0.0, roll, pitch, 0.0, steer, 0.0])
    independent = np.array([roll_rate, -speed / bike.params.r_R, steer_rate])
    moore_u = bike.dependent_rates(data, moore_q, independent)
    u_dot = bike.moore_accelerations(data, moore_q, moore_u, steer_torque=torques[1], roll_torque=torques[0])
    return u_dot[[3, 6]]


def lateral_jacobian(bike: WhippleModel, speed: float, steps: tuple[float, ...] = RICHARDSON_STEPS) -> np.ndarray:
    """d(phi_dd, delta_dd) / d(phi, delta, phi_dot, delta_dot) (2 x 4) at upright running at ``speed`` [m/s].

    The rate columns are exact: at a fixed configuration the dependent rates
    are linear in the independent ones and the accelerations quadratic in
    the rates, so a central difference of any step (:data:`RATE_STEP`) has
    no truncation error. The angle columns are Richardson-extrapolated
    central differences over ``steps``.
    """
    data = bike.create_data()
    columns = []
    for j in range(4):
        estimates = []
        for h in (RATE_STEP,) if j >= 2 else steps:
            step = np.zeros(4)
            step[j] = h
            plus = _lateral_accelerations(bike, data, speed, step)
            minus = _lateral_accelerations(bike, data, speed, -step)
            estimates.append((plus - minus) / (2.0 * h))
        # Richardson: each level removes the next even power of h (steps halve).
        table = [np.array(e) for e in estimates]
        power = 2
        while len(table) > 1:
            factor = 2.0**power
            table = [(factor * table[k + 1] - table[k]) / (factor - 1.0) for k in range(len(table) - 1)]
            power += 2
        columns.append(table[0])
    return np.column_stack(columns)


def inverse_mass_matrix(bike: WhippleModel) -> np.ndarray:
    """M^{-1} (2 x 2): the accelerations' response to unit roll and steer torques at upright, standing still."""
    data = bike.create_data()
    zero = np.zeros(4)
    base = _lateral_accelerations(bike, data, 0.0, zero)
    return np.column_stack(
        [_lateral_accelerations(bike, data, 0.0, zero, torques) - base for torques in ((1.0, 0.0), (0.0, 1.0))]
    )


def compute_canonical_matrices(bike: WhippleModel) -> CanonicalMatrices:
    """Meijaard's M, C1, K0, K2 of the bicycle, from the engine's dynamics (see the module docstring)."""
    g = bike.params.g
    M = np.linalg.inv(inverse_mass_matrix(bike))
    still = -M @ lateral_jacobian(bike, 0.0)
    moving = -M @ lateral_jacobian(bike, EXTRACTION_SPEED)
    K0 = still[:, :2] / g
    K2 = (moving[:, :2] - g * K0) / EXTRACTION_SPEED**2
    C1 = moving[:, 2:] / EXTRACTION_SPEED
    return CanonicalMatrices(M=M, C1=C1, K0=K0, K2=K2, g=g)


def _max_real_part(matrices: CanonicalMatrices, speed: float) -> float:
    return float(np.max(matrices.eigenvalues(speed).real))


@dataclass(frozen=True)
class CriticalSpeeds:
    """Speeds where the upright bicycle's stability changes [m/s].

    Attributes:
        weave: Where the oscillating weave pair's real part turns negative (None if not in range).
        capsize: Where the real capsize eigenvalue turns positive (None if not in range).
        changes: Every (speed, "stable" | "unstable", mode) sign change of the largest real part found.
    """

    weave: float | None
    capsize: float | None
    changes: tuple[tuple[float, str, str], ...]

    @property
    def self_stable(self) -> tuple[float, float] | None:
        """The self-stable speed band (weave, capsize) when both exist and weave < capsize."""
        if self.weave is not None and self.capsize is not None and self.weave < self.capsize:
            return (self.weave, self.capsize)
        return None


def compute_critical_speeds(
    matrices: CanonicalMatrices, low: float = 0.0, high: float = 10.0, step: float = SCAN_STEP
) -> CriticalSpeeds:
    """Weave and capsize speeds: Brent's method on the largest real part of the eigenvalues.

    A sign scan over [low, high] brackets each change; at a change the mode
    is "weave" when the eigenvalue with the largest real part is complex
    (an oscillating pair crosses the imaginary axis) and "capsize" when it is
    real.

    Raises:
        StateError: On a non-finite or empty speed range.
    """
    if not (np.isfinite(low) and np.isfinite(high) and np.isfinite(step) and high > low and step > 0.0):
        raise StateError("speeds", (low, high, step), "finite speeds low < high and a step > 0 [m/s]")
    grid = np.append(np.arange(low, high, step), high)
    values = [_max_real_part(matrices, v) for v in grid]
    changes = []
    weave = capsize = None
    for k in range(len(grid) - 1):
        if values[k] == 0.0 or values[k] * values[k + 1] < 0.0:
            speed = brentq(
                lambda v: _max_real_part(matrices, v),
                grid[k],
                grid[k + 1],
                xtol=SPEED_XTOL,
                rtol=4.0 * np.finfo(float).eps,
            )
            eig = matrices.eigenvalues(speed)
            top = eig[np.argmax(eig.real)]
            mode = "weave" if abs(top.imag) > 0.0 else "capsize"
            changes.append((float(speed), "stable" if values[k] > 0.0 else "unstable", mode))
            if mode == "weave" and weave is None and values[k] > 0.0:
                weave = float(speed)
            if mode == "capsize" and capsize is None and values[k] < 0.0:
                capsize = float(speed)
    return CriticalSpeeds(weave, capsize, tuple(changes))


def _matrices(source: WhippleModel | CanonicalMatrices) -> CanonicalMatrices:
    return source if isinstance(source, CanonicalMatrices) else compute_canonical_matrices(source)


def eigenvalues(source: WhippleModel | CanonicalMatrices, speed: float) -> np.ndarray:
    """The upright bicycle's four eigenvalues [1/s] at ``speed`` [m/s] (pass matrices to sweep speeds)."""
    if not np.isfinite(speed):
        raise StateError("speed", speed, "a finite speed [m/s]")
    return _matrices(source).eigenvalues(float(speed))


def critical_speeds(source: WhippleModel | CanonicalMatrices, low: float = 0.0, high: float = 10.0) -> CriticalSpeeds:
    """Weave and capsize speeds [m/s] in [low, high] (see :func:`compute_critical_speeds`)."""
    return compute_critical_speeds(_matrices(source), low, high)


def _pair_discriminant(matrices: CanonicalMatrices, speed: float) -> float:
    """(l3 - l4)^2 of the two eigenvalues with the largest real parts: > 0 real pair, < 0 complex pair.

    A symmetric function of the pair, so it is smooth through the double
    root even where the eigenvalues themselves are only sqrt(eps)-accurate.
    """
    values = matrices.eigenvalues(speed)
    top = values[np.argsort(values.real)[-2:]]
    return float(((top[0] - top[1]) ** 2).real)


def compute_double_root_speed(matrices: CanonicalMatrices, low: float = 0.0, high: float = 2.0) -> float | None:
    """Speed [m/s] where the two largest real eigenvalues meet and become the weave pair (Meijaard's v_d).

    Brent's method on the pair's discriminant (see :func:`_pair_discriminant`); None when it does not change
    sign in [low, high].
    """
    grid = np.linspace(low, high, int(round((high - low) / SCAN_STEP)) + 1)
    values = [_pair_discriminant(matrices, float(v)) for v in grid]
    for k in range(len(grid) - 1):
        if values[k] > 0.0 >= values[k + 1]:
            f = lambda v: _pair_discriminant(matrices, v)  # noqa: E731
            return float(brentq(f, grid[k], grid[k + 1], xtol=SPEED_XTOL, rtol=4.0 * np.finfo(float).eps))
    return None
