r"""The truth side of the paper check: every quantity from Pinocchio, over many states.

Nothing here uses a formula from the paper. Per state, Pinocchio gives the
mass matrix M(q) (``crba``), the bias h(q, v) (``nonLinearEffects``), the
potential energy and, by a five-point stencil of ``crba`` in the pitch, dM/dalpha
(M depends on q only through alpha for a symmetric WIP; the stencil's error
is ~1e-13 relative). The constraints come from the core
(:mod:`wip_pin.engine.constraints`): in Pinocchio's velocity coordinates A is
constant, so each basis S of D is constant and S_dot = 0 (checked by
:class:`wip_pin.engine.dynamics.ReducedDynamics`). Everything else is linear algebra
on these, vectorised over the states:

* accelerations from the projection S^T M S nu_dot = S^T (Q - h), for the
  generalized force Q of each torque reading;
* the Lagrangian L = T - V from Pinocchio's energies, dL/dq_dot = M v mapped
  to the paper's coordinates with P(q)^{-T} (q_dot = P v);
* the Ehresmann connection (Case I: s = (x, y, theta), r = (alpha, phi1,
  phi2)) from the horizontal lifts X_beta = P S_case1 e_beta, and its
  curvature B^b_{beta gamma} = -omega^b([X_beta, X_gamma]) from their Lie
  brackets (the constraint one-forms omega^b = ds^b + A^b_beta dr^beta);
* Case II: the nonholonomic momenta p = G^T M v with G the generators
  (xi_1)_Q, (xi_2)_Q, their rates along the true motion
  p_dot = G^T (dM/dalpha alpha_dot v + M a), the reduced metric restricted to
  D, and from it the nonholonomic connection and Gamma
  (xi + Acal alpha_dot = Gamma p).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from wip_pin.engine.constraints import compute_constraint_matrix, compute_distribution_basis, selection_matrix
from wip_pin.engine.coordinates import Q_ALPHA, V_PITCH
from wip_pin.engine.model import AXLE_FRAME, WipModel, load_wip
from wip_pin.paper.truth.rates import configurations_from_paper
from wip_pin.paper.truth.sample import StateSample
from wip_pin.robot.parameters import WipParameters

#: Step of the five-point stencil for dM/dalpha [rad]: truncation ~ h^4/30 |M^(5)|
#: ~ 3e-14, rounding ~ 1.5 eps / h ~ 3e-13, relative to |M|.
PITCH_STENCIL_STEP = 1e-3


class Truth:
    """Pinocchio quantities at the sampled states, shared by every reading.

    Args:
        wip: The robot (its parameters must be expressible).
        sample: The states.
        constant_constraints: Whether the rolling constraints of ``wip`` are
            already known to be constant (a robot rescaled from one whose are:
            similar robots' constraints differ by their length unit only).
            Otherwise :class:`~wip_pin.engine.dynamics.ReducedDynamics` tests them.
    """

    def __init__(self, wip: WipModel, sample: StateSample, constant_constraints: bool = False):
        self.wip = wip
        self.sample = sample
        model = wip.model
        #: Pinocchio's workspace of this truth (the model's own is shared by its free functions).
        self.data = data = model.createData()
        n = len(sample)
        if constant_constraints:  # the basis ReducedDynamics would take, without its test of A(q)
            self.S_body = compute_distribution_basis(wip, wip.configuration(), "body")
        else:
            self.S_body = wip.reduced_dynamics.S  # checks that A, hence every S, is constant
        self.A_pin = compute_constraint_matrix(wip, wip.configuration())
        configurations = configurations_from_paper(
            wip.layout, sample.x, sample.y, sample.theta, sample.alpha, sample.phi_left, sample.phi_right, "relative"
        )
        self.q = configurations
        self.v = sample.nu @ self.S_body.T
        self.M = np.empty((n, 6, 6))
        self.h = np.empty((n, 6))
        self.gravity_torque = np.empty((n, 6))
        self.potential = np.empty(n)
        self.wheel_centers = np.empty((n, 2, 3))
        self.wheel_center_velocities = np.empty((n, 2, 3))
        self.axle_velocity = np.empty((n, 3))
        left, right = wip.wheel_frames.left, wip.wheel_frames.right
        axle_frame = model.getFrameId(AXLE_FRAME)
        step = PITCH_STENCIL_STEP
        weights = ((-2.0, 1.0), (-1.0, -8.0), (1.0, 8.0), (2.0, -1.0))
        shifted = np.empty((len(weights), n, configurations.shape[1]))
        for k, (offset, _) in enumerate(weights):
            shifted[k] = configurations
            shifted[k][:, Q_ALPHA] += offset * step
        stencil = np.empty((len(weights), n, 6, 6))
        frames = (left, right, axle_frame)
        outputs = (
            self.M,
            self.h,
            self.gravity_torque,
            self.potential,
            self.wheel_centers,
            self.wheel_center_velocities,
            self.axle_velocity,
            stencil,
        )
        python_truth_loop(model, data, self.q, self.v, shifted, frames, outputs)
        # five-point stencil, summed in the order of the weights
        acc = np.zeros((n, 6, 6))
        for (_, weight), M_shifted in zip(weights, stencil, strict=True):
            acc += weight * M_shifted
        self.dM = acc / (12.0 * step)
        upright = wip.configuration()
        self.potential_upright = float(pin.computePotentialEnergy(model, data, upright))
        self.V = self.potential - self.potential_upright
        self.B = wip.actuation_matrix()
        self.alpha = sample.alpha
        self.alpha_dot = sample.nu[:, 0]
        self.kinetic_free = 0.5 * np.einsum("ni,nij,nj->n", sample.v_free, self.M, sample.v_free)
        self.kinetic = 0.5 * np.einsum("ni,nij,nj->n", self.v, self.M, self.v)
        self.generators = compute_distribution_basis(wip, upright, "case2", "absolute")[:, 1:3]
        self.p = np.einsum("ik,nij,nj->nk", self.generators, self.M, self.v)

    def energies_at(self, configurations: np.ndarray, velocities: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Kinetic and potential energy (potential minus upright) at other configurations.

        Used to test the paper's claims of invariance: the states are moved
        with the printed group action and Pinocchio evaluates the energies there.

        Args:
            configurations: Pinocchio configurations (N, nq).
            velocities: Pinocchio velocities (N, 6).
        """
        model, data = self.wip.model, self.data
        n = len(configurations)
        kinetic, potential = np.empty(n), np.empty(n)
        python_energies_loop(model, data, configurations, velocities, (kinetic, potential))
        return kinetic, potential - self.potential_upright

    def generalized_force(self, torque: str) -> np.ndarray:
        """Q (N, 6) in Pinocchio coordinates for a torque reading."""
        n = len(self.sample)
        if torque == "zero":
            return np.zeros((n, 6))
        Q = self.sample.tau @ self.B.T
        if torque == "random-no-reaction":
            Q[:, V_PITCH] += self.sample.tau.sum(axis=1)
        return Q

    def torques(self, torque: str) -> np.ndarray:
        """Motor torques (N, 2) applied under a torque reading."""
        return np.zeros_like(self.sample.tau) if torque == "zero" else self.sample.tau

    def accelerations(self, torque: str) -> np.ndarray:
        """A (N, 6) from the projection S^T M S nu_dot = S^T (Q - h), for a torque reading."""
        S = self.S_body
        K = np.matmul(np.matmul(S.T, self.M), S)
        rhs = (self.generalized_force(torque) - self.h) @ S
        nu_dot = np.linalg.solve(K, rhs[..., None])[..., 0]
        return nu_dot @ S.T

    def momentum_rates(self, accelerations: np.ndarray) -> np.ndarray:
        """(p1_dot, p2_dot) (N, 2) along the motion of ``accelerations`` (N, 6): G^T (dM alpha_dot v + M a)."""
        M_dot_v = np.einsum("nij,nj->ni", self.dM, self.v) * self.alpha_dot[:, None]
        return (M_dot_v + np.einsum("nij,nj->ni", self.M, accelerations)) @ self.generators

    def basis(self, name: str, wheel_angles: str) -> tuple[np.ndarray, np.ndarray]:
        """(S, E) of a basis of D in Pinocchio coordinates (constant): v = S nu, nu = E v."""
        q0 = self.wip.configuration()
        return (
            compute_distribution_basis(self.wip, q0, name, wheel_angles),
            selection_matrix(self.wip, name, wheel_angles),
        )


def python_truth_loop(model, data, configurations, velocities, shifted, frames, outputs) -> None:
    """The per-state Pinocchio calls of :class:`Truth` through the bindings, into ``outputs``.

    ``outputs`` = (M, h, gravity_torque, potential, wheel_centers,
    wheel_center_velocities, axle_velocity, stencil), shaped as in
    ``Truth``.
    """
    left, right, axle_frame = frames
    M, h, gravity_torque, energy, centers, center_velocities, axle_velocity, stencil = outputs
    n = len(configurations)
    world = pin.LOCAL_WORLD_ALIGNED
    crba, nle, gravity = pin.crba, pin.nonLinearEffects, pin.computeGeneralizedGravity
    kinematics, potential = pin.forwardKinematics, pin.computePotentialEnergy
    frame_placement, frame_velocity = pin.updateFramePlacement, pin.getFrameVelocity
    # plain names and lists of rows: the loop body is Pinocchio calls and stores only
    q_rows, v_rows = list(configurations), list(velocities)
    shifted_rows = [list(qs) for qs in shifted]
    stencil_rows = list(stencil)
    for i in range(n):
        qi, vi = q_rows[i], v_rows[i]
        M[i] = crba(model, data, qi)
        h[i] = nle(model, data, qi, vi)
        gravity_torque[i] = gravity(model, data, qi)
        kinematics(model, data, qi, vi)
        energy[i] = potential(model, data)  # at the placements of this forward kinematics
        center = centers[i]
        center[0] = frame_placement(model, data, left).translation
        center[1] = frame_placement(model, data, right).translation
        center_velocity = center_velocities[i]
        center_velocity[0] = frame_velocity(model, data, left, world).linear
        center_velocity[1] = frame_velocity(model, data, right, world).linear
        axle_velocity[i] = frame_velocity(model, data, axle_frame, world).linear
        for rows, out in zip(shifted_rows, stencil_rows, strict=True):
            out[i] = crba(model, data, rows[i])


def python_energies_loop(model, data, configurations, velocities, outputs) -> None:
    """Kinetic and potential energy per state through the bindings, into ``outputs`` = (kinetic, potential)."""
    kinetic, potential = outputs
    kinematics, kinetic_energy, potential_energy = (
        pin.forwardKinematics,
        pin.computeKineticEnergy,
        pin.computePotentialEnergy,
    )
    # one forward kinematics per state; both energies read its placements and velocities
    for i, (q, v) in enumerate(zip(list(configurations), list(velocities), strict=True)):
        kinematics(model, data, q, v)
        kinetic[i] = kinetic_energy(model, data)
        potential[i] = potential_energy(model, data)


def truth_for(params: WipParameters, sample: StateSample) -> Truth:
    """Load the robot of ``params`` and compute the truth at ``sample``."""
    return Truth(load_wip(params), sample)
