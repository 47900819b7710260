"""TIAGo's differential-drive base and the Upkie wheeled biped through the general rolling engine."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import brentq

from wip_pin.engine.rolling import (
    compute_contact_heights,
    constraint_matrix,
    distribution_basis,
    forward_dynamics,
    kkt_forward_dynamics,
    project_to_manifold,
    simulate,
)
from wip_pin.engine.rolling.examples import load_tiago, load_upkie
from wip_pin.engine.rolling.model import starting_configuration

#: Differential-drive kinematics and the two dynamics paths agree to rounding [-].
KINEMATICS_ROUNDING = 1e-12
TWO_PATHS_AGREEMENT = 1e-10
#: Contact heights and contact-point speeds on the manifold [m], [m/s].
HEIGHT_ERROR = 1e-10
SPEED_ERROR = 1e-10
#: PD gains holding Upkie's legs [N m/rad], [N m s/rad].
KP, KD = 20.0, 1.0
#: Upkie's crouch: hip and knee angles [rad] (the knee bends twice the hip, the wheel under the hip).
HIP, KNEE = 0.4, -0.8
#: Wheel torque per metre (and per m/s) of the centre of mass ahead of the axle [N m/m], [N m s/m]:
#: above m g r / l (~7 for Upkie) the wheels roll under the falling mass.
BALANCE_STIFFNESS, BALANCE_DAMPING = 30.0, 5.0
#: DOP853 tolerances of the Upkie run [-]: the projection keeps the manifold; no energy is checked.
RUN_TOLERANCE = 1e-10


@pytest.fixture(scope="module")
def tiago():
    return load_tiago()


def test_tiago_has_rank_three_and_the_differential_drive_kinematics(tiago):
    model = tiago.model
    assert tiago.rank == 3
    assert tiago.dimension_of_D == model.nv - 3
    assert [label for label, _ in tiago.rows.dropped] == [
        "wheel_left_link height",
        "wheel_right_link height",
        "wheel_right_link lateral",
    ]
    data = tiago.create_data()
    left, right = (model.joints[w.joint_id].idx_v for w in tiago.wheels)
    pin.framesForwardKinematics(model, data.data, pin.neutral(model))
    track = float(
        np.linalg.norm(
            data.data.oMf[tiago.wheels[0].frame_id].translation - data.data.oMf[tiago.wheels[1].frame_id].translation
        )
    )
    r = tiago.wheels[0].radius
    rng = np.random.default_rng(11)
    for _ in range(10):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        S = distribution_basis(tiago, data, q)
        v = S @ rng.normal(size=S.shape[1])
        forward, lateral, yaw_rate = v[0], v[1], v[2]  # the planar joint's velocity, in its own frame
        # both wheel axles point to +y (left of the base): forward rolling turns them positively
        assert forward == pytest.approx(r * (v[left] + v[right]) / 2.0, abs=KINEMATICS_ROUNDING)
        assert yaw_rate == pytest.approx(r * (v[right] - v[left]) / track, abs=KINEMATICS_ROUNDING)
        assert abs(lateral) < KINEMATICS_ROUNDING
        tau = rng.normal(size=model.nv)
        projected = forward_dynamics(tiago, data, q, v, tau)
        kkt, _ = kkt_forward_dynamics(tiago, data, q, v, tau)
        assert np.max(np.abs(projected - kkt)) <= TWO_PATHS_AGREEMENT * np.max(np.abs(kkt))


@pytest.mark.parametrize(("legs", "rank", "dimension"), [("locked", 5, 3), ("free", 6, 6)])
def test_upkie_rank_and_D_are_explained(legs, rank, dimension):
    """Locked legs: a WIP on a free-flyer (coaxial wheels share their lateral row). Free legs: six rows."""
    rm = load_upkie(legs)
    assert rm.rank == rank
    assert rm.dimension_of_D == dimension
    if legs == "locked":
        assert rm.rows.dropped == (
            ("right_wheel_tire lateral", "dependent on left_wheel_tire lateral on the contact manifold"),
        )
    else:
        assert rm.rows.dropped == ()
    data = rm.create_data()
    rng = np.random.default_rng(12)
    for _ in range(10):
        q = project_to_manifold(
            rm,
            data,
            pin.integrate(rm.model, starting_configuration(rm.model, rm.wheels), 0.3 * rng.normal(size=rm.model.nv)),
        )
        S = distribution_basis(rm, data, q)
        v = S @ rng.normal(size=S.shape[1])
        tau = rng.normal(size=rm.model.nv)
        projected = forward_dynamics(rm, data, q, v, tau)
        kkt, _ = kkt_forward_dynamics(rm, data, q, v, tau)
        assert np.max(np.abs(projected - kkt)) <= TWO_PATHS_AGREEMENT * np.max(np.abs(kkt))


def _crouched_balance(rm):
    """Upkie crouched, its centre of mass above the wheel axle (pitched about the axle), at rest."""
    model, data = rm.model, rm.create_data()
    q = starting_configuration(model, rm.wheels)
    for side in ("left", "right"):
        q[model.joints[model.getJointId(f"{side}_hip")].idx_q] = HIP
        q[model.joints[model.getJointId(f"{side}_knee")].idx_q] = KNEE

    def pitched(angle):
        turned = q.copy()
        placement = pin.XYZQUATToSE3(q[:7])
        turned[:7] = pin.SE3ToXYZQUAT(
            pin.SE3(pin.exp3(np.array([0.0, angle, 0.0])) @ placement.rotation, placement.translation)
        )
        return project_to_manifold(rm, data, turned)

    def com_ahead_of_axle(angle):
        qp = pitched(angle)
        com = pin.centerOfMass(model, data.data, qp)
        pin.framesForwardKinematics(model, data.data, qp)
        return com[0] - np.mean([data.data.oMf[w.frame_id].translation[0] for w in rm.wheels])

    return pitched(brentq(com_ahead_of_axle, -0.5, 0.5, xtol=1e-14))


def _com_ahead_of_axle(rm, data, q, v):
    """(x of the centre of mass - x of the wheel centres, its rate) [m], [m/s]."""
    model = rm.model
    com = pin.centerOfMass(model, data.data, q, v)
    com_rate = data.data.vcom[0]
    pin.forwardKinematics(model, data.data, q, v)
    pin.updateFramePlacements(model, data.data)
    centres = [data.data.oMf[w.frame_id].translation[0] for w in rm.wheels]
    rates = [pin.getFrameVelocity(model, data.data, w.frame_id, pin.LOCAL_WORLD_ALIGNED).linear[0] for w in rm.wheels]
    return com[0] - np.mean(centres), com_rate[0] - np.mean(rates)


@pytest.mark.slow
def test_upkie_legs_held_by_a_pd_stays_on_the_contact_manifold():
    """5 s with the legs held by a PD and the wheels balancing (the body's pitch is unstable)."""
    rm = load_upkie("free")
    model = rm.model
    q0 = _crouched_balance(rm)
    legs = [model.getJointId(f"{side}_{joint}") for side in ("left", "right") for joint in ("hip", "knee")]
    iq = [model.joints[j].idx_q for j in legs]
    iv = [model.joints[j].idx_v for j in legs]
    wheels = [model.joints[w.joint_id].idx_v for w in rm.wheels]
    data = rm.create_data()
    # feed-forward: the leg torques that hold the crouch at rest (the statics of the constrained robot)
    A = constraint_matrix(rm, data, q0)
    gravity = pin.computeGeneralizedGravity(model, data.data, q0)
    actuation = np.zeros((model.nv, len(iv)))
    actuation[iv, range(len(iv))] = 1.0
    solution, *_ = np.linalg.lstsq(np.hstack([actuation, A.T]), gravity, rcond=None)
    feed_forward = actuation @ solution[: len(iv)]
    reference = q0[iq]
    S = distribution_basis(rm, data, q0)
    held = list(range(6)) + iv  # the root moving forward at 1 m/s, the legs still: the wheels roll
    forward = S @ np.linalg.lstsq(S[held], np.eye(len(held))[0], rcond=None)[0]
    assert np.all(np.abs(forward[wheels]) > 1.0)  # about 1 / r: well away from a sign flip
    signs = np.sign(forward[wheels])

    def torque(t, q, v):
        tau = feed_forward.copy()
        tau[iv] += KP * (reference - q[iq]) - KD * v[iv]
        ahead, rate = _com_ahead_of_axle(rm, data, q, v)
        tau[wheels] = signs * (BALANCE_STIFFNESS * ahead + BALANCE_DAMPING * rate)  # roll under the mass
        return tau

    rng = np.random.default_rng(13)
    v0 = S @ (0.05 * rng.normal(size=S.shape[1]))
    run = simulate(rm, q0, v0, duration=5.0, dt=0.1, torque=torque, rtol=RUN_TOLERANCE, atol=RUN_TOLERANCE)
    heights = np.array([compute_contact_heights(model, data.data, rm.wheels, q) for q in run.q])
    speeds = np.array([constraint_matrix(rm, data, q) @ v for q, v in zip(run.q, run.v, strict=True)])
    assert np.max(np.abs(heights)) <= HEIGHT_ERROR
    assert np.max(np.abs(speeds)) <= SPEED_ERROR
    assert np.all(run.normal_forces > 0.0)
    assert np.max(np.abs(run.q[:, iq] - reference)) < 0.05  # the PD holds the legs
    assert abs(_com_ahead_of_axle(rm, data, run.q[-1], run.v[-1])[0]) < 0.01  # and the wheels the balance


def test_tiago_wheels_are_found_from_their_cylinders(tiago):
    """PMB2: wheel radius 0.0985 m, centres 0.2022 m either side, at their radius above the floor."""
    data = tiago.create_data()
    pin.framesForwardKinematics(tiago.model, data.data, pin.neutral(tiago.model))
    for wheel in tiago.wheels:
        assert wheel.radius == pytest.approx(0.0985, abs=1e-12)
        centre = data.data.oMf[wheel.frame_id].translation
        assert abs(centre[1]) == pytest.approx(0.2022, abs=1e-12)
        assert centre[2] == pytest.approx(wheel.radius, abs=1e-9)


@pytest.mark.parametrize(
    ("robot", "expected"),
    [("tiago", (2, 0)), ("upkie-free", (2, 0)), ("upkie-locked", (2, 0)), ("bicycle", (1, 1))],
)
def test_campion_degrees_of_mobility_and_steerability(robot, expected):
    """Campion et al. 1996: a differential drive is (2, 0), a bicycle (one fixed, one steered wheel) (1, 1)."""
    from wip_pin.engine.rolling.mobility import compute_mobility

    if robot == "bicycle":
        from wip_pin.bicycle import load_whipple

        rm = load_whipple().rolling
    else:
        rm = load_tiago() if robot == "tiago" else load_upkie(robot.split("-")[1])
    data = rm.create_data()
    q = project_to_manifold(rm, data, starting_configuration(rm.model, rm.wheels))
    assert compute_mobility(rm, data, q) == expected
