r"""A second, independent model of the same run: the paper's corrected Case II system.

:class:`CorrectedCase2System` integrates the corrected eqn:5-8 (state
alpha, alpha_dot, p1, p2, plus the reconstruction of x, y, theta and the
wheel angles through the corrected nonholonomic connection), in closed form
with numpy, no Pinocchio call in its right-hand side. :func:`compare_with_case2`
runs a scenario on it with the same controller and integrator as the
Pinocchio run and reports how far apart the two trajectories are: to
integrator tolerance when both the paper's corrected equations and our
Pinocchio model are right.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from wip_pin.engine.model import WipModel
from wip_pin.exceptions import NotExpressibleError
from wip_pin.paper.corrected_systems import Case2Constants, case2_momenta, case2_rates, case2_velocities
from wip_pin.simulation.system import InitialState, PinocchioMotion
from wip_pin.simulation.trajectory import Trajectory

#: State of :class:`CorrectedCase2System`.
CASE2_STATE_NAMES = ("x", "y", "theta", "alpha", "phi_left", "phi_right", "alpha_dot", "p1", "p2")


class CorrectedCase2System:
    """The corrected Case II equations as a simulator right-hand side (see the module docstring).

    State :data:`CASE2_STATE_NAMES` (wheel angles relative to the body). The
    plug-in boundary is :class:`wip_pin.simulation.system.ReducedSystem`.

    Raises:
        NotExpressibleError: For a robot WipParameters cannot express (the
            closed forms need the paper's symmetric robot).
    """

    name = "corrected_case2"
    state_names = CASE2_STATE_NAMES

    def __init__(self, wip: WipModel):
        if wip.params is None:
            raise NotExpressibleError(
                wip.source, f"the corrected Case II system needs WipParameters: {wip.params_unavailable_reason}"
            )
        self.wip = wip
        self.k = Case2Constants.from_parameters(wip.params)
        self.half_track_over_r = self.k.d / (2.0 * self.k.r)

    def initial_state(self, initial: InitialState) -> list[float]:
        """s0: the initial body velocity turned into momenta (momentum_1, momentum_2 corrected)."""
        p1, p2 = case2_momenta(self.k, initial.alpha, initial.alpha_dot, initial.forward_velocity, initial.yaw_rate)
        return [
            float(initial.x),
            float(initial.y),
            float(initial.theta),
            float(initial.alpha),
            float(initial.phi_left),
            float(initial.phi_right),
            float(initial.alpha_dot),
            float(p1),
            float(p2),
        ]

    def body_state(self, state: Sequence[float]) -> tuple[float, float, float, float]:
        """(alpha, alpha_dot, v, theta_dot), v and theta_dot from the momenta."""
        alpha, alpha_dot = state[3], state[6]
        forward, yaw_rate, _ = case2_velocities(self.k, alpha, alpha_dot, state[7], state[8])
        return (alpha, alpha_dot, float(forward), float(yaw_rate))

    def derivative(
        self, state: Sequence[float], tau_left: float, tau_right: float, motion: PinocchioMotion
    ) -> list[float]:
        """(x_dot, y_dot, theta_dot, alpha_dot, phi_rel_dots, alpha_ddot, p1_dot, p2_dot).

        Writes the state's Pinocchio q and v = S nu into ``motion`` (for the
        closed loop's quadratures; the derivative itself calls no Pinocchio).
        """
        x, y, theta, alpha, phi_left, phi_right, alpha_dot, p1, p2 = state
        forward, yaw_rate, phi_dot = case2_velocities(self.k, alpha, alpha_dot, p1, p2)
        alpha_ddot, p1_dot, p2_dot = case2_rates(self.k, alpha, alpha_dot, p1, p2, tau_left, tau_right)
        motion.write(x, y, theta, alpha, phi_left, phi_right, alpha_dot, float(forward), float(yaw_rate))
        spread = self.half_track_over_r * yaw_rate
        return [
            float(value)
            for value in (
                forward * math.cos(theta),
                forward * math.sin(theta),
                yaw_rate,
                alpha_dot,
                phi_dot - spread - alpha_dot,
                phi_dot + spread - alpha_dot,
                alpha_ddot,
                p1_dot,
                p2_dot,
            )
        ]


@dataclass(frozen=True)
class Case2Agreement:
    """How far the corrected Case II run is from the Pinocchio run.

    Attributes:
        position: Largest distance between the two axle-midpoint paths [m].
        pitch: Largest |alpha difference| [rad].
        velocity: Largest |nu difference| (alpha_dot [rad/s], v [m/s], theta_dot [rad/s]).
        samples: Number of samples compared.
    """

    position: float
    pitch: float
    velocity: float
    samples: int

    def to_dict(self) -> dict[str, float | int]:
        """The figures for a report."""
        return {"position": self.position, "pitch": self.pitch, "velocity": self.velocity, "samples": self.samples}


def trajectory_agreement(reference: Trajectory, other: Trajectory) -> Case2Agreement:
    """Compare two runs sampled at the same times (the shorter length when one ended early)."""
    n = min(len(reference), len(other))
    a, b = reference.q_paper[:n], other.q_paper[:n]
    position = float(np.max(np.hypot(a[:, 0] - b[:, 0], a[:, 1] - b[:, 1])))
    pitch = float(np.max(np.abs(a[:, 3] - b[:, 3])))
    velocity = float(np.max(np.abs(reference.nu[:n] - other.nu[:n])))
    return Case2Agreement(position, pitch, velocity, n)


def compare_with_case2(wip: WipModel, trajectory: Trajectory, scenario, **run_options) -> Case2Agreement:
    """Run ``scenario`` on the corrected Case II system and compare with ``trajectory``.

    Args:
        wip: The robot of the Pinocchio run.
        trajectory: The Pinocchio run.
        scenario: The scenario it ran.
        **run_options: The options it ran with (dt, integrator, rtol, atol, torque_limit).
    """
    from wip_pin.simulation.scenarios import run_scenario

    other, _ = run_scenario(wip, scenario, system=CorrectedCase2System(wip), **run_options)
    return trajectory_agreement(trajectory, other)
