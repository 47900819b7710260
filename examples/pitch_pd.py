"""A controller of one's own for ``wip-pin simulate --controller pitch_pd:PitchPD``.

Run from this directory (the module is imported from the working directory)::

    wip-pin simulate --controller pitch_pd:PitchPD --alpha0 0.1 --duration 5

It follows the ``Controller`` protocol (README, "Custom controllers"): built as
``PitchPD(wip=..., torque_limit=..., reference=...)``, with a ``name``, a
``torque(t, alpha, alpha_dot, forward_velocity, yaw_rate)`` on floats and a
``describe()``. The law: equal torques on both
motors that push the wheels under the body, from its pitch and pitch rate, and
a small speed term so that the robot does not drift away; no yaw control.
"""

from __future__ import annotations

import numpy as np


class PitchPD:
    """tau_left = tau_right = sat(kp alpha + kd alpha_dot + kv (v - v_ref)), with gains scaled to the robot."""

    name = "pitch PD (examples/pitch_pd.py)"

    def __init__(self, wip, torque_limit, reference):
        params = wip.params
        if params is None:
            raise ValueError("PitchPD needs a robot that WipParameters expresses")
        gravity_torque = params.body_mass * wip.gravity * params.com_distance  # [N m per rad of tilt]
        self.kp = 3.0 * gravity_torque / 2.0  # each motor: 1.5 times its share of the toppling torque
        self.kd = 0.3 * self.kp / np.sqrt(wip.gravity / params.com_distance)
        self.kv = 0.05 * self.kp
        self.torque_limit = float(torque_limit)
        self.reference = reference

    def torque(
        self, t: float, alpha: float, alpha_dot: float, forward_velocity: float, yaw_rate: float
    ) -> tuple[float, float]:
        """Motor torques (tau_left, tau_right) [N m] at t [s], pitch alpha [rad], its rate [rad/s], v [m/s]."""
        v_ref = self.reference.at(t)[0] if self.reference is not None else 0.0
        command = self.kp * alpha + self.kd * alpha_dot + self.kv * (forward_velocity - v_ref)
        tau = min(max(command, -self.torque_limit), self.torque_limit)
        return tau, tau

    def describe(self) -> dict:
        """The gains, for the trajectory's metadata."""
        return {"name": self.name, "kp": self.kp, "kd": self.kd, "kv": self.kv, "torque_limit": self.torque_limit}
