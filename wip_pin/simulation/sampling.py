r"""The trajectory's arrays at every sample of a run: q, q_paper, nu, tau, energy, momenta, contact residual.

Per sample, Pinocchio gives M (``crba``: the kinetic energy v^T M v / 2 and
the momenta G^T M v) and one forward kinematics pass (q, v) for the
potential energy and the wheel frames' velocities; the contact-point
velocity v_centre + omega x (-r z) of each wheel follows from those,
independently of the basis S the run was integrated in. Everything else is
vectorised over samples.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from wip_pin.engine.coordinates import build_configurations, paper_configurations
from wip_pin.engine.model import WipModel
from wip_pin.exceptions import SimulationError
from wip_pin.simulation.control import Controller, sample_torques
from wip_pin.simulation.invariants import MomentumEvaluator
from wip_pin.simulation.system import ReducedSystem


def compute_samples(
    wip: WipModel,
    system: ReducedSystem,
    controller: Controller,
    times: np.ndarray,
    states: np.ndarray,
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The trajectory arrays of a run (see the module docstring).

    Args:
        wip: The robot.
        system: The system the run integrated (its states' first six entries
            are the paper's coordinates, wheel angles relative to the body).
        controller: The torque law of the run.
        times: (N,) sample times [s].
        states: (N, size) the system's states.

    Returns:
        (the arrays by trajectory field name, the mass matrices M (N, nv, nv)).

    Raises:
        SimulationError: When a sampled quantity is not finite.
    """
    n = times.shape[0]
    model, data = wip.model, wip.model.createData()
    S = wip.reduced_dynamics.S
    momentum = MomentumEvaluator(wip)
    q = build_configurations(wip.layout, states[:, :6])
    body = np.array([system.body_state(state) for state in states.tolist()], dtype=float).reshape(n, 4)
    nu = np.ascontiguousarray(body[:, 1:])
    tau = sample_torques(controller, times, body[:, 0], nu)
    v = nu @ S.T
    M = np.empty((n, model.nv, model.nv))
    potential = np.empty(n)
    wheels = np.empty((n, 2, 6))  # each wheel frame's velocity (linear, angular), world-aligned
    left, right = wip.wheel_frames.left, wip.wheel_frames.right
    world = pin.LOCAL_WORLD_ALIGNED
    crba, forward_kinematics = pin.crba, pin.forwardKinematics
    potential_energy, frame_velocity = pin.computePotentialEnergy, pin.getFrameVelocity
    for k, (q_k, v_k) in enumerate(zip(q, v, strict=True)):
        M[k] = crba(model, data, q_k)
        forward_kinematics(model, data, q_k, v_k)
        potential[k] = potential_energy(model, data)
        wheels[k, 0] = frame_velocity(model, data, left, world).vector
        wheels[k, 1] = frame_velocity(model, data, right, world).vector
    offset = np.array([0.0, 0.0, -wip.wheel_radius])  # centre to contact point
    contact_velocities = wheels[:, :, :3] + np.cross(wheels[:, :, 3:], offset)
    Mv = np.einsum("nij,nj->ni", M, v)
    out = {
        "q": q,
        "q_paper": paper_configurations(wip.layout, q),
        "nu": nu,
        "tau": tau,
        "energy": 0.5 * np.einsum("ni,ni->n", v, Mv) + potential,
        "momenta": Mv @ momentum.G,
        "constraint_residual": np.max(np.linalg.norm(contact_velocities, axis=2), axis=1),
    }
    for name, values in out.items():
        if not np.all(np.isfinite(values)):
            raise SimulationError(f"non-finite '{name}' along the run")
    return out, M


__all__ = ["compute_samples"]
