r"""Linearization of a rolling model about a steady motion (an equilibrium, or steady rolling).

A steady motion is a relative equilibrium: the reference state moves only
along symmetries of the dynamics,

* a ground motion of the root (a horizontal translation and a rotation about
  the vertical: the root's world twist xi_L, constant),
* turning of the wheel joints at constant rates (their angles are cyclic for
  axisymmetric wheels),
* for a free-flying disc, its spin about its own axle (sigma, a right action
  on the root: the disc is axisymmetric),

so that in co-moving coordinates delta = (delta_q, delta_v), with
q = q0 (+) delta_q (Pinocchio's ``integrate``) and v = v0 + delta_v, the
perturbation obeys an autonomous system

    delta_dot = F(delta) = (J_int^{-1} (v - zeta_q(q)),  v_dot(q, v, tau) - zeta_v(q, v)),

zeta the symmetry's generator at (q, v): the root's local twist Ad_{q^-1}
xi_L (+ sigma), the wheel rates, and -ad_sigma V for the disc's velocity.
F(0) = 0 defines the steady motion (checked). The linear system is
delta_dot = A delta + B delta_tau, restricted to the tangent of the contact
manifold (height rows H delta_q = 0, velocity rows A0 delta_v +
d(A v0)/dq delta_q = 0): ``reduced_A`` = T^T A T with T an orthonormal basis
of that subspace, which A leaves invariant.

Two methods (tested against each other):

* ``"richardson"``: every column by central differences extrapolated twice
  (error O(h^6));
* ``"polynomial"``: F is exactly quadratic in delta_v and affine in tau at
  delta_q = 0 (h and the drift b are quadratic in v), so the delta_v and tau
  columns are exact central differences of any step; the delta_q columns are
  Richardson differences of the KKT solve instead of the projection.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from wip_pin.engine.rolling.dynamics import (
    check_state,
    constraint_matrix,
    constraint_matrix_and_bias,
    forward_dynamics,
    kkt_forward_dynamics,
)
from wip_pin.engine.rolling.model import RollingModel
from wip_pin.exceptions import ChoiceError, ConstraintError

#: Central-difference step of the Richardson columns [rad, m]: with two
#: extrapolations the truncation error is ~h^6 (1e-18) and rounding ~1e-16/h.
RICHARDSON_STEP = 1e-3

#: Step of the exact (polynomial) columns [m/s, rad/s or N]: any step is exact
#: for a quadratic; one keeps the rounding at the scale of the terms.
POLYNOMIAL_STEP = 1.0

#: Largest |F(0)| relative to the scale of v0 and v_dot for (q0, v0) to count
#: as a steady motion [-] (it is rounding, ~1e-15, on one).
STEADY_TOLERANCE = 1e-9

#: A ground motion's world twist has a vertical rotation and a horizontal
#: velocity: components off those, relative to its size, above this are not [-].
GROUND_MOTION_TOLERANCE = 1e-9

#: Singular values of the linearized constraints below this fraction of the
#: largest span the manifold's tangent [-].
TANGENT_RANK_TOLERANCE = 1e-9

METHODS = ("richardson", "polynomial", "analytic")


@dataclass(frozen=True)
class LinearSystem:
    """delta_dot = A delta + B delta_tau about a steady motion, delta = (delta_q, delta_v) (2 nv).

    Attributes:
        A: State matrix (2 nv x 2 nv).
        B: Input matrix (2 nv x nv), delta_tau a generalized force.
        basis: Orthonormal basis T (2 nv x k) of the linearized contact manifold.
        q0: Configuration of the steady motion.
        v0: Its velocity.
        tau0: Its generalized force.
    """

    A: np.ndarray
    B: np.ndarray
    basis: np.ndarray
    q0: np.ndarray
    v0: np.ndarray
    tau0: np.ndarray

    @property
    def reduced_A(self) -> np.ndarray:
        """T^T A T (k x k): the dynamics on the contact manifold."""
        return self.basis.T @ self.A @ self.basis

    @property
    def reduced_B(self) -> np.ndarray:
        """T^T B (k x nv)."""
        return self.basis.T @ self.B

    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``reduced_A`` [1/s]."""
        return np.linalg.eigvals(self.reduced_A)


@dataclass(frozen=True)
class _Symmetry:
    xi_left: pin.Motion | None  # world twist of the root's ground motion
    sigma: pin.Motion | None  # spin twist of a free-flying disc, in the root frame
    joint_rates: np.ndarray  # generator on the non-root velocities


def _root_kind(model: pin.Model) -> str:
    return model.joints[1].shortname() if model.njoints > 1 else ""


def _root_twist(model: pin.Model, v: np.ndarray) -> pin.Motion:
    kind = _root_kind(model)
    if kind == "JointModelFreeFlyer":
        return pin.Motion(v[:6])
    if kind == "JointModelPlanar":
        return pin.Motion(np.array([v[0], v[1], 0.0, 0.0, 0.0, v[2]]))
    raise ConstraintError(f"root joint {kind or '(none)'}: only free-flyer and planar roots move on the ground")


def _root_nv(model: pin.Model) -> int:
    kind = _root_kind(model)
    return {"JointModelFreeFlyer": 6, "JointModelPlanar": 3}.get(kind, 0)


def _twist_to_root_velocity(model: pin.Model, twist: pin.Motion) -> np.ndarray:
    if _root_kind(model) == "JointModelFreeFlyer":
        return twist.vector.copy()
    return np.array([twist.linear[0], twist.linear[1], twist.angular[2]])


def _symmetry(rm: RollingModel, data: pin.Data, q0: np.ndarray, v0: np.ndarray) -> _Symmetry:
    model = rm.model
    nr = _root_nv(model)
    rates = v0.copy()
    rates[:nr] = 0.0
    if nr == 0:
        return _Symmetry(None, None, rates)
    pin.forwardKinematics(model, data, q0)
    pin.updateFramePlacements(model, data)
    root = data.oMi[1]
    twist = _root_twist(model, v0)
    sigma = None
    free = [w for w in rm.wheels if w.joint is None]
    if free:
        wheel = free[0]
        frame = model.frames[wheel.frame_id]
        axle = frame.placement.rotation @ wheel.axis_in_link  # in the root frame
        centre = frame.placement.translation
        spin = float(twist.angular @ axle) * axle
        sigma = pin.Motion(np.cross(centre, spin), spin)
        twist = twist - sigma
    xi = root.act(twist)
    size = max(float(np.linalg.norm(xi.vector)), 1.0)
    off_ground = max(float(np.linalg.norm(xi.angular[:2])), abs(float(xi.linear[2])))
    if off_ground > GROUND_MOTION_TOLERANCE * size:
        raise ConstraintError(
            "(q0, v0) is not a steady motion: the root's motion is not a ground motion "
            f"(world twist {np.round(xi.vector, 9).tolist()})"
        )
    return _Symmetry(xi, sigma, rates)


def _generator(
    rm: RollingModel, data: pin.Data, sym: _Symmetry, q: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(zeta_q (nv,), zeta_v (nv,)) at (q, v)."""
    model = rm.model
    zeta_q = sym.joint_rates.copy()
    zeta_v = np.zeros(model.nv)
    if sym.xi_left is None:
        return zeta_q, zeta_v
    pin.forwardKinematics(model, data, q)
    local = data.oMi[1].actInv(sym.xi_left)
    if sym.sigma is not None:
        local = local + sym.sigma
        zeta_v[:6] = -(sym.sigma.cross(pin.Motion(v[:6]))).vector
    zeta_q[: _root_nv(model)] = _twist_to_root_velocity(model, local)
    return zeta_q, zeta_v


def _flow(
    rm: RollingModel, q0: np.ndarray, v0: np.ndarray, kkt: bool = False, dynamics: bool = True
) -> Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
    """F(delta_q, delta_v, tau) of the module docstring (without v_dot when ``dynamics`` is False)."""
    model = rm.model
    data = rm.create_data()
    scratch = model.createData()
    sym = _symmetry(rm, scratch, q0, v0)

    def flow(delta_q: np.ndarray, delta_v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        q = pin.integrate(model, q0, delta_q)
        v = v0 + delta_v
        if not dynamics:
            v_dot = np.zeros(model.nv)
        elif kkt:
            v_dot = kkt_forward_dynamics(rm, data, q, v, tau)[0]
        else:
            v_dot = forward_dynamics(rm, data, q, v, tau)
        zeta_q, zeta_v = _generator(rm, scratch, sym, q, v)
        J = pin.dIntegrate(model, q0, delta_q, pin.ARG1)
        return np.concatenate([np.linalg.solve(J, v - zeta_q), v_dot - zeta_v])

    return flow


def _richardson(f: Callable[[float], np.ndarray], h: float) -> np.ndarray:
    def central(step: float) -> np.ndarray:
        return (f(step) - f(-step)) / (2.0 * step)

    d1, d2, d3 = central(h), central(h / 2.0), central(h / 4.0)
    r1, r2 = (4.0 * d2 - d1) / 3.0, (4.0 * d3 - d2) / 3.0
    return (16.0 * r2 - r1) / 15.0


def acceleration_derivatives(
    rm: RollingModel, q: np.ndarray, v: np.ndarray, tau: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""(d v_dot/dq, d v_dot/dv, d v_dot/dtau) (nv x nv each) by the implicit-function theorem on the KKT system.

    With RNEA(q, v, v_dot) - tau - A^T lambda = 0 and A v_dot + b = 0,

        [M  -A^T] [dv_dot ]     [d RNEA/dq - d(A^T lambda)/dq |  d RNEA/dv  | -I]
        [A    0 ] [dlambda] = - [d(A v_dot + b)/dq            |  d b/dv     |  0],

    with Pinocchio's analytic RNEA derivatives (``computeRNEADerivatives``,
    tangent derivatives at q as ``integrate`` perturbs it); the contact
    terms, which Pinocchio does not differentiate, by Richardson differences
    in q (at fixed v_dot and lambda) and exact central differences in v (b is
    quadratic in v).
    """
    model = rm.model
    data = rm.create_data()
    nv = model.nv
    v_dot, lam = kkt_forward_dynamics(rm, data, q, v, tau)
    pdata = model.createData()
    pin.computeRNEADerivatives(model, pdata, q, v, v_dot)
    dtau_dq, dtau_dv = np.array(pdata.dtau_dq), np.array(pdata.dtau_dv)
    M = pin.crba(model, pdata, q)  # both triangles filled (pin 4.1)
    A = constraint_matrix(rm, data, q)
    m = A.shape[0]

    def generalized_force(e: np.ndarray) -> Callable[[float], np.ndarray]:
        return lambda s: constraint_matrix(rm, data, pin.integrate(model, q, s * e)).T @ lam

    def contact_acceleration_q(e: np.ndarray) -> Callable[[float], np.ndarray]:
        def f(s: float) -> np.ndarray:
            A_s, b_s = constraint_matrix_and_bias(rm, data, pin.integrate(model, q, s * e), v)
            return A_s @ v_dot + b_s

        return f

    def bias_v(e: np.ndarray) -> np.ndarray:
        plus = constraint_matrix_and_bias(rm, data, q, v + POLYNOMIAL_STEP * e)[1]
        minus = constraint_matrix_and_bias(rm, data, q, v - POLYNOMIAL_STEP * e)[1]
        return (plus - minus) / (2.0 * POLYNOMIAL_STEP)

    basis = np.eye(nv)
    dG_dq = np.column_stack([_richardson(generalized_force(e), RICHARDSON_STEP) for e in basis])
    dC_dq = np.column_stack([_richardson(contact_acceleration_q(e), RICHARDSON_STEP) for e in basis]).reshape(m, nv)
    dC_dv = np.column_stack([bias_v(e) for e in basis]).reshape(m, nv)
    kkt = np.block([[M, -A.T], [A, np.zeros((m, m))]])
    rhs = -np.block(
        [
            [dtau_dq - dG_dq, dtau_dv, -np.eye(nv)],
            [dC_dq, dC_dv, np.zeros((m, nv))],
        ]
    )
    solution = np.linalg.lstsq(kkt, rhs, rcond=None)[0][:nv]
    return solution[:, :nv], solution[:, nv : 2 * nv], solution[:, 2 * nv :]


def _manifold_basis(rm: RollingModel, q0: np.ndarray, v0: np.ndarray) -> np.ndarray:
    model, data = rm.model, rm.create_data()
    nv = model.nv
    A0 = constraint_matrix(rm, data, q0)
    heights = list(rm.height_rows)

    def rows_times_v0(e: np.ndarray) -> Callable[[float], np.ndarray]:
        return lambda s: constraint_matrix(rm, data, pin.integrate(model, q0, s * e)) @ v0

    dAv = np.column_stack([_richardson(rows_times_v0(e), RICHARDSON_STEP) for e in np.eye(nv)]).reshape(A0.shape[0], nv)
    C = np.vstack([np.hstack([A0[heights], np.zeros((len(heights), nv))]), np.hstack([dAv, A0])])
    _, singular, vt = np.linalg.svd(C)
    rank = int(np.sum(singular > TANGENT_RANK_TOLERANCE * singular[0]))
    return vt[rank:].T.copy()


def linearize(
    rm: RollingModel,
    q0: np.ndarray,
    v0: np.ndarray,
    tau0: np.ndarray | None = None,
    method: str = "richardson",
) -> LinearSystem:
    """The linear system about the steady motion (q0, v0, tau0) (see the module docstring).

    Args:
        rm: The rolling model.
        q0: Configuration on the contact manifold (nq,).
        v0: Velocity in D (nv,).
        tau0: Generalized force holding the steady motion (nv,), default zero.
        method: "richardson" or "polynomial" (the two methods).

    Raises:
        ConstraintError: When (q0, v0, tau0) is not a steady motion.
        ChoiceError: An unknown method.
    """
    if method not in METHODS:
        raise ChoiceError("linearization method", method, METHODS)
    model = rm.model
    nv = model.nv
    tau0 = np.zeros(nv) if tau0 is None else np.asarray(tau0, dtype=float)
    check_state(rm, q=q0, v=v0, tau=tau0)
    q0, v0 = np.asarray(q0, dtype=float), np.asarray(v0, dtype=float)
    if method == "analytic":
        return _linearize_analytic(rm, q0, v0, tau0)
    flow = _flow(rm, q0, v0, kkt=(method == "polynomial"))
    zero = np.zeros(nv)
    residual = flow(zero, zero, tau0)
    scale = 1.0 + float(np.max(np.abs(v0))) ** 2 + float(np.max(np.abs(tau0)))
    if np.max(np.abs(residual)) > STEADY_TOLERANCE * scale:
        raise ConstraintError(
            f"(q0, v0, tau0) is not a steady motion: the co-moving state changes at {np.max(np.abs(residual)):.3g}"
        )

    def along_q(e: np.ndarray) -> Callable[[float], np.ndarray]:
        return lambda s: flow(s * e, zero, tau0)

    def along_v(e: np.ndarray) -> Callable[[float], np.ndarray]:
        return lambda s: flow(zero, s * e, tau0)

    def along_tau(e: np.ndarray) -> Callable[[float], np.ndarray]:
        return lambda s: flow(zero, zero, tau0 + s * e)

    def exact(f: Callable[[float], np.ndarray]) -> np.ndarray:
        return (f(POLYNOMIAL_STEP) - f(-POLYNOMIAL_STEP)) / (2.0 * POLYNOMIAL_STEP)

    columns_q = [_richardson(along_q(e), RICHARDSON_STEP) for e in np.eye(nv)]
    if method == "richardson":
        columns_v = [_richardson(along_v(e), RICHARDSON_STEP) for e in np.eye(nv)]
        columns_tau = [_richardson(along_tau(e), RICHARDSON_STEP) for e in np.eye(nv)]
    else:
        columns_v = [exact(along_v(e)) for e in np.eye(nv)]
        columns_tau = [exact(along_tau(e)) for e in np.eye(nv)]
    A = np.column_stack(columns_q + columns_v)
    B = np.column_stack(columns_tau)
    return LinearSystem(A, B, _manifold_basis(rm, q0, v0), q0, v0, tau0)


def _linearize_analytic(rm: RollingModel, q0: np.ndarray, v0: np.ndarray, tau0: np.ndarray) -> LinearSystem:
    """The linear system with v_dot's derivatives from :func:`acceleration_derivatives`."""
    nv = rm.model.nv
    kinematic = _flow(rm, q0, v0, dynamics=False)
    full = _flow(rm, q0, v0)
    zero = np.zeros(nv)
    residual = full(zero, zero, tau0)
    scale = 1.0 + float(np.max(np.abs(v0))) ** 2 + float(np.max(np.abs(tau0)))
    if np.max(np.abs(residual)) > STEADY_TOLERANCE * scale:
        raise ConstraintError(
            f"(q0, v0, tau0) is not a steady motion: the co-moving state changes at {np.max(np.abs(residual)):.3g}"
        )

    def along_q(e: np.ndarray) -> Callable[[float], np.ndarray]:
        return lambda s: kinematic(s * e, zero, tau0)

    def exact_v(e: np.ndarray) -> np.ndarray:  # the kinematic part is linear in delta_v
        return (kinematic(zero, POLYNOMIAL_STEP * e, tau0) - kinematic(zero, -POLYNOMIAL_STEP * e, tau0)) / (
            2.0 * POLYNOMIAL_STEP
        )

    A = np.column_stack(
        [_richardson(along_q(e), RICHARDSON_STEP) for e in np.eye(nv)] + [exact_v(e) for e in np.eye(nv)]
    )
    dq, dv, dtau = acceleration_derivatives(rm, q0, v0, tau0)
    A[nv:, :nv] += dq
    A[nv:, nv:] += dv
    B = np.vstack([np.zeros((nv, nv)), dtau])
    return LinearSystem(A, B, _manifold_basis(rm, q0, v0), q0, v0, tau0)


__all__ = ["METHODS", "LinearSystem", "acceleration_derivatives", "linearize"]
