"""Test robots and random states shared by the tests.

Two robots with quite different parameters: the package default (a
desktop-scale WIP) and a Segway-scale one defined here, so that no test
passes only because of one robot's numbers.
"""

from __future__ import annotations

import numpy as np

import wip_pin
from wip_pin.robot.parameters import box_inertia, disc_inertia

#: Range of pitch angles drawn in random states [rad] (the check's range).
ALPHA_RANGE = 1.2


def odd_robot() -> wip_pin.WipParameters:
    """A third robot unlike both test robots: light tall body, heavy wide wheels, strong gravity."""
    axial, diametral = disc_inertia(1.2, 0.11, 0.06)
    return wip_pin.WipParameters(
        body_mass=0.8,
        com_distance=0.45,
        body_inertia=box_inertia(0.8, 0.05, 0.30, 0.90),
        wheel_mass=1.2,
        wheel_radius=0.11,
        wheel_inertia_axial=axial,
        wheel_inertia_diametral=diametral,
        track_width=0.55,
        gravity=24.8,
    )


def segway_parameters() -> wip_pin.WipParameters:
    """A human-transporter-scale WIP: 45 kg body 0.55 m above 0.24 m wheels."""
    return wip_pin.WipParameters(
        body_mass=45.0,
        com_distance=0.55,
        body_inertia=box_inertia(45.0, 0.30, 0.60, 1.10),
        wheel_mass=3.0,
        wheel_radius=0.24,
        wheel_inertia_axial=0.09,
        wheel_inertia_diametral=0.05,
        track_width=0.60,
        gravity=9.81,
    )


ROBOTS = {
    "default": wip_pin.WipParameters.default,
    "segway": segway_parameters,
}


def random_state(wip: wip_pin.WipModel, rng: np.random.Generator, alpha_range: float = ALPHA_RANGE, body_basis=None):
    """A random (q, v in D, tau): any position, heading and wheel angles.

    Velocities and torques are of order one in the body basis
    (alpha_dot [rad/s], v [m/s], theta_dot [rad/s]) and [N m].
    ``body_basis``: the body basis S of D when the caller has it (it is the
    same at every q, as ``ReducedDynamics`` checks), to skip computing it.
    """
    q = wip.configuration(
        x=rng.uniform(-5, 5),
        y=rng.uniform(-5, 5),
        theta=rng.uniform(-np.pi, np.pi),
        alpha=rng.uniform(-alpha_range, alpha_range),
        phi_left=rng.uniform(-np.pi, np.pi),
        phi_right=rng.uniform(-np.pi, np.pi),
    )
    S = wip_pin.compute_distribution_basis(wip, q, "body") if body_basis is None else body_basis
    v = S @ rng.normal(size=3)
    tau = rng.normal(size=2)
    return q, v, tau


def relative_difference(x, y) -> float:
    """|x - y| / max(|x|, |y|) (0 when both vanish); NaN propagates as a failure."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    scale = max(float(np.linalg.norm(x)), float(np.linalg.norm(y)))
    diff = float(np.linalg.norm(x - y))
    if not np.isfinite(diff) or not np.isfinite(scale):
        return float("inf")
    return diff / scale if scale > 0 else 0.0
