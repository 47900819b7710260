r"""The quantities a printed equation sees, under one reading.

A :class:`Context` holds, as arrays over the sampled states, the paper's
symbols evaluated under a reading (parameters with d read as the full or
half track, coordinates and their rates with absolute or relative wheel
angles, the torques of the torque reading) next to the truth from
:class:`~wip_pin.paper.truth.Truth` expressed in the same coordinates
(attributes prefixed ``true_``). Entries read only these attributes.

Symbols (N-arrays unless noted):

* parameters (floats): ``m_b, m_W, b, r, d, I_Bxx, I_Byy, I_Bzz, I_Wyy,
  I_Wzz, g``;
* Case I coordinates: ``x, y, theta, alpha, phi1, phi2`` and ``*dot``,
  ``*ddot`` (the true motion through the sampled state);
* Case II: ``phi = (phi1 + phi2)/2`` (``phidot``, ``phiddot``), body
  velocity ``xi1..xi4`` = (forward, lateral, yaw rate, phidot);
* inputs: ``tau1, tau2`` (left, right motor torque);
* a velocity off the constraint (``*_f``: 6-D Case I) and one of the 5-D
  Case II space (``*_w``), for identities that hold on all of TQ.
"""

from __future__ import annotations

import numpy as np

from wip_pin.engine.coordinates import V_FORWARD, V_LATERAL, V_PITCH, V_YAW
from wip_pin.paper.readings import Reading
from wip_pin.paper.symbols import read_only
from wip_pin.paper.truth import Truth, rates_inverse, rates_matrices

#: Reading fields each shared property depends on (filled by :func:`shared`), so
#: that the check knows which readings an entry reading that property depends on.
SHARED_DEPENDENCIES: dict[str, tuple[str, ...]] = {}


def shared(*depends_on: str):
    """A read-only property computed once per truth and per value of the named reading fields.

    Twelve readings share one :class:`Truth`; what depends only on the wheel
    angles (say) is computed twice, not twelve times.
    """

    def decorate(fn):
        name = fn.__name__
        SHARED_DEPENDENCIES[name] = depends_on

        def get(self):
            key = (name, *(getattr(self.reading, field) for field in depends_on))
            cache = self.truth.shared
            if key not in cache:
                cache[key] = fn(self)
            return cache[key]

        get.__doc__ = fn.__doc__
        return property(get)

    return decorate


class Context:
    """Paper symbols and Pinocchio truth at the sampled states, for one reading."""

    def __init__(self, truth: Truth, reading: Reading):
        self.truth = truth
        self.reading = reading
        #: Cache of the paper's expressions (see symbols.memo). They depend only on
        #: the parameters (d by the track reading) and the sampled configuration,
        #: so the readings with one track share it.
        self.memo: dict = truth.shared.setdefault(("memo", reading.track), {})
        #: Cache of the paper's expressions of the velocities too (see symbols.memo_velocities),
        #: shared by the readings with one track and one wheel-angle convention.
        self.velocity_memo: dict = truth.shared.setdefault(("velocity_memo", reading.track, reading.wheel_angles), {})
        params = truth.wip.params
        track = truth.wip.track_width
        self.r = truth.wip.wheel_radius
        self.d = track if reading.track == "full" else track / 2.0
        if params is not None:  # the paper's robot symbols exist only for a robot WipParameters expresses
            self.m_b = params.body_mass
            self.m_W = params.wheel_mass
            self.b = params.com_distance
            self.I_Bxx, self.I_Byy, self.I_Bzz = params.body_inertia
            self.I_Wyy = params.wheel_inertia_axial
            self.I_Wzz = params.wheel_inertia_diametral
            self.g = params.gravity
            self.m_total = params.total_mass
        sample = truth.sample
        _, length_unit, time_unit = sample.units
        #: Unit rate [1/s] and unit speed [m/s] in this sample's units (difference steps).
        self.rate_unit = 1.0 / time_unit
        self.speed_unit = length_unit / time_unit
        qdot, qddot = self._rates, self._accelerations
        self.x, self.y, self.theta, self.alpha = self._coordinates
        self.phi1, self.phi2 = self._wheel_angles
        (self.xdot, self.ydot, self.thetadot, self.alphadot, self.phi1dot, self.phi2dot) = qdot.T
        (self.xddot, self.yddot, self.thetaddot, self.alphaddot, self.phi1ddot, self.phi2ddot) = qddot.T
        self.qdot, self.qddot = qdot, qddot
        self.phi = 0.5 * (self.phi1 + self.phi2)
        self.phidot = 0.5 * (self.phi1dot + self.phi2dot)
        self.phiddot = 0.5 * (self.phi1ddot + self.phi2ddot)
        v = truth.v
        self.xi1, self.xi2, self.xi3, self.xi4 = v[:, V_FORWARD], v[:, V_LATERAL], v[:, V_YAW], self.phidot
        tau = truth.torques(reading.torque)
        self.tau1, self.tau2 = tau[:, 0], tau[:, 1]
        free = self._free_rates
        (self.xdot_f, self.ydot_f, self.thetadot_f, self.alphadot_f, self.phi1dot_f, self.phi2dot_f) = free.T
        self.qdot_f = free

    @shared()
    def _coordinates(self):
        """(x, y, theta, alpha), read-only: the paper's sin and cos are computed once for each (symbols.reusing)."""
        sample = self.truth.sample
        return tuple(read_only(value) for value in (sample.x, sample.y, sample.theta, sample.alpha))

    @shared("wheel_angles")
    def _wheel_angles(self):
        """(phi1, phi2) in this reading's convention, read-only like the other coordinates."""
        sample = self.truth.sample
        phi_l, phi_r = (sample.phi_left, sample.phi_right)
        if self.reading.wheel_angles == "absolute":
            phi_l, phi_r = sample.alpha + phi_l, sample.alpha + phi_r
        return read_only(phi_l), read_only(phi_r)

    @shared("wheel_angles")
    def _rates_matrices(self):
        theta = self._coordinates[2]  # read-only: its sin and cos are the formulas' (symbols.reusing)
        return rates_matrices(theta, self.reading.wheel_angles, self.truth.wip.layout)

    @property
    def P(self) -> np.ndarray:
        """P (N, 6, 6): paper rates q_dot = P v."""
        return self._rates_matrices[0]

    @property
    def dP(self) -> np.ndarray:
        """dP/dtheta (N, 6, 6)."""
        return self._rates_matrices[1]

    @shared("wheel_angles")
    def P_inv(self):
        """P^{-1} (N, 6, 6)."""
        return rates_inverse(self._coordinates[2], self.reading.wheel_angles, self.truth.wip.layout)

    @shared("wheel_angles")
    def _rates(self):
        return np.matmul(self.P, self.truth.v[..., None])[..., 0]

    @shared("wheel_angles")
    def _free_rates(self):
        return np.matmul(self.P, self.truth.sample.v_free[..., None])[..., 0]

    @shared()
    def _rates_drift(self):
        """theta_dot dP/dtheta v (N, 6): the same for every reading (dP has no wheel-angle entries)."""
        v = self.truth.v
        theta_dot = v[:, V_YAW]
        return theta_dot[:, None] * np.matmul(self.dP, v[..., None])[..., 0]

    @shared("wheel_angles", "torque")
    def _accelerations(self):
        a = self.truth.accelerations(self.reading.torque)
        return np.matmul(self.P, a[..., None])[..., 0] + self._rates_drift

    # -- truth in the paper's coordinates --------------------------------------

    def covector(self, pin_covector: np.ndarray) -> np.ndarray:
        """Map a covector (N, 6) from Pinocchio's to the paper's coordinates: P^{-T} c."""
        return np.matmul(np.swapaxes(self.P_inv, 1, 2), pin_covector[..., None])[..., 0]

    @shared()
    def true_lagrangian_free(self) -> np.ndarray:
        """L(q, q_dot_f) - L(q_upright, 0) from Pinocchio's T and V [J]."""
        return self.truth.kinetic_free - self.truth.V

    @shared()
    def true_lagrangian(self) -> np.ndarray:
        """L at the sampled state in D, minus its upright rest value [J]."""
        return self.truth.kinetic - self.truth.V

    @shared()
    def true_wheel_velocities(self) -> np.ndarray:
        """World velocity (N, 2, 3) of the left and right wheel centres (Pinocchio) [m/s]."""
        return self.truth.wheel_center_velocities

    @shared()
    def true_contact_points(self) -> np.ndarray:
        """World position (N, 2, 3) of the left and right contact points [m]."""
        return self.truth.wheel_centers - np.array([0.0, 0.0, self.truth.wip.wheel_radius])

    @shared("wheel_angles")
    def true_dV_dq(self) -> np.ndarray:
        """dV/dq (N, 6) in paper coordinates, from Pinocchio's generalized gravity."""
        return self.covector(self.truth.gravity_torque)

    @shared("wheel_angles")
    def true_dL_dqdot(self) -> np.ndarray:
        """dL/dq_dot at the state in D (N, 6), paper coordinates: P^{-T} M v."""
        return self.covector(np.einsum("nij,nj->ni", self.truth.M, self.truth.v))

    @shared("wheel_angles")
    def true_dL_dqdot_free(self) -> np.ndarray:
        """dL/dq_dot at the free velocity (N, 6), paper coordinates."""
        return self.covector(np.einsum("nij,nj->ni", self.truth.M, self.truth.sample.v_free))

    @shared("wheel_angles", "torque")
    def true_generalized_force(self) -> np.ndarray:
        """The motor torques' generalized force (N, 6), paper coordinates."""
        return self.covector(self.truth.generalized_force(self.reading.torque))

    @shared("wheel_angles")
    def true_constraint_forms(self) -> np.ndarray:
        """Rolling constraint one-forms (N, 3, 6) in paper coordinates: A_pin P^{-1}."""
        return np.matmul(self.truth.A_pin, self.P_inv)  # (3, 6) x (N, 6, 6): einsum is 5x slower, same values

    def case_basis(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(S, E) of a basis of D for this reading's wheel angles."""
        return self.truth.basis(name, self.reading.wheel_angles)

    @shared("wheel_angles")
    def true_horizontal_lifts(self) -> np.ndarray:
        """X_beta = P S_case1 e_beta (N, 6, 3): the lifts of d/dalpha, d/dphi1, d/dphi2."""
        S1, _ = self.case_basis("case1")
        return np.matmul(self.P, S1)  # (N, 6, 6) x (6, 3): einsum is 4x slower, same values

    @shared("wheel_angles")
    def true_ehresmann(self) -> np.ndarray:
        """A^a_beta (N, 3, 3): rows (x, y, theta), columns (alpha, phi1, phi2); s_dot = -A r_dot."""
        return -self.true_horizontal_lifts[:, 0:3, :]

    @shared("wheel_angles")
    def true_curvature(self) -> np.ndarray:
        r"""B^b_{beta gamma} (N, 3, 3, 3) = omega^b([X_beta, X_gamma]).

        The curvature of the constraint one-forms omega^b = ds^b + A^b_beta
        dr^beta, from the Lie bracket of the horizontal lifts, in the sign
        convention of Bloch et al. (B = -d omega on horizontal vectors), the
        one the paper's eq:2:1-3 are written in. The lifts depend on q only
        through theta (P(theta), S constant), so
        [X_beta, X_gamma]^b = dX_gamma^b/dtheta X_beta^theta - dX_beta^b/dtheta X_gamma^theta.
        """
        X = self.true_horizontal_lifts
        # states last, so that the products run along the states (3x faster than along axes of 3)
        dX = np.ascontiguousarray(np.moveaxis(self.true_horizontal_lifts_theta_derivative[:, 0:3, :], 0, -1))
        theta_part = np.ascontiguousarray(X[:, 2, :].T)  # (3, N): theta component of each lift
        # lie[a, b, g, n] = dX[a, g, n] X^theta[b, n] - dX[a, b, n] X^theta[g, n] (one product each)
        lie = dX[:, None, :, :] * theta_part[None, :, None, :] - dX[:, :, None, :] * theta_part[None, None, :, :]
        return np.moveaxis(lie, -1, 0)  # (N, 3, 3, 3), a view of the states-last array

    @shared("wheel_angles")
    def true_horizontal_lifts_theta_derivative(self) -> np.ndarray:
        """dX_beta/dtheta = dP/dtheta S_case1 e_beta (N, 6, 3): the lifts depend on q through theta only."""
        S1, _ = self.case_basis("case1")
        return np.matmul(self.dP, S1)  # (N, 6, 6) x (6, 3): einsum is 4x slower, same values

    def metric(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(K, dK/dalpha, nu) of the metric restricted to D in a basis (see :meth:`reduced`)."""
        return self.reduced(name)[:3]

    def reduced(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(K, dK/dalpha, nu, nu_dot) of the metric restricted to D in a basis.

        K = S^T M S (N, 3, 3); nu = E v; nu_dot = E a (E constant).
        """
        truth = self.truth
        conv, torque = self.reading.wheel_angles, self.reading.torque
        key = ("reduced", name, conv)
        if key not in truth.shared:
            S, E = self.case_basis(name)
            truth.shared[key] = (
                np.matmul(np.matmul(S.T, truth.M), S),
                np.matmul(np.matmul(S.T, truth.dM), S),
                truth.v @ E.T,
            )
        K, dK, nu = truth.shared[key]
        rate_key = ("reduced_rate", name, conv, torque)
        if rate_key not in truth.shared:
            _, E = self.case_basis(name)
            truth.shared[rate_key] = truth.accelerations(torque) @ E.T
        return K, dK, nu, truth.shared[rate_key]

    @shared()
    def true_p(self) -> np.ndarray:
        """(p1, p2) (N, 2) = <dL/dq_dot, (xi_i)_Q>, Pinocchio."""
        return self.truth.p

    @shared("torque")
    def true_pdot(self) -> np.ndarray:
        """(p1_dot, p2_dot) (N, 2) along the true motion under this torque reading."""
        return self.truth.momentum_rates(self.reading.torque)

    @shared("wheel_angles")
    def case2_embedding(self) -> np.ndarray:
        r"""W (6, 5): Pinocchio v from (alpha_dot, xi1, xi2, xi3, xi4) on the 5-D Case II space.

        xi1, xi2 move the axle midpoint (wheel angles of this reading held), xi3
        turns about it with phi fixed (wheels counter-rotating as the holonomic
        yaw relation of D demands: the case2 basis column of theta_dot), xi4
        turns both wheels, alpha_dot pitches with this reading's wheel angles held.
        """
        S2, _ = self.truth.basis("case2", "absolute")
        left, right = self.truth.wip.layout.wheel_v
        W = np.zeros((6, 5))
        W[V_PITCH, 0] = 1.0
        if self.reading.wheel_angles == "absolute":
            W[left, 0] = W[right, 0] = -1.0
        W[V_FORWARD, 1] = 1.0
        W[V_LATERAL, 2] = 1.0
        W[:, 3] = S2[:, 2]
        W[left, 4] = W[right, 4] = 1.0
        return W

    @shared("wheel_angles")
    def case2_metric(self) -> np.ndarray:
        """W^T M W (N, 5, 5): kinetic energy on the Case II space."""
        W = self.case2_embedding
        return np.matmul(np.matmul(W.T, self.truth.M), W)

    @shared("wheel_angles")
    def true_dl_dxi(self) -> np.ndarray:
        """dl/dxi (N, 4) at the state in D: derivative of the reduced Lagrangian."""
        w = np.column_stack([self.alphadot, self.xi1, self.xi2, self.xi3, self.xi4])
        return np.einsum("nab,nb->na", self.case2_metric, w)[:, 1:5]

    @shared("wheel_angles")
    def true_dl_dw_free(self) -> np.ndarray:
        """W^T M W w (N, 5) at the sample's Case II velocity w_free: dL/d(alpha_dot, xi1, xi2, xi3, xi4) there."""
        return np.einsum("nab,nb->na", self.case2_metric, self.truth.sample.w_free)

    @shared("wheel_angles")
    def true_lagrangian_free_five(self) -> np.ndarray:
        """Pinocchio's L at the sample's Case II velocity w_free, minus its rest value [J]."""
        from wip_pin.paper.entries_momentum import _true_lagrangian_five

        return _true_lagrangian_five(self, self.truth.sample.w_free)

    @shared("wheel_angles")
    def true_dL_dqdot_free_five(self) -> tuple[np.ndarray, ...]:
        """Pinocchio's dL/dq_dot on the 5-D space at w_free (see entries_momentum._true_dL_dqdot_five)."""
        from wip_pin.paper.entries_momentum import _true_dL_dqdot_five

        return _true_dL_dqdot_five(self)

    @shared("wheel_angles")
    def true_connection(self) -> tuple[np.ndarray, np.ndarray]:
        r"""(Acal (N, 4), Gamma (N, 4, 2)) with xi + Acal alpha_dot = Gamma p on D.

        From the metric restricted to D in the case2 basis nu = (alpha_dot,
        phi_dot, theta_dot): p = K[1:3] nu, so (phi_dot, theta_dot) =
        K_gg^{-1} (p - K_ga alpha_dot), and xi = Xi nu.
        """
        K, _, _ = self.metric("case2")
        S2, _ = self.case_basis("case2")
        Xi = np.zeros((4, 3))
        Xi[0:3, :] = S2[[V_FORWARD, V_LATERAL, V_YAW], :]
        Xi[3, 1] = 1.0
        K_gg = K[:, 1:3, 1:3]
        K_ga = K[:, 1:3, 0]
        K_gg_inv = np.linalg.inv(K_gg)
        Gamma = np.matmul(Xi[:, 1:3], K_gg_inv)  # (4, 2) x (N, 2, 2): einsum is slower, same values
        Acal = np.einsum("nig,ng->ni", Gamma, K_ga) - Xi[None, :, 0]
        return Acal, Gamma

    @shared()
    def moved_by_g1(self):
        """Energies and constrained velocity after the printed SE(2) action (Case I).

        The moved state is one physical state whichever wheel-angle convention it
        was computed in, so both conventions share it.
        """
        from wip_pin.paper.entries_symmetry import moved_energies

        return moved_energies(self, False)

    @shared()
    def moved_by_g2(self):
        """Energies and constrained velocity after the printed SE(2) x S^1 action (Case II)."""
        from wip_pin.paper.entries_symmetry import moved_energies

        return moved_energies(self, True)

    @shared("wheel_angles")
    def true_generators_5d(self):
        """(xi_1)_Q, (xi_2)_Q from Pinocchio as 5-D paper rates (see entries_symmetry._true_generators_5d)."""
        from wip_pin.paper.entries_symmetry import _true_generators_5d

        return _true_generators_5d(self)

    @shared("wheel_angles")
    def true_orbit_intersection_case1(self):
        """dim(D n span{d/dx, d/dy, d/dtheta}) (N,) from Pinocchio's D."""
        from wip_pin.paper.entries_symmetry import _intersection_dimension

        return _intersection_dimension(self.true_horizontal_lifts, (0, 1, 2)).astype(float)

    @shared("wheel_angles")
    def true_yaw_inertia(self):
        """d^2 T / d theta_dot^2 (N,) in the paper's coordinates: column theta of P^{-1}, through M."""
        column = self.P_inv[:, :, 2]
        return np.einsum("ni,nij,nj->n", column, self.truth.M, column)

    @shared("wheel_angles")
    def true_shape_terms(self):
        """Pinocchio's l_c(alpha, alpha_dot, p) pieces for the shape equations (see entries_reduced)."""
        from wip_pin.paper.entries_reduced import true_shape_pieces

        return true_shape_pieces(self)

    @shared("wheel_angles")
    def true_reduced_el_motion_pieces(self):
        """The torque-independent pieces of eq:2:1-3 (see entries_section2.reduced_el_motion_pieces)."""
        from wip_pin.paper.entries_section2 import reduced_el_motion_pieces

        return reduced_el_motion_pieces(self)

    @shared("wheel_angles", "torque")
    def true_reduced_el_pieces(self):
        """Pinocchio's pieces of eq:2:1-3 (see entries_section2.reduced_el_pieces)."""
        from wip_pin.paper.entries_section2 import reduced_el_pieces

        return reduced_el_pieces(self)

    @shared("wheel_angles")
    def true_moment_pairings(self):
        """<dl/dxi, [xi, e_k(r)]> (N, 2) (see entries_appendix)."""
        from wip_pin.paper.entries_appendix import moment_pairings

        return moment_pairings(self)
