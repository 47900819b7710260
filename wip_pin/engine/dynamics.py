r"""Constrained and reduced dynamics of the rolling WIP, from Pinocchio's M and h.

Full equations (Lagrange-d'Alembert, Pinocchio's velocity coordinates):

    M(q) a + h(q, v) = B tau + A(q)^T lambda,        A(q) v = 0,

with M the joint-space mass matrix (``pin.crba``), h the Coriolis,
centrifugal and gravity terms (``pin.nonLinearEffects``), B the actuation
matrix of the two wheel motors, A the rolling constraints
(:mod:`wip_pin.engine.constraints`) and lambda the constraint forces: lambda[0],
lambda[1] the longitudinal friction forces at the left and right contact
[N] (along the rolling direction), lambda[2] the total lateral force [N].

Projection on D (v = S nu, a = S nu_dot + S_dot nu):

    S^T M S nu_dot = S^T (B tau - h - M S_dot nu).

The second, independent path is the KKT solve with J = A and the drift
A_dot v (:mod:`wip_pin.engine.kkt`).
"""

from __future__ import annotations

import array
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from wip_pin.engine.constraints import (
    compute_constraint_drift,
    compute_constraint_matrix,
    compute_distribution_basis,
    selection_matrix,
)
from wip_pin.engine.coordinates import Q_ALPHA
from wip_pin.engine.kkt import bind_constrained_accelerations, compute_constrained_accelerations
from wip_pin.exceptions import ConstraintError, StateError

if TYPE_CHECKING:  # the model is an argument only: no import of the layer that builds it
    from wip_pin.engine.model import WipModel

#: Largest constraint residual |A v| / (|v| + 1) accepted for a velocity said
#: to lie in D [-]. Velocities built as S nu satisfy A v = 0 to rounding
#: (1e-15); 1e-8 still accepts velocities integrated with tight tolerances.
IN_DISTRIBUTION_TOLERANCE = 1e-8


@dataclass(frozen=True)
class ConstrainedDynamics:
    """Solution of the constrained dynamics at one state.

    Attributes:
        a: Joint acceleration in Pinocchio's coordinates (nv,).
        multipliers: Constraint forces lambda (3,) [N], M a + h = B tau + A^T lambda.
        nu: Independent velocities in ``basis`` (3,).
        nu_dot: Their time derivatives (3,).
        basis: Name of the basis of D used.
    """

    a: np.ndarray
    multipliers: np.ndarray
    nu: np.ndarray
    nu_dot: np.ndarray
    basis: str


def check_vectors(wip: WipModel, **vectors: object) -> None:
    """Raise :class:`StateError` unless each named vector has the size it must have.

    Names: ``q`` (nq), ``v`` (nv), ``tau`` (2 motor torques). Pinocchio's own
    message for a wrong size is a multi-line C++ error; this names the argument.
    """
    sizes = {"q": wip.model.nq, "v": wip.model.nv, "tau": 2}
    for name, value in vectors.items():
        array = np.asarray(value)
        if array.shape != (sizes[name],):
            raise StateError(name, f"an array of shape {array.shape}", f"a vector of {sizes[name]} numbers")
        if not np.issubdtype(array.dtype, np.number) or not np.all(np.isfinite(array)):
            raise StateError(
                name,
                np.round(array.astype(float, copy=False), 6).tolist()
                if np.issubdtype(array.dtype, np.number)
                else str(array),
                "finite numbers",
            )


def check_in_distribution(wip: WipModel, q: np.ndarray, v: np.ndarray, A: np.ndarray | None = None) -> None:
    """Raise :class:`StateError` unless v satisfies the rolling constraints A(q) v = 0."""
    A = compute_constraint_matrix(wip, q) if A is None else A
    residual = float(np.linalg.norm(A @ v))
    if not math.isfinite(residual) or residual > IN_DISTRIBUTION_TOLERANCE * (float(np.linalg.norm(v)) + 1.0):
        raise StateError(
            "v", np.round(v, 6).tolist(), f"a velocity that rolls without slipping (|A v| = {residual:.3g})"
        )


def compute_constrained_dynamics(
    wip: WipModel,
    q: np.ndarray,
    v: np.ndarray,
    tau: np.ndarray,
    basis: str = "body",
    wheel_angles: str = "absolute",
) -> ConstrainedDynamics:
    """Accelerations and constraint forces by projection on D.

    Args:
        wip: The loaded model.
        q: Configuration (nq,).
        v: Velocity in D (nv,).
        tau: Motor torques (tau_left, tau_right) [N m] (2,).
        basis: Basis of D for nu (``body``, ``case1``, ``case2``).
        wheel_angles: Wheel-rate convention of ``case1``/``case2``.

    Raises:
        StateError: When v does not satisfy the rolling constraints.
    """
    check_vectors(wip, q=q, v=v, tau=tau)
    model, data = wip.model, wip.data
    v = np.asarray(v, dtype=float)
    A = compute_constraint_matrix(wip, q)
    check_in_distribution(wip, q, v, A)
    E = selection_matrix(wip, basis, wheel_angles)
    stacked = np.vstack([A, E])
    S = np.linalg.solve(stacked, np.vstack([np.zeros((3, 3)), np.eye(3)]))
    nu = E @ v
    drift = compute_constraint_drift(wip, q, v)
    S_dot_nu = np.linalg.solve(stacked, np.concatenate([-drift, np.zeros(3)]))
    M = pin.crba(model, data, q)
    h = pin.nonLinearEffects(model, data, q, v)
    generalized_tau = wip.actuation_matrix() @ np.asarray(tau, dtype=float)
    reduced_mass = S.T @ M @ S
    nu_dot = np.linalg.solve(reduced_mass, S.T @ (generalized_tau - h - M @ S_dot_nu))
    a = S @ nu_dot + S_dot_nu
    multipliers = np.linalg.solve(A @ A.T, A @ (M @ a + h - generalized_tau))
    return ConstrainedDynamics(a, multipliers, nu, nu_dot, basis)


def compute_kkt_dynamics(wip: WipModel, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Accelerations and constraint forces from the KKT system, a second path beside the projection.

    M and h from ``pin.crba`` and ``pin.nonLinearEffects``, the drift A_dot v
    from :func:`compute_constraint_drift`, then
    :func:`wip_pin.engine.kkt.compute_constrained_accelerations` (Pinocchio's
    KKT solve: Cholesky of M and of the Delassus matrix). The multipliers
    solve A A^T lambda = A (M a + h - B tau).

    Returns:
        (a (nv,), lambda (3,)) with the sign convention of
        :class:`ConstrainedDynamics`.
    """
    check_vectors(wip, q=q, v=v, tau=tau)
    model, data = wip.model, wip.data
    v = np.asarray(v, dtype=float)
    A = compute_constraint_matrix(wip, q)
    drift = compute_constraint_drift(wip, q, v)
    generalized_tau = wip.actuation_matrix() @ np.asarray(tau, dtype=float)
    M = pin.crba(model, data, q)
    h = pin.nonLinearEffects(model, data, q, v)
    a = compute_constrained_accelerations(model, data, generalized_tau, A, drift)
    M = np.triu(M) + np.triu(M, 1).T
    multipliers = np.linalg.solve(A @ A.T, A @ (M @ a + h - generalized_tau))
    return a, multipliers


def compute_reduced_mass_matrix(
    wip: WipModel, q: np.ndarray, basis: str = "body", wheel_angles: str = "absolute"
) -> np.ndarray:
    """S^T M S (3 x 3), the kinetic-energy metric restricted to D in the named basis."""
    S = compute_distribution_basis(wip, q, basis, wheel_angles)
    M = pin.crba(wip.model, wip.data, q)
    return S.T @ M @ S


def compute_kinetic_energy(wip: WipModel, q: np.ndarray, v: np.ndarray) -> float:
    """Kinetic energy 1/2 v^T M v [J] (Pinocchio)."""
    check_vectors(wip, q=q, v=v)
    return float(pin.computeKineticEnergy(wip.model, wip.data, q, v))


def compute_potential_energy(wip: WipModel, q: np.ndarray) -> float:
    """Gravitational potential energy [J] (Pinocchio; zero at the ground plane)."""
    check_vectors(wip, q=q)
    return float(pin.computePotentialEnergy(wip.model, wip.data, q))


def compute_energy(wip: WipModel, q: np.ndarray, v: np.ndarray) -> float:
    """Mechanical energy T + V [J]."""
    return compute_kinetic_energy(wip, q, v) + compute_potential_energy(wip, q)


def compute_motor_power(wip: WipModel, v: np.ndarray, tau: np.ndarray) -> float:
    """Power delivered by the motors [W]: sum of tau_i times wheel rate relative to the body."""
    left, right = wip.layout.wheel_v
    return float(tau[0] * v[left] + tau[1] * v[right])


def compute_group_generators(wip: WipModel, q: np.ndarray) -> np.ndarray:
    r"""(xi_1)_Q and (xi_2)_Q (nv x 2): the paper's Case II sections of S_q.

    (xi_1)_Q = r cos(theta) d/dx + r sin(theta) d/dy + d/dphi (both wheels
    turn together, pitch and heading fixed) and (xi_2)_Q = d/dtheta with
    phi fixed (the wheels counter-rotate as rolling demands), both as
    velocities in D: the ``case2`` basis columns of phi_dot and theta_dot.
    """
    S = compute_distribution_basis(wip, q, "case2", "absolute")
    return S[:, 1:3]


def compute_nonholonomic_momenta(wip: WipModel, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    r"""(p1, p2) = <dL/dq_dot, (xi_i)_Q> of the paper's Case II, from Pinocchio's M.

    dL/dq_dot is M v (the potential does not depend on velocities), paired
    with the generators of :func:`compute_group_generators`. p1 [kg m^2/s]
    is the forward (rolling) momentum, p2 [kg m^2/s] the yaw momentum.
    """
    check_vectors(wip, q=q, v=v)
    M = pin.crba(wip.model, wip.data, q)
    return compute_group_generators(wip, q).T @ (M @ np.asarray(v, dtype=float))


#: Largest change of A(q) between configurations, or of the drift, accepted
#: for the constraints to count as constant in Pinocchio's velocity
#: coordinates [-]: they are, exactly, up to the rounding of the frame
#: Jacobians.
CONSTANT_CONSTRAINT_TOLERANCE = 1e-12


class ReducedDynamics:
    r"""Fast evaluator of nu_dot = f(q, nu, tau) in the body basis (alpha_dot, v, theta_dot).

    For loops (simulation, sweeps). In Pinocchio's velocity coordinates the
    rolling constraints of a WIP do not depend on q, so A and S are constant
    and the drift A_dot v vanishes: the constrained dynamics is the KKT
    solve with J = A and zero drift
    (:func:`wip_pin.engine.kkt.compute_constrained_accelerations`), which
    reads M and h = nle(q, S nu) from this evaluator's own Pinocchio data
    after ``pin.crba`` and ``pin.nonLinearEffects``, and nu_dot = E a picks
    (alpha_ddot, v_dot, theta_ddot) out of the joint acceleration a = S
    nu_dot. The constancy is not assumed: the constructor checks A(q) and
    the drift at sample states and refuses the model otherwise; tests
    compare this evaluator with the projection
    :func:`compute_constrained_dynamics`.

    Args:
        wip: The loaded model.
        samples: Number of random configurations used for the check.
        seed: Seed of those configurations.

    Raises:
        ConstraintError: When A(q) is not constant (use
            :func:`compute_constrained_dynamics`).
    """

    #: accelerations(q, nu, tau) -> nu_dot (3,) at configuration q (nq,), reduced velocity
    #: nu (3,) [rad/s, m/s, rad/s] and torques tau (2,) [N m]: [rad/s^2, m/s^2, rad/s^2].
    #: No validation (use :meth:`WipModel.reduced_accelerations` for checked floats).
    accelerations: Callable[[np.ndarray, np.ndarray, Sequence[float] | np.ndarray], np.ndarray]

    def __init__(self, wip: WipModel, samples: int = 6, seed: int = 0):
        self.wip = wip
        self.model = wip.model
        #: This evaluator's own Pinocchio data.
        self.data = wip.model.createData()
        q0 = wip.configuration()
        A0 = compute_constraint_matrix(wip, q0)
        rng = np.random.default_rng(seed)
        for _ in range(samples):
            q = wip.configuration(
                *rng.uniform(-3.0, 3.0, 2), *rng.uniform(-math.pi, math.pi, 2), *rng.uniform(-3, 3, 2)
            )
            v = rng.normal(size=wip.model.nv)
            changed = np.max(np.abs(compute_constraint_matrix(wip, q) - A0))
            drift = np.max(np.abs(compute_constraint_drift(wip, q, v)))
            if changed > CONSTANT_CONSTRAINT_TOLERANCE or drift > CONSTANT_CONSTRAINT_TOLERANCE * (
                1 + np.abs(v).max() ** 2
            ):
                raise ConstraintError(
                    "the rolling constraints of this model depend on q: use compute_constrained_dynamics"
                )
        self.A = np.ascontiguousarray(A0)
        self.S = compute_distribution_basis(wip, q0, "body")
        # nu = E v with E a selection matrix: the indices it picks
        E = selection_matrix(wip, "body")
        self._nu_index = tuple(int(np.flatnonzero(row)[0]) for row in E)
        self.accelerations = self._bind_accelerations()

    def _bind_accelerations(self) -> Callable[[np.ndarray, np.ndarray, Sequence[float] | np.ndarray], np.ndarray]:
        """The evaluators as closures over their constants and buffers (local names: no attribute look-ups).

        The buffers are private to this evaluator (Pinocchio copies its inputs' values); those
        written float by float are numpy views of ``array.array`` buffers.
        """
        model, data, S_dot = self.model, self.data, self.S.dot
        # in Eigen's column-major order, the binding's conversion of A is a plain copy (measurably cheaper
        # than from numpy's row-major order; the same bits in the solve)
        A = np.asfortranarray(self.A)
        pitch, forward, yaw = self._nu_index
        nu_index = np.array(self._nu_index)
        velocity = np.zeros(model.nv)
        torque_values = array.array("d", bytes(8 * model.nv))
        generalized_torque = np.frombuffer(torque_values)  # B tau: the motors act on the wheel joints only
        left, right = (int(i) for i in self.wip.layout.wheel_v)
        if abs(right - left) != 1:  # nv = 6 leaves the wheels the last two slots, in either order
            raise ConstraintError(f"the wheel joints are not adjacent in v (slots {left}, {right})")
        wheel_torques = generalized_torque[left :: right - left][:2]  # a view, written in place
        zero_drift = np.zeros(A.shape[0])
        crba, nonlinear_effects = pin.crba, pin.nonLinearEffects
        solve = bind_constrained_accelerations(model, data)

        # the same three steps (crba, nonLinearEffects, the KKT solve from data) in each closure,
        # written out: a shared inner function would add a Python call to every evaluation
        def accelerations(q: np.ndarray, nu: np.ndarray, tau: Sequence[float] | np.ndarray) -> np.ndarray:
            """nu_dot (3,) at configuration q, reduced velocity nu (3,), torques tau (2,)."""
            wheel_torques[...] = tau
            S_dot(nu, out=velocity)
            crba(model, data, q)
            nonlinear_effects(model, data, q, velocity)
            return solve(generalized_torque, A, zero_drift)[nu_index]

        def velocity_accelerations(q: np.ndarray, v: np.ndarray, tau_left: float, tau_right: float) -> list[float]:
            """[alpha_ddot, v_dot, theta_ddot] at q and a velocity v = S nu (nv,) in D, torques as floats."""
            torque_values[left] = tau_left
            torque_values[right] = tau_right
            crba(model, data, q)
            nonlinear_effects(model, data, q, v)
            a = solve(generalized_torque, A, zero_drift).tolist()
            return [a[pitch], a[forward], a[yaw]]

        check_state = self.wip.check_state
        q_alpha = Q_ALPHA
        q_values = array.array("d", self.wip.configuration().tolist())
        q_body = np.frombuffer(q_values)  # the origin, heading 0, wheels 0: only the pitch is written
        nu_values = array.array("d", bytes(8 * 3))
        nu_body = np.frombuffer(nu_values)
        isfinite = math.isfinite

        def body_accelerations(
            alpha: float,
            alpha_dot: float,
            forward_velocity: float,
            yaw_rate: float,
            tau_left: float,
            tau_right: float,
        ) -> tuple[float, float, float]:
            """(alpha_ddot, v_dot, theta_ddot) at the origin, heading 0, wheels 0, validated."""
            if not (
                type(alpha) is float
                and type(alpha_dot) is float
                and type(forward_velocity) is float
                and type(yaw_rate) is float
                and type(tau_left) is float
                and type(tau_right) is float
                and isfinite(alpha + alpha_dot + forward_velocity + yaw_rate + tau_left + tau_right)
            ):
                check_state(  # real, finite values only: the equations of motion hold at any pitch
                    ground=False,
                    alpha=alpha,
                    alpha_dot=alpha_dot,
                    forward_velocity=forward_velocity,
                    yaw_rate=yaw_rate,
                    tau_left=tau_left,
                    tau_right=tau_right,
                )
            q_values[q_alpha] = alpha
            nu_values[0] = alpha_dot
            nu_values[1] = forward_velocity
            nu_values[2] = yaw_rate
            S_dot(nu_body, out=velocity)
            torque_values[left] = tau_left
            torque_values[right] = tau_right
            crba(model, data, q_body)
            nonlinear_effects(model, data, q_body, velocity)
            a = solve(generalized_torque, A, zero_drift).tolist()
            alpha_ddot, v_dot, theta_ddot = a[pitch], a[forward], a[yaw]
            if not isfinite(alpha_ddot + v_dot + theta_ddot):  # finite inputs so large the dynamics overflow
                raise _overflow_error(alpha_dot, forward_velocity, yaw_rate, tau_left, tau_right)
            return (alpha_ddot, v_dot, theta_ddot)

        self.velocity_accelerations = velocity_accelerations
        self.body_accelerations = body_accelerations
        return accelerations

    #: velocity_accelerations(q, v, tau_left, tau_right) -> [alpha_ddot, v_dot, theta_ddot]: the
    #: evaluator given the Pinocchio velocity v = S nu (nv,) instead of nu, torques as floats [N m]
    #: (a caller that has v already, as the simulator does, saves computing it twice). No
    #: validation; v must lie in D.
    velocity_accelerations: Callable[[np.ndarray, np.ndarray, float, float], list[float]]

    #: body_accelerations(alpha, alpha_dot, v, theta_dot, tau_left, tau_right) -> (alpha_ddot,
    #: v_dot, theta_ddot) at the origin, heading 0, wheels 0, validated: real, finite numbers
    #: (:meth:`WipModel.check_state` without its ground test: the equations of motion hold at any
    #: pitch, the body's collision with the ground is the simulator's business), with a fast path
    #: for the common case: six Python floats with a finite sum; anything else goes through
    #: ``check_state`` itself. Raises :class:`StateError` on a non-finite or non-numeric input, or
    #: on inputs so large the dynamics overflow.
    body_accelerations: Callable[[float, float, float, float, float, float], tuple[float, float, float]]

    def configuration_at_pitch(self, alpha: float) -> np.ndarray:
        """A configuration at the origin, heading 0, wheels 0, pitch alpha (a fresh array)."""
        return self.wip.configuration(alpha=alpha)


def _overflow_error(
    alpha_dot: float, forward_velocity: float, yaw_rate: float, tau_left: float, tau_right: float
) -> StateError:
    """The error for finite inputs whose dynamics overflow double precision, naming the largest input."""
    state = {
        "alpha_dot": alpha_dot,
        "forward_velocity": forward_velocity,
        "yaw_rate": yaw_rate,
        "tau_left": tau_left,
        "tau_right": tau_right,
    }
    name = max(state, key=lambda key: abs(state[key]))
    return StateError(
        name, state[name], "a magnitude for which the dynamics stay finite (they overflow double precision here)"
    )


def body_state(
    wip: WipModel, alpha: float, alpha_dot: float, forward_velocity: float, yaw_rate: float
) -> tuple[np.ndarray, np.ndarray]:
    """(q, v) at the origin, heading 0, wheels at 0, with the given reduced state."""
    q = wip.configuration(alpha=alpha)
    S = compute_distribution_basis(wip, q, "body")
    return q, S @ np.array([alpha_dot, forward_velocity, yaw_rate], dtype=float)


def compute_momentum_rates(wip: WipModel, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
    r"""(p1_dot, p2_dot) along the true constrained motion through (q, v), from Pinocchio.

    With p_i = xi_i^T M v and generators xi_i constant in Pinocchio's velocity
    coordinates (the constraints are), p_i_dot = xi_i^T (M_dot v + M a).
    Pinocchio's Coriolis matrix C satisfies M_dot = C + C^T, and the motion
    satisfies M a = B tau + A^T lambda - C v - g with xi_i^T A^T = 0, so

        p_i_dot = xi_i^T (C^T v - g + B tau).

    Raises:
        ConstraintError: If the generators are not constant along the motion
            (they are for every robot load_wip accepts).
    """
    check_vectors(wip, q=q, v=v, tau=tau)
    v = np.asarray(v, dtype=float)
    generators = compute_group_generators(wip, q)
    C = pin.computeCoriolisMatrix(wip.model, wip.data, q, v)
    g = pin.computeGeneralizedGravity(wip.model, wip.data, q)
    return generators.T @ (C.T @ v - g + wip.actuation_matrix() @ np.asarray(tau, dtype=float))
