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

import math
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from wip_pin.engine.constraints import compute_constraint_matrix, compute_distribution_basis, selection_matrix
from wip_pin.engine.coordinates import Q_ALPHA, V_FORWARD, V_LATERAL, V_PITCH, V_YAW
from wip_pin.engine.model import AXLE_FRAME, WipModel, load_wip
from wip_pin.paper.symbols import cos, sin
from wip_pin.robot.parameters import WipParameters

#: Step of the five-point stencil for dM/dalpha [rad]: truncation ~ h^4/30 |M^(5)|
#: ~ 3e-14, rounding ~ 1.5 eps / h ~ 3e-13, relative to |M|.
PITCH_STENCIL_STEP = 1e-3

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


def rates_matrices(theta: np.ndarray, wheel_angles: str, layout) -> tuple[np.ndarray, np.ndarray]:
    """P(q) (N, 6, 6) with paper rates q_dot = P v, and dP/dtheta (N, 6, 6).

    Same map as :func:`wip_pin.engine.coordinates.rates_matrix`, vectorised.
    """
    n = theta.shape[0]
    c, s = cos(theta), sin(theta)  # np.cos, np.sin; computed once for a read-only theta (symbols.reusing)
    P = np.zeros((n, 6, 6))
    dP = np.zeros((n, 6, 6))
    P[:, 0, V_FORWARD], P[:, 0, V_LATERAL] = c, -s
    P[:, 1, V_FORWARD], P[:, 1, V_LATERAL] = s, c
    dP[:, 0, V_FORWARD], dP[:, 0, V_LATERAL] = -s, -c
    dP[:, 1, V_FORWARD], dP[:, 1, V_LATERAL] = c, -s
    P[:, 2, V_YAW] = 1.0
    P[:, 3, V_PITCH] = 1.0
    for k, index in enumerate(layout.wheel_v):
        P[:, 4 + k, index] = 1.0
        if wheel_angles == "absolute":
            P[:, 4 + k, V_PITCH] = 1.0
    return P, dP


def rates_inverse(theta: np.ndarray, wheel_angles: str, layout) -> np.ndarray:
    """P(q)^{-1} (N, 6, 6): Pinocchio's v from the paper rates, v = P^{-1} q_dot.

    The inverse of :func:`rates_matrices`' P written out (the heading block is
    a rotation, whose inverse is its transpose), which LAPACK's batched
    inverse or solve would compute to rounding at a much higher cost.
    """
    n = theta.shape[0]
    c, s = cos(theta), sin(theta)  # np.cos, np.sin; computed once for a read-only theta (symbols.reusing)
    inverse = np.zeros((n, 6, 6))
    inverse[:, V_FORWARD, 0], inverse[:, V_FORWARD, 1] = c, s
    inverse[:, V_LATERAL, 0], inverse[:, V_LATERAL, 1] = -s, c
    inverse[:, V_YAW, 2] = 1.0
    inverse[:, V_PITCH, 3] = 1.0
    for k, index in enumerate(layout.wheel_v):
        inverse[:, index, 4 + k] = 1.0
        if wheel_angles == "absolute":
            inverse[:, index, 3] = -1.0
    return inverse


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
        model, data = wip.model, wip.data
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
        #: Quantities shared by the contexts of every reading (see context.shared).
        self.shared: dict = {}
        self._accelerations: dict[str, np.ndarray] = {}
        self._reduced_mass: np.ndarray | None = None
        self._energies: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self.kinetic_free = 0.5 * np.einsum("ni,nij,nj->n", sample.v_free, self.M, sample.v_free)
        self.kinetic = 0.5 * np.einsum("ni,nij,nj->n", self.v, self.M, self.v)
        self.generators = compute_distribution_basis(wip, upright, "case2", "absolute")[:, 1:3]
        self.p = np.einsum("ik,nij,nj->nk", self.generators, self.M, self.v)

    def energies_at(
        self, key: str, configurations: np.ndarray, velocities: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Kinetic and potential energy (potential minus upright) at other configurations.

        Used to test the paper's claims of invariance: the entry moves the
        states with the printed group action and Pinocchio evaluates the
        energies there. Cached under ``key``.

        Args:
            key: Cache key.
            configurations: Pinocchio configurations (N, nq).
            velocities: Pinocchio velocities (N, 6).
        """
        if key not in self._energies:
            model, data = self.wip.model, self.wip.data
            n = len(configurations)
            kinetic, potential = np.empty(n), np.empty(n)
            python_energies_loop(model, data, configurations, velocities, (kinetic, potential))
            self._energies[key] = (kinetic, potential - self.potential_upright)
        return self._energies[key]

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
        """A (N, 6) from the projection, for a torque reading."""
        if torque not in self._accelerations:
            S = self.S_body
            if self._reduced_mass is None:
                self._reduced_mass = np.matmul(np.matmul(S.T, self.M), S)  # S^T M S, shared by every torque
            K = self._reduced_mass
            rhs = (self.generalized_force(torque) - self.h) @ S
            nu_dot = np.linalg.solve(K, rhs[..., None])[..., 0]
            self._accelerations[torque] = nu_dot @ S.T
        return self._accelerations[torque]

    def momentum_rates(self, torque: str) -> np.ndarray:
        """(p1_dot, p2_dot) (N, 2) along the true motion: G^T (dM alpha_dot v + M a)."""
        key = ("momentum_rates", torque)
        if key not in self.shared:
            self.shared[key] = self._momentum_rates(torque)
        return self.shared[key]

    def _momentum_rates(self, torque: str) -> np.ndarray:
        a = self.accelerations(torque)
        M_dot_v = np.einsum("nij,nj->ni", self.dM, self.v) * self.alpha_dot[:, None]
        return (M_dot_v + np.einsum("nij,nj->ni", self.M, a)) @ self.generators

    def basis(self, name: str, wheel_angles: str) -> tuple[np.ndarray, np.ndarray]:
        """(S, E) of a basis of D in Pinocchio coordinates (constant)."""
        key = ("basis", name, wheel_angles)
        if key not in self.shared:
            q0 = self.wip.configuration()
            self.shared[key] = (
                compute_distribution_basis(self.wip, q0, name, wheel_angles),
                selection_matrix(self.wip, name, wheel_angles),
            )
        return self.shared[key]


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


def configurations_from_paper(layout, x, y, theta, alpha, phi1, phi2, wheel_angles: str) -> np.ndarray:
    """Pinocchio configurations (N, nq) from paper coordinates (vectorised build_configuration)."""
    n = np.shape(alpha)[0]
    q = np.zeros((n, layout.nq))
    q[:, 0], q[:, 1] = x, y
    q[:, 2], q[:, 3] = np.cos(theta), np.sin(theta)
    q[:, Q_ALPHA] = alpha
    for angle, index, size in zip((phi1, phi2), layout.wheel_q, layout.wheel_nq, strict=True):
        relative = angle - alpha if wheel_angles == "absolute" else angle
        if size == 2:
            q[:, index], q[:, index + 1] = np.cos(relative), np.sin(relative)
        else:
            q[:, index] = relative
    return q


def truth_for(params: WipParameters, sample: StateSample) -> Truth:
    """Load the robot of ``params`` and compute the truth at ``sample``."""
    return Truth(load_wip(params), sample)
