r"""The values of the user's symbols under one reading, and Pinocchio's side of each declaration.

Three domains (:data:`wip_pin.equations.declarations.DOMAINS`):

* ``D``: random states on the constraint distribution, with the true
  accelerations (the paper's :class:`~wip_pin.paper.truth.context.Context`);
* ``TQ``: the same configurations with velocities off D (the context's
  ``*_f`` rates), for unconstrained energies and mass matrices;
* ``upright``: first order about upright at rest (:mod:`wip_pin.equations.linearization`):
  every coordinate, rate, acceleration, momentum and torque is ``i h`` times
  its linearized value, so a term's first-order part is its imaginary part
  over ``h`` (a complex step: exact, no cancellation).

The pitch and wheel-order conventions are applied to the symbols here:
``backward`` pitch negates alpha and its rates, ``wheel1 = right`` swaps the
wheels' angles, rates and torques.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping

import numpy as np

from wip_pin.engine.coordinates import V_FORWARD
from wip_pin.equations.expr import Expr, free_symbols, to_text
from wip_pin.equations.numeric import evaluate
from wip_pin.equations.readings import EquationReading
from wip_pin.equations.symbols import COORDINATES, RATES
from wip_pin.paper.truth.context import Context
from wip_pin.paper.truth.pinocchio import Truth

#: Largest deviation of a speed from linearity in the rates, relative to its
#: size, for a mass matrix's speeds [-] (rounding: ~1e-15).
SPEED_LINEARITY_TOLERANCE = 1e-9


#: Largest condition number of the map from the basis coordinates to the
#: speeds for the speeds to count as independent [-]: dependent speeds give
#: ~1e16 (rounding), independent ones of a physical robot well below 1e6.
SPEED_CONDITION_LIMIT = 1e12


class EvaluationError(ValueError):
    """A statement cannot be evaluated (a non-finite term, a speed that is not linear...)."""


def _apply_conventions(values: dict, reading: EquationReading) -> dict:
    """The user's symbols from wip_pin's: pitch sign and wheel order."""
    if reading.pitch == "backward":
        for name in ("alpha", "alpha_dot", "alpha_ddot"):
            if name in values:
                values[name] = -values[name]
    if reading.wheel1 == "right":
        for suffix in ("", "_dot", "_ddot"):
            a, b = "phi1" + suffix, "phi2" + suffix
            if a in values:
                values[a], values[b] = values[b], values[a]
        if "tau1" in values:
            values["tau1"], values["tau2"] = values["tau2"], values["tau1"]
    return values


def _convention_matrix(reading: EquationReading) -> np.ndarray:
    """Pi (6, 6): the user's rates from the paper's (x, y, theta, alpha, phi1, phi2) rates."""
    Pi = np.eye(6)
    if reading.pitch == "backward":
        Pi[3, 3] = -1.0
    if reading.wheel1 == "right":
        Pi[[4, 5]] = Pi[[5, 4]]
    return Pi


def parameter_values(ctx) -> dict[str, float]:
    """The robot parameters of a context (d as its track reading reads it)."""
    return {
        "m_b": ctx.m_b,
        "b": ctx.b,
        "r": ctx.r,
        "d": ctx.d,
        "m_W": ctx.m_W,
        "I_Bxx": ctx.I_Bxx,
        "I_Byy": ctx.I_Byy,
        "I_Bzz": ctx.I_Bzz,
        "I_Wyy": ctx.I_Wyy,
        "I_Wzz": ctx.I_Wzz,
        "g": ctx.g,
    }


class Values(Mapping):
    """Symbol values (canonical name -> array over the states, or float) for one reading and domain."""

    linear = False

    def __init__(self, values: dict, reading: EquationReading, domain: str):
        self._values = values
        self.reading = reading
        self.domain = domain

    def __getitem__(self, key):
        return self._values[key]

    def __iter__(self) -> Iterator:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    @property
    def where(self) -> str:
        """Where the symbols are evaluated, in words (for errors)."""
        return {"D": "on D", "TQ": "on TQ (velocities off the constraints)", "upright": "about upright"}[self.domain]

    def evaluate(self, expr: Expr):
        """The value of ``expr`` here."""
        return evaluate(expr, self, self.where)

    def rest(self) -> Values:
        """The same configurations, but alpha = 0 and every rate zero (for values defined up to a constant)."""
        values = dict(self._values)
        values["alpha"] = 0.0 * np.asarray(values["alpha"])
        for name in (*RATES, "v"):
            if name in values:
                values[name] = 0.0 * np.asarray(values[name])
        return Values(values, self.reading, self.domain)


class StateValues(Values):
    """Values at the sampled states (domain ``D`` or ``TQ``), with Pinocchio's side."""

    def __init__(self, truth: Truth, ctx: Context, reading: EquationReading, domain: str):
        self.truth = truth
        self.ctx = ctx
        values: dict = parameter_values(ctx)
        for name in COORDINATES:
            values[name] = getattr(ctx, name)
        if domain == "D":
            for name in COORDINATES:
                values[name + "_dot"] = getattr(ctx, name + "dot")
                values[name + "_ddot"] = getattr(ctx, name + "ddot")
            values["v"] = ctx.xi1
            values["v_dot"] = truth.accelerations(reading.torque)[:, V_FORWARD]
            values["tau1"], values["tau2"] = ctx.tau1, ctx.tau2
            values["p1"], values["p2"] = ctx.true_p[:, 0], ctx.true_p[:, 1]
            values["p1_dot"], values["p2_dot"] = ctx.true_pdot[:, 0], ctx.true_pdot[:, 1]
        else:
            for name in COORDINATES:
                values[name + "_dot"] = getattr(ctx, name + "dot_f")
            values["v"] = ctx.xdot_f * np.cos(ctx.theta) + ctx.ydot_f * np.sin(ctx.theta)
        super().__init__(_apply_conventions(values, reading), reading, domain)
        self._mass_matrices: dict[int, np.ndarray] = {}

    def true_kinetic_energy(self) -> np.ndarray:
        """Pinocchio's T at these states [J]."""
        return self.truth.kinetic if self.domain == "D" else self.truth.kinetic_free

    def true_lagrangian(self) -> np.ndarray:
        """Pinocchio's T - V, V zero upright [J]."""
        return self.true_kinetic_energy() - self.truth.V

    def rate_jacobian(self, speeds: list[Expr]) -> np.ndarray:
        """U (N, n, 6): d speed_i / d (user's) rate_k, the speeds being linear in the rates."""
        n_states = len(self.truth.sample)

        def with_rates(rates: np.ndarray) -> Values:
            values = dict(self._values)
            for k, name in enumerate(RATES):
                values[name] = rates[:, k]
            # v = x_dot cos(theta) + y_dot sin(theta) in wip_pin's heading (the same for every convention)
            values["v"] = rates[:, 0] * np.cos(self.ctx.theta) + rates[:, 1] * np.sin(self.ctx.theta)
            return Values(values, self.reading, self.domain)

        def speed_values(values: Values) -> np.ndarray:
            return np.stack(
                [np.broadcast_to(np.asarray(values.evaluate(s), dtype=float), (n_states,)) for s in speeds], 1
            )

        U = np.empty((n_states, len(speeds), 6))
        base = speed_values(with_rates(np.zeros((n_states, 6))))
        for k in range(6):
            unit = np.zeros((n_states, 6))
            unit[:, k] = 1.0
            U[:, :, k] = speed_values(with_rates(unit)) - base
        probe = np.random.default_rng(1).uniform(-1.0, 1.0, (n_states, 6))
        expected = np.einsum("nik,nk->ni", U, probe)
        got = speed_values(with_rates(probe))
        size = np.abs(expected).max() + np.abs(base).max() + np.abs(got).max()
        if not np.all(np.isfinite(got)) or np.abs(got - expected).max() > SPEED_LINEARITY_TOLERANCE * max(size, 1e-300):
            worst = int(np.argmax(np.abs(got - expected).max(axis=0)))
            raise EvaluationError(f"speed {to_text(speeds[worst])} is not linear in the coordinate rates")
        return U

    def true_mass_matrix(self, speeds: list[Expr]) -> np.ndarray:
        """Pinocchio's mass matrix in the user's speeds (N, n, n): on D for 3 speeds, on TQ for 6."""
        key = id(speeds)
        if key in self._mass_matrices:
            return self._mass_matrices[key]
        U = self.rate_jacobian(speeds)
        Pi = _convention_matrix(self.reading)
        basis = self.truth.S_body if len(speeds) == 3 else np.eye(6)
        W = np.matmul(np.matmul(U, Pi @ self.ctx.P), basis)  # speeds from the basis coordinates
        metric = np.matmul(np.matmul(basis.T, self.truth.M), basis)
        condition = np.linalg.cond(W)
        if not np.all(np.isfinite(condition)) or np.max(condition) > SPEED_CONDITION_LIMIT:
            what = "three independent speeds on D" if len(speeds) == 3 else "six independent speeds"
            raise EvaluationError(
                "the speeds (" + ", ".join(to_text(s) for s in speeds) + f") are not {what} (they cannot give T)"
            )
        W_inv = np.linalg.inv(W)
        out = np.matmul(np.matmul(np.swapaxes(W_inv, 1, 2), metric), W_inv)
        self._mass_matrices[key] = out
        return out


class UprightValues(Values):
    """Values for the first-order check about upright (complex step, see the module docstring)."""

    linear = True

    def __init__(self, values: dict, reading: EquationReading):
        super().__init__(_apply_conventions(values, reading), reading, "upright")


def statement_symbols_text(expr: Expr) -> str:
    """The symbols of an expression, for messages."""
    return ", ".join(sorted(free_symbols(expr)))
