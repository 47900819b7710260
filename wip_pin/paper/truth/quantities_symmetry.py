r"""Pinocchio at states moved by the paper's group action (the invariance claims).

The context's ``action`` is the map under test (the printed SE(2) or
SE(2) x S^1 action, handed over by the check); this module moves the
sampled configuration with it, moves velocities with its exact derivative
(complex step), and evaluates Pinocchio's energies and rolling constraints
there. A moved state is one physical state whichever wheel-angle convention
it is computed in, so it is computed once, in the absolute convention.
"""

from __future__ import annotations

import numpy as np

from wip_pin.paper.complex_step import COMPLEX_STEP
from wip_pin.paper.truth.quantity import quantity
from wip_pin.paper.truth.rates import configurations_from_paper, rates_inverse

#: The convention the moved states are computed in (either gives the same physical state).
_MOVED_WHEEL_ANGLES = "absolute"

#: Names of the rolling constraint rows of A (left wheel, right wheel, shared lateral row).
CONSTRAINT_ROWS = ("left", "right", "lateral")


def _moved_state(ctx, with_phi: bool, *velocity_sets):
    """Configuration moved by the action, and each velocity moved with it (exact derivative).

    One moved configuration and one P^-1 at the moved heading serve every velocity set.
    """
    action = ctx.action
    group = ctx.group
    moved = action(ctx.x, ctx.y, ctx.theta, ctx.phi1, ctx.phi2, group, with_phi)
    x, y, theta, phi1, phi2 = moved
    layout = ctx.truth.wip.layout
    q = configurations_from_paper(layout, x, y, theta, ctx.alpha, phi1, phi2, _MOVED_WHEEL_ANGLES)
    inverse = rates_inverse(theta, _MOVED_WHEEL_ANGLES, layout)
    h = COMPLEX_STEP
    velocities = []
    for xd, yd, thd, ald, p1d, p2d in velocity_sets:
        stepped = action(
            ctx.x + 1j * h * xd,
            ctx.y + 1j * h * yd,
            ctx.theta + 1j * h * thd,
            ctx.phi1 + 1j * h * p1d,
            ctx.phi2 + 1j * h * p2d,
            group,
            with_phi,
        )
        rates = [np.imag(s) / h for s in stepped]
        qdot = np.column_stack([rates[0], rates[1], rates[2], ald, rates[3], rates[4]])
        velocities.append(np.matmul(inverse, qdot[..., None])[..., 0])
    return q, velocities


def _moved(ctx, with_phi: bool):
    """(T, V - V_upright, rolling-constraint terms) at the moved states: Pinocchio there.

    The constraint terms are, for each row of A, the products A[i, j] v_j of
    the moved constrained velocity (nonzero entries of A only).
    """
    c = ctx.with_fields(wheel_angles=_MOVED_WHEEL_ANGLES)
    free = (c.xdot_f, c.ydot_f, c.thetadot_f, c.alphadot_f, c.phi1dot_f, c.phi2dot_f)
    constrained = (c.xdot, c.ydot, c.thetadot, c.alphadot, c.phi1dot, c.phi2dot)
    q, (v, v_d) = _moved_state(c, with_phi, free, constrained)
    kinetic, potential = c.truth.energies_at(q, v)
    A = c.truth.A_pin
    rows = tuple([A[i, j] * v_d[:, j] for j in range(6) if A[i, j] != 0.0] for i in range(len(CONSTRAINT_ROWS)))
    return kinetic, potential, rows


@quantity()
def moved_by_g1(ctx):
    """Energies and rolling-constraint terms after the SE(2) action (Case I)."""
    return _moved(ctx, False)


@quantity()
def moved_by_g2(ctx):
    """Energies and rolling-constraint terms after the SE(2) x S^1 action (Case II)."""
    return _moved(ctx, True)
