r"""Controllers for the WIP: keep alpha = 0 while tracking a forward speed and a yaw rate.

The paper's closing goal, "preserving a vertically upright position (alpha
= 0) and a constant forward momentum p1 and yaw momentum p2", is met here by
a linear-quadratic regulator on the reduced model linearised at upright:

* state x = (alpha, alpha_dot, v, theta_dot) [rad, rad/s, m/s, rad/s] and
  input u = (tau_left, tau_right) [N m];
* A, B by central finite differences of the Pinocchio reduced dynamics
  (:attr:`WipModel.reduced_dynamics`) at alpha = 0, tau = 0;
* weights by Bryson's rule (the largest acceptable excursion of each state
  and of the torque, :class:`LqrWeights`), gains K from the continuous
  algebraic Riccati equation (``scipy.linalg.solve_continuous_are``);
* control law tau = sat(-K (x - x_ref)) with x_ref = (0, 0, v_ref(t),
  theta_dot_ref(t)) and each motor clipped to its torque limit.

No integral action is needed for zero steady-state error: for any constant
(v, theta_dot), alpha = 0 with zero torque is an equilibrium of the rolling
WIP (no friction, and the pitch equation has no v theta_dot or theta_dot^2
term at alpha = 0), so a closed-loop equilibrium has tau = -K (x - x_ref) =
0 with alpha = 0, which forces v = v_ref and theta_dot = theta_dot_ref
whenever the (v, theta_dot) block of K is invertible. That holds whatever
the errors in the controller's model, which only change K.

A controller is any object with a ``name``, ``torque(t, alpha, alpha_dot,
v, theta_dot)`` on floats and ``describe()`` (see :class:`Controller`). It is evaluated in continuous time
at every integrator stage (state feedback with no sampling or delay).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pinocchio as pin

from wip_pin.engine.coordinates import V_PITCH
from wip_pin.engine.model import WipModel
from wip_pin.exceptions import StateError

#: Tilt at which a robot's torque limit is defined [rad]: both motors at
#: their limit together just balance gravity on the body held still at this
#: tilt (each motor gives half). 0.5 rad makes the default desktop robot's
#: limit 0.71 N m per motor (a hobby geared DC motor) and the Segway-scale
#: robot's 58 N m (a hub motor), and leaves a margin of 1.6 over the gravity
#: torque at the 0.3 rad of the recovery scenario.
TORQUE_LIMIT_HOLD_TILT = 0.5

#: Central finite-difference step of the linearisation, in each state
#: [rad, rad/s, m/s, rad/s] and torque [N m] coordinate: truncation error ~
#: step^2 |f'''| ~ 1e-8, rounding ~ 1e-16 |f| / step ~ 1e-9, relative.
LINEARISATION_STEP = 1e-5

#: Names of the LQR state, in order.
LQR_STATE = ("alpha", "alpha_dot", "forward_velocity", "yaw_rate")
#: Names of the inputs, in order.
LQR_INPUT = ("tau_left", "tau_right")


class Controller(Protocol):
    """What the simulator needs of a controller: one torque law on Python floats.

    The law is written once, as :meth:`torque`: the simulator calls it at
    every integrator stage and again at every sample of the trajectory, so
    the stored torques are the ones the run was integrated with.
    """

    name: str

    def torque(
        self, t: float, alpha: float, alpha_dot: float, forward_velocity: float, yaw_rate: float
    ) -> tuple[float, float]:
        """Motor torques (tau_left, tau_right) [N m].

        Args:
            t: Time [s].
            alpha: Pitch [rad].
            alpha_dot: Pitch rate [rad/s].
            forward_velocity: v [m/s].
            yaw_rate: theta_dot [rad/s].
        """
        ...

    def describe(self) -> dict[str, Any]:
        """JSON-serialisable facts for the trajectory's metadata."""
        ...


class ZeroTorque:
    """No control: both motors give zero torque (``--controller none``)."""

    name = "none"

    def torque(
        self, t: float, alpha: float, alpha_dot: float, forward_velocity: float, yaw_rate: float
    ) -> tuple[float, float]:
        """(0.0, 0.0) [N m]."""
        return (0.0, 0.0)

    def describe(self) -> dict[str, Any]:
        """Metadata: the controller's name."""
        return {"name": self.name}


def sample_torques(controller: Controller, times: np.ndarray, alpha: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """The controller's torques at every sample (N, 2) [N m]: its law, sample by sample.

    Args:
        controller: The torque law.
        times: (N,) sample times [s].
        alpha: (N,) pitch [rad].
        nu: (N, 3) reduced velocities (alpha_dot, v, theta_dot).
    """
    torque = controller.torque
    rows = [
        torque(t, a, *row)
        for t, a, row in zip(
            np.asarray(times).tolist(), np.asarray(alpha).tolist(), np.asarray(nu).tolist(), strict=True
        )
    ]
    return np.array(rows, dtype=float).reshape(len(rows), 2)


@dataclass(frozen=True)
class SpeedProfile:
    """A reference forward speed and yaw rate, piecewise linear in time, held after the last knot.

    Attributes:
        times: Knot times [s], strictly increasing, starting at 0.
        forward_velocity: v_ref at each knot [m/s].
        yaw_rate: theta_dot_ref at each knot [rad/s].
    """

    times: tuple[float, ...]
    forward_velocity: tuple[float, ...]
    yaw_rate: tuple[float, ...]

    def __post_init__(self) -> None:
        n = len(self.times)
        if n == 0 or len(self.forward_velocity) != n or len(self.yaw_rate) != n:
            raise StateError("reference", (n, len(self.forward_velocity), len(self.yaw_rate)), "equal knot counts >= 1")
        for name in ("times", "forward_velocity", "yaw_rate"):
            values = getattr(self, name)
            if not all(math.isfinite(float(x)) for x in values):
                raise StateError(f"reference.{name}", values, "finite numbers")
        if self.times[0] != 0.0 or any(b <= a for a, b in zip(self.times, self.times[1:], strict=False)):
            raise StateError("reference.times", self.times, "strictly increasing times starting at 0 [s]")
        object.__setattr__(self, "_t", np.asarray(self.times, dtype=float))
        object.__setattr__(self, "_v", np.asarray(self.forward_velocity, dtype=float))
        object.__setattr__(self, "_w", np.asarray(self.yaw_rate, dtype=float))
        # the knots as Python floats, for :meth:`at` (the fields keep the values as given)
        object.__setattr__(self, "_knots", tuple(float(x) for x in self.times))
        object.__setattr__(self, "_speeds", tuple(float(x) for x in self.forward_velocity))
        object.__setattr__(self, "_yaw_rates", tuple(float(x) for x in self.yaw_rate))

    @classmethod
    def constant(cls, forward_velocity: float = 0.0, yaw_rate: float = 0.0) -> SpeedProfile:
        """A constant command (v_ref [m/s], theta_dot_ref [rad/s])."""
        return cls((0.0,), (float(forward_velocity),), (float(yaw_rate),))

    def at(self, t: float) -> tuple[float, float]:
        """(v_ref [m/s], theta_dot_ref [rad/s]) at time t [s].

        Linear interpolation between the knots, held before the first knot
        and after the last: the arithmetic of ``np.interp`` (slope (f[j+1] -
        f[j]) / (t[j+1] - t[j]) times (t - t[j]) plus f[j]) on Python floats,
        as the controller is evaluated at every integrator stage.
        """
        times: tuple[float, ...] = self._knots  # type: ignore[attr-defined]
        v: tuple[float, ...] = self._speeds  # type: ignore[attr-defined]
        w: tuple[float, ...] = self._yaw_rates  # type: ignore[attr-defined]
        if t >= times[-1]:
            return (v[-1], w[-1])
        if t <= times[0]:
            return (v[0], w[0])
        if t != t:  # NaN, as np.interp (a single knot holds for every t)
            return (math.nan, math.nan) if len(times) > 1 else (v[0], w[0])
        j = bisect.bisect_right(times, t) - 1
        t0 = times[j]
        span = times[j + 1] - t0
        return (
            (v[j + 1] - v[j]) / span * (t - t0) + v[j],
            (w[j + 1] - w[j]) / span * (t - t0) + w[j],
        )

    def sample(self, times: np.ndarray) -> np.ndarray:
        """(N, 2) references at the given times [s] (``np.interp``, the values of :meth:`at`)."""
        return np.column_stack(
            [np.interp(times, self._t, self._v), np.interp(times, self._t, self._w)]  # type: ignore[attr-defined]
        )

    def to_dict(self) -> dict[str, list[float]]:
        """The knots as lists (for the trajectory metadata)."""
        return {
            "times": list(self.times),
            "forward_velocity": list(self.forward_velocity),
            "yaw_rate": list(self.yaw_rate),
        }


def compute_hold_torque(wip: WipModel, alpha: float = TORQUE_LIMIT_HOLD_TILT) -> float:
    """Total motor torque that balances gravity on the body held still at pitch alpha [N m].

    The pitch component of Pinocchio's generalized gravity at that tilt (the
    wheel motors act on the body with the reaction -tau_left - tau_right), so
    it works for any URDF robot, not only those of :class:`WipParameters`.
    """
    q = wip.configuration(alpha=alpha)
    gravity = pin.computeGeneralizedGravity(wip.model, wip.model.createData(), q)
    return abs(float(gravity[V_PITCH]))


def compute_torque_limit(wip: WipModel) -> float:
    """The documented per-motor torque limit of a robot [N m] (see :data:`TORQUE_LIMIT_HOLD_TILT`)."""
    return 0.5 * compute_hold_torque(wip, TORQUE_LIMIT_HOLD_TILT)


def check_torque_limit(value: float) -> float:
    """Return the limit as a float, or raise :class:`StateError` unless it is finite and > 0 [N m]."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
        raise StateError("torque_limit", value, "a number > 0 [N m]")
    if not (math.isfinite(float(value)) and float(value) > 0.0):
        raise StateError("torque_limit", value, "a finite number > 0 [N m]")
    return float(value)


#: f(alpha, nu, tau) -> nu_dot: the reduced dynamics in the body basis.
ReducedAccelerations = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


def pinocchio_reduced_accelerations(wip: WipModel) -> ReducedAccelerations:
    """The Pinocchio reduced dynamics of ``wip`` as f(alpha, nu, tau) -> nu_dot.

    The model's fast evaluator (:attr:`WipModel.reduced_dynamics`, the same
    projection as :meth:`WipModel.reduced_accelerations`) at the origin,
    heading 0, wheels 0. Unlike ``reduced_accelerations`` it does not refuse
    a tilt at which the body would touch the ground: a controller's model
    with wrong parameters may be a robot whose body box does not clear the
    ground even upright, and its dynamics are still what the design needs.
    """
    evaluator = wip.reduced_dynamics

    def accelerations(alpha: float, nu: np.ndarray, tau: np.ndarray) -> np.ndarray:
        q = wip.configuration(alpha=alpha)
        return np.array(evaluator.accelerations(q, np.asarray(nu, dtype=float), np.asarray(tau, dtype=float)))

    return accelerations


@dataclass(frozen=True)
class LinearModel:
    """x_dot = A (x - x0) + B u near the upright state x0 = (0, 0, v0, theta_dot0).

    Attributes:
        A: (4, 4) state matrix, state :data:`LQR_STATE`.
        B: (4, 2) input matrix, input :data:`LQR_INPUT` [N m].
        forward_velocity: v0 of the linearisation point [m/s].
        yaw_rate: theta_dot0 of the linearisation point [rad/s].
    """

    A: np.ndarray
    B: np.ndarray
    forward_velocity: float = 0.0
    yaw_rate: float = 0.0


def compute_linearisation(
    accelerations: ReducedAccelerations,
    forward_velocity: float = 0.0,
    yaw_rate: float = 0.0,
    step: float = LINEARISATION_STEP,
) -> LinearModel:
    """Linearise x_dot = (alpha_dot, f(alpha, nu, tau)) at upright by central differences.

    Args:
        accelerations: f(alpha, nu, tau) -> nu_dot (body basis), e.g.
            :func:`pinocchio_reduced_accelerations`.
        forward_velocity: v0 [m/s] of the linearisation point.
        yaw_rate: theta_dot0 [rad/s] of the linearisation point.
        step: Finite-difference step in every coordinate.

    Returns:
        The :class:`LinearModel`.
    """
    x0 = np.array([0.0, 0.0, forward_velocity, yaw_rate])
    u0 = np.zeros(2)

    def field(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        nu_dot = accelerations(float(x[0]), x[1:4], u)
        return np.concatenate([[x[1]], nu_dot])

    A = np.empty((4, 4))
    B = np.empty((4, 2))
    for j in range(4):
        dx = np.zeros(4)
        dx[j] = step
        A[:, j] = (field(x0 + dx, u0) - field(x0 - dx, u0)) / (2.0 * step)
    for j in range(2):
        du = np.zeros(2)
        du[j] = step
        B[:, j] = (field(x0, u0 + du) - field(x0, u0 - du)) / (2.0 * step)
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        raise StateError("linear_model", "A, B", "finite reduced dynamics at upright")
    return LinearModel(A, B, float(forward_velocity), float(yaw_rate))


def linearise_upright(wip: WipModel, forward_velocity: float = 0.0, yaw_rate: float = 0.0) -> LinearModel:
    """The Pinocchio reduced dynamics of ``wip`` linearised at upright (see :func:`compute_linearisation`)."""
    return compute_linearisation(pinocchio_reduced_accelerations(wip), forward_velocity, yaw_rate)


@dataclass(frozen=True)
class LqrWeights:
    """Bryson's rule: the largest acceptable excursion of each state and of each torque.

    Q = diag(1 / x_max^2), R = diag(1 / (torque_fraction * limit)^2). The
    defaults (a 0.1 rad tilt is worth the full torque, speed errors of 0.2
    m/s and yaw-rate errors of 1 rad/s as much) give closed-loop poles
    between -2.8 and -190 1/s on the default robot and between -2 and -110
    1/s on the Segway-scale one: fast enough to recover from 0.3 rad within
    the torque limit, slow enough for RK4 at dt = 2 ms (|lambda| dt < 0.4).

    Attributes:
        alpha: Pitch [rad].
        alpha_dot: Pitch rate [rad/s].
        forward_velocity: Forward speed error [m/s].
        yaw_rate: Yaw-rate error [rad/s].
        torque_fraction: Acceptable torque as a fraction of the limit [-].
    """

    alpha: float = 0.1
    alpha_dot: float = 2.0
    forward_velocity: float = 0.2
    yaw_rate: float = 1.0
    torque_fraction: float = 1.0

    def matrices(self, torque_limit: float) -> tuple[np.ndarray, np.ndarray]:
        """(Q (4, 4), R (2, 2)) for a per-motor limit [N m]."""
        for name in ("alpha", "alpha_dot", "forward_velocity", "yaw_rate", "torque_fraction"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise StateError(f"weights.{name}", value, "a finite number > 0")
        excursions = np.array([self.alpha, self.alpha_dot, self.forward_velocity, self.yaw_rate])
        Q = np.diag(1.0 / excursions**2)
        R = np.eye(2) / (self.torque_fraction * torque_limit) ** 2
        return Q, R


class LqrController:
    """tau = sat(-K (x - x_ref(t))), x = (alpha, alpha_dot, v, theta_dot), each motor clipped to the limit.

    Args:
        gains: K (2, 4) [N m per state unit].
        torque_limit: Per-motor limit [N m], > 0.
        reference: Commanded (v, theta_dot) against time.
        linear_model: The linearisation K was designed on (for the metadata).
        model_source: Where the controller's model came from (for the metadata).
    """

    name = "lqr"

    def __init__(
        self,
        gains: np.ndarray,
        torque_limit: float,
        reference: SpeedProfile | None = None,
        linear_model: LinearModel | None = None,
        model_source: str = "",
    ):
        gains = np.asarray(gains, dtype=float)
        if gains.shape != (2, 4) or not np.all(np.isfinite(gains)):
            raise StateError("gains", gains.shape, "a finite (2, 4) matrix")
        self.gains = gains
        self.torque_limit = check_torque_limit(torque_limit)
        self.reference = reference if reference is not None else SpeedProfile.constant()
        self.linear_model = linear_model
        self.model_source = model_source
        self._k = [float(x) for x in gains.ravel()]
        self._reference_at = self.reference.at

    def torque(
        self, t: float, alpha: float, alpha_dot: float, forward_velocity: float, yaw_rate: float
    ) -> tuple[float, float]:
        """-K (x - x_ref(t)), each motor clipped to +-torque_limit [N m] (a NaN stays NaN)."""
        v_ref, w_ref = self._reference_at(t)
        k0, k1, k2, k3, k4, k5, k6, k7 = self._k
        e2 = forward_velocity - v_ref
        e3 = yaw_rate - w_ref
        left = -(k0 * alpha + k1 * alpha_dot + k2 * e2 + k3 * e3)
        right = -(k4 * alpha + k5 * alpha_dot + k6 * e2 + k7 * e3)
        limit = self.torque_limit
        # comparisons, not min/max: the builtins' call overhead dominates a law this small
        if left > limit:
            left = limit
        elif left < -limit:
            left = -limit
        if right > limit:
            right = limit
        elif right < -limit:
            right = -limit
        return (left, right)

    def closed_loop_poles(self) -> np.ndarray:
        """Eigenvalues of A - B K of the design model [1/s] (empty without one)."""
        if self.linear_model is None:
            return np.empty(0, dtype=complex)
        return np.linalg.eigvals(self.linear_model.A - self.linear_model.B @ self.gains)

    def describe(self) -> dict[str, Any]:
        """Metadata: gains, limit, reference, closed-loop poles, model source."""
        poles = self.closed_loop_poles()
        return {
            "name": self.name,
            "gains": self.gains.tolist(),
            "state": list(LQR_STATE),
            "torque_limit": self.torque_limit,
            "reference": self.reference.to_dict(),
            "closed_loop_poles_real": poles.real.tolist(),
            "closed_loop_poles_imag": poles.imag.tolist(),
            "model_source": self.model_source,
        }


def compute_lqr_gains(linear_model: LinearModel, Q: np.ndarray, R: np.ndarray) -> np.ndarray:
    """K = R^-1 B^T P with P the stabilising solution of the continuous ARE (2, 4).

    Raises:
        StateError: When the Riccati solution is not finite (the linear model
            is not stabilisable).
    """
    import scipy.linalg  # only to design a controller

    A, B = linear_model.A, linear_model.B
    try:
        P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise StateError("linear_model", "A, B", f"a stabilisable linearisation ({exc})") from None
    K = np.linalg.solve(R, B.T @ P)
    if not np.all(np.isfinite(K)):
        raise StateError("linear_model", "A, B", "a stabilisable linearisation (non-finite gains)")
    return K


def design_lqr(
    model_wip: WipModel,
    torque_limit: float,
    reference: SpeedProfile | None = None,
    weights: LqrWeights | None = None,
) -> LqrController:
    """An LQR designed on ``model_wip`` (which may differ from the robot it will run on).

    Args:
        model_wip: The controller's model of the robot.
        torque_limit: Per-motor limit [N m] (saturation and Bryson scale).
        reference: Commanded (v, theta_dot); default: stand still.
        weights: Bryson weights; default :class:`LqrWeights`.

    Returns:
        The :class:`LqrController`.
    """
    torque_limit = check_torque_limit(torque_limit)
    linear_model = linearise_upright(model_wip)
    Q, R = (weights or LqrWeights()).matrices(torque_limit)
    K = compute_lqr_gains(linear_model, Q, R)
    return LqrController(K, torque_limit, reference, linear_model, model_wip.source)


__all__ = [
    "LINEARISATION_STEP",
    "LQR_INPUT",
    "LQR_STATE",
    "TORQUE_LIMIT_HOLD_TILT",
    "Controller",
    "LinearModel",
    "LqrController",
    "LqrWeights",
    "SpeedProfile",
    "ZeroTorque",
    "check_torque_limit",
    "compute_hold_torque",
    "compute_linearisation",
    "compute_lqr_gains",
    "compute_torque_limit",
    "design_lqr",
    "linearise_upright",
    "pinocchio_reduced_accelerations",
]
