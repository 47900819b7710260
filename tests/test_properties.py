"""Property-based tests (hypothesis) over random valid robots and states.

Robots: :class:`WipParameters` drawn over two to three orders of magnitude
(a 0.2 kg toy to an 80 kg transporter; bodies and wheels are uniform boxes
and discs, so every inertia is physical), and the same robots made
non-symmetric by editing their URDF (products of inertia, COM off the axis,
unequal wheels). States: any position, heading and wheel angles, pitch in
(-1.2, 1.2) rad, velocities of a few units, torques up to the one that holds
the body at 90 degrees.

Properties, each against a second computation: the projection on D agrees
with Pinocchio's KKT solve (and with the fast evaluator of the hot path);
A S = 0 with S of full rank, and the contact points of S nu do not move
(frame Jacobians); S^T M S is symmetric positive definite and gives
Pinocchio's kinetic energy; dE/dt equals the motor power.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from helpers.urdf_edits import with_com_offset, with_products_of_inertia, with_unequal_wheels
from hypothesis import given
from hypothesis import strategies as st

import wip_pin
from wip_pin.robot.parameters import box_inertia, disc_inertia

#: Projection vs KKT solve (and vs the fast evaluator) [-]: measured worst
#: 1.3e-13 over 400 random robots (cond(M) up to 1e6); 1e-10 as in
#: test_dynamics.
KKT_AGREEMENT = 1e-10
#: |A S| relative to |A| |S| [-]: S is solved from [A; E] S = [0; I]
#: (measured 4e-17, rounding).
KERNEL_TOLERANCE = 1e-13
#: Contact-point speeds of v = S nu, relative to |v| [m/s per unit]: the
#: frame Jacobians reproduce A to rounding.
ROLLING_TOLERANCE = 1e-12
#: Smallest singular value of S relative to its largest [-]: S has three
#: independent columns (the bases are unit-scaled, the ratio is ~1e-2 and
#: above for these robots; zero would mean a lost direction).
RANK_FLOOR = 1e-6
#: Symmetry of S^T M S relative to its norm, and agreement of 1/2 nu^T
#: (S^T M S) nu with pin.computeKineticEnergy [-] (measured 2e-16, 9e-16).
SYMMETRY_TOLERANCE = 1e-13
KINETIC_ENERGY_TOLERANCE = 1e-12
#: Step of the fourth-order central difference of dE/dt [s], and its
#: agreement with the motor power relative to the size of the power terms
#: [-] (truncation ~step^4, rounding ~1e-16/step ~ 1e-10).
ENERGY_FD_STEP = 1e-6
ENERGY_RATE_TOLERANCE = 1e-7
#: Relative rounding of one energy evaluation [-] (Pinocchio sums a few tens
#: of terms: ~100 eps); the difference quotient turns it into an absolute
#: error of 1.5 * ENERGY_ROUNDING * |E| / step, which dominates at small rates.
ENERGY_ROUNDING = 1e-13

#: Smallest nonzero velocity drawn [rad/s, m/s]: below it the finite
#: differences above resolve nothing (s v falls under the rounding of q)
#: and energies underflow; a physical state has zero or larger rates.
SMALLEST_RATE = 1e-6

BASES = ("body", "case1", "case2")


def signed(smallest: float, largest: float):
    """Zero, or a number of magnitude in [smallest, largest] of either sign."""
    magnitude = st.floats(smallest, largest)
    return st.one_of(st.just(0.0), magnitude, magnitude.map(lambda x: -x))


#: The rates nu of a state, built once: hypothesis validates a strategy object at its first draw, which cost
#: more than the rest of a state's draws when a new one was built for each rate.
RATES = signed(SMALLEST_RATE, 3.0)


def assert_agree(x, y, scale: float, tolerance: float) -> None:
    """|x - y| <= tolerance * max(|x|, |y|, scale): relative, with a floor at the size of the terms.

    At an equilibrium the result is zero and the two paths give zero and
    rounding of the terms that cancel; ``scale`` is the size of those terms.
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    bound = tolerance * max(float(np.linalg.norm(x)), float(np.linalg.norm(y)), scale)
    assert float(np.linalg.norm(x - y)) <= bound, (x, y, scale)


@st.composite
def parameters(draw) -> wip_pin.WipParameters:
    """A physically valid WIP of any size from a toy to a transporter (SI units)."""
    body_mass = draw(st.floats(0.2, 80.0))
    box = [draw(st.floats(0.03, 1.2)) for _ in range(3)]
    wheel_mass = draw(st.floats(0.05, 10.0))
    radius = draw(st.floats(0.02, 0.4))
    axial, diametral = disc_inertia(wheel_mass, radius, draw(st.floats(0.005, 0.2)))
    return wip_pin.WipParameters(
        body_mass=body_mass,
        com_distance=draw(st.floats(0.02, 1.0)),
        body_inertia=box_inertia(body_mass, *box),
        wheel_mass=wheel_mass,
        wheel_radius=radius,
        wheel_inertia_axial=axial,
        wheel_inertia_diametral=diametral,
        track_width=draw(st.floats(0.05, 1.5)),
        gravity=draw(st.floats(1.0, 25.0)),
    )


#: How a drawn robot is made non-symmetric, if at all (built once, as :data:`RATES`).
ROBOT_KINDS = st.sampled_from(["symmetric", "products_of_inertia", "com_off_axis", "unequal_wheels"])


@st.composite
def robots(draw) -> wip_pin.WipModel:
    """A robot of :func:`parameters`, symmetric or made non-symmetric through its URDF."""
    params = draw(parameters())
    kind = draw(ROBOT_KINDS)
    if kind == "symmetric":
        return wip_pin.load_wip(params)
    if kind == "products_of_inertia":
        rotation = [draw(st.floats(-math.pi, math.pi)) for _ in range(3)]
        return wip_pin.load_wip(with_products_of_inertia(params, rotation))
    if kind == "com_off_axis":
        offset = [draw(st.floats(-0.5, 0.5)) * params.com_distance for _ in range(2)]
        return wip_pin.load_wip(with_com_offset(params, *offset))
    return wip_pin.load_wip(with_unequal_wheels(params, draw(st.floats(0.3, 3.0)), draw(st.floats(0.3, 3.0))))


@st.composite
def states(draw, wip: wip_pin.WipModel):
    """(q, v in D, nu, tau) with torques scaled to the robot's gravity torque."""
    angle = st.floats(-math.pi, math.pi)
    q = wip.configuration(
        x=draw(st.floats(-10.0, 10.0)),
        y=draw(st.floats(-10.0, 10.0)),
        theta=draw(angle),
        alpha=draw(st.floats(-1.2, 1.2)),
        phi_left=draw(angle),
        phi_right=draw(angle),
    )
    nu = np.array([draw(RATES) for _ in range(3)])
    S = wip_pin.compute_distribution_basis(wip, q, "body")
    structure = wip.structure
    gravity_torque = structure.body.mass * wip.gravity * float(np.linalg.norm(structure.body.com))
    tau = np.array([draw(st.floats(-1.0, 1.0)) * gravity_torque for _ in range(2)])
    return q, S @ nu, nu, tau


@st.composite
def robot_states(draw):
    wip = draw(robots())
    return (wip, *draw(states(wip)))


@given(robot_states())
def test_projection_agrees_with_the_kkt_solve_and_the_fast_evaluator(case):
    wip, q, v, nu, tau = case
    projected = wip_pin.compute_constrained_dynamics(wip, q, v, tau)
    a_kkt, lambda_kkt = wip_pin.compute_kkt_dynamics(wip, q, v, tau)
    fast = wip.reduced_dynamics.accelerations(q, nu, tau)
    # sizes of the terms that balance before they cancel (at an equilibrium the results are zero):
    # the weight, the velocity-product forces ~ |M| |v|^2 and the torques [N, N m], and the
    # accelerations they give through M^-1
    M = pin.crba(wip.model, wip.data, q)
    M = np.triu(M) + np.triu(M, 1).T
    weight = sum(inertia.mass for inertia in wip.model.inertias) * wip.gravity
    force_scale = weight + np.linalg.norm(M, 2) * float(v @ v) + float(np.linalg.norm(tau))
    acceleration_scale = force_scale / float(np.linalg.eigvalsh(M)[0])
    assert_agree(projected.a, a_kkt, acceleration_scale, KKT_AGREEMENT)
    assert_agree(projected.multipliers, lambda_kkt, force_scale, KKT_AGREEMENT)
    assert_agree(fast, projected.nu_dot, acceleration_scale, KKT_AGREEMENT)


@given(robot_states())
def test_the_bases_span_the_kernel_of_the_constraints(case):
    wip, q, _, nu, _ = case
    A = wip_pin.compute_constraint_matrix(wip, q)
    for basis in BASES:
        S = wip_pin.compute_distribution_basis(wip, q, basis)
        assert np.linalg.norm(A @ S) <= KERNEL_TOLERANCE * np.linalg.norm(A) * np.linalg.norm(S)
        singular = np.linalg.svd(S, compute_uv=False)
        assert singular[-1] > RANK_FLOOR * singular[0]
        v = S @ nu
        contact = wip_pin.compute_contact_velocities(wip, q, v)  # from frame Jacobians, not from A
        assert float(np.max(np.abs(contact))) <= ROLLING_TOLERANCE * (float(np.linalg.norm(v)) + 1.0)


@given(robot_states())
def test_the_reduced_mass_matrix_is_symmetric_positive_definite(case):
    wip, q, v, nu, _ = case
    for basis in BASES:
        Mr = wip_pin.compute_reduced_mass_matrix(wip, q, basis)
        assert np.linalg.norm(Mr - Mr.T) <= SYMMETRY_TOLERANCE * np.linalg.norm(Mr)
        np.linalg.cholesky(0.5 * (Mr + Mr.T))  # raises LinAlgError unless positive definite
    Mr = wip_pin.compute_reduced_mass_matrix(wip, q, "body")
    kinetic = wip_pin.compute_kinetic_energy(wip, q, v)
    assert kinetic > 0.0 or not np.any(nu)
    assert abs(0.5 * nu @ Mr @ nu - kinetic) <= KINETIC_ENERGY_TOLERANCE * max(kinetic, np.finfo(float).tiny)


@given(robot_states())
def test_energy_rate_equals_motor_power(case):
    """dE/dt = motor power: the constraint forces do no work (any robot, any torque)."""
    wip, q, v, _, tau = case
    a = wip_pin.compute_constrained_dynamics(wip, q, v, tau).a

    def energy(s: float) -> float:
        qs = pin.integrate(wip.model, q, s * v + 0.5 * s * s * a)
        return wip_pin.compute_energy(wip, qs, v + s * a)

    h = ENERGY_FD_STEP  # fourth-order central difference: truncation ~ h^4
    rate = (8.0 * (energy(h) - energy(-h)) - (energy(2.0 * h) - energy(-2.0 * h))) / (12.0 * h)
    power = wip_pin.compute_motor_power(wip, v, tau)
    M = pin.crba(wip.model, wip.data, q)
    potential = abs(wip_pin.compute_potential_energy(wip, q))
    scale = abs(v @ M @ a) + abs(power) + potential * np.linalg.norm(v)
    rounding = 1.5 * ENERGY_ROUNDING * (potential + wip_pin.compute_kinetic_energy(wip, q, v)) / h
    assert abs(rate - power) <= ENERGY_RATE_TOLERANCE * scale + rounding
